// tests/test_paths.h: where tests find the shared data and a scratch folder.
#pragma once

#include <filesystem>
#include <string>

namespace saae::test {

// ../shared beside the checkout; tests that need it SKIP (with a message)
// when it is absent, as on a user's machine.
inline std::filesystem::path shared_dir() { return std::filesystem::path(SAAE_SHARED_DIR); }
inline bool have_bandai() {
  return std::filesystem::exists(shared_dir() / "data/bandai-namco/dataset-1/data");
}
inline std::filesystem::path bandai_dir(int k) {
  return shared_dir() / ("data/bandai-namco/dataset-" + std::to_string(k));
}

// A fresh scratch folder under the build tree, unique per test name.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto p = std::filesystem::path(SAAE_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace saae::test

// Catch2 v2 has no SKIP: report why and return from the test case.
#define SAAE_SKIP(msg)                       \
  do {                                       \
    WARN("SKIPPED: " << msg);                \
    return;                                  \
  } while (0)
