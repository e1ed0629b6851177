// tests/app/child_process.h: the real `saae` executable as a child process,
// for the tests that signal or kill it: start it with its output in files,
// wait for a line of its output, wait for its exit.
#pragma once

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/base/atomic_file.h"
#include "tests/test_paths.h"

extern char** environ;

namespace saae::test {

inline std::filesystem::path saae_exe() { return std::filesystem::path(SAAE_BINARY_DIR) / "saae"; }

// Starts `saae ARGS...` with stdout sent to `out` and stderr to `err` (the
// same file for both when they are equal; "/dev/null" discards). Neither is a
// terminal, so training prints one line per epoch. Returns the child's pid.
inline pid_t spawn_saae(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  const std::string exe = saae_exe().string();
  std::vector<std::string> all{exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err == out)
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  else
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(rc == 0);
  return pid;
}

// Waits until the file `log` holds `text` (true), or the child ended or
// `seconds` passed (false).
inline bool wait_for_text(pid_t pid, const std::string& log, const std::string& text, int seconds = 120) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < until) {
    std::error_code ec;
    if (std::filesystem::exists(log, ec) && saae::read_file(log).find(text) != std::string::npos) return true;
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The child's exit code, or 128 + the signal that ended it. After `seconds`
// it is killed and the test fails.
inline int wait_exit(pid_t pid, int seconds = 120) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > until) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      FAIL("saae did not exit within " << seconds << " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace saae::test
