#!/usr/bin/env bash
# ./test.sh: install what is missing, build, and run the whole CTest suite.
# Options: BUILD_DIR (default build), SAAE_CMAKE_ARGS (extra CMake flags),
# JOBS (parallel build jobs, default: all cores).
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${SAAE_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 900
# The fuzzers, for about a minute in all, when asked (SAAE_HARDENING=1, which
# .ci/run sets unless it is given SAAE_HARDENING=0) and clang is there to
# build them.
if [[ "${SAAE_HARDENING:-0}" == "1" ]] && command -v clang++ >/dev/null 2>&1; then
  JOBS="$JOBS" scripts/fuzz-smoke
fi
