#!/usr/bin/env bash
# ./studio.sh: install what is missing, build Release, and launch the studio
# on the built-in demo corpus. Extra arguments go to the studio.
set -euo pipefail
cd "$(dirname "$0")"
scripts/install-deps
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
if [[ -x build/saae-studio ]]; then
  exec build/saae-studio --data demo "$@"
fi
echo "studio.sh: the desktop studio is not built yet; running the demo through the CLI instead."
exec build/saae dataset demo
