// saae train under SIGINT, run as a child process of the built `saae`: the
// first signal stops training and saves a loadable model, a second one quits
// at once and leaves the previous model file as it was.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "core/atomic_file.h"
#include "core/model_file.h"
#include "test_paths.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

// Starts `saae train` on the demo corpus with stderr sent to `err` (not a
// terminal, so it prints one line per epoch).
pid_t spawn_train(const std::string& model, const std::string& err) {
  const std::string exe = (fs::path(SAAE_BINARY_DIR) / "saae").string();
  std::vector<std::string> args = {exe,      "train",   "--data",    "demo", "--model", "saae",
                                   "--config", "tiny",  "--epochs",  "500",  "--threads", "1",
                                   "--seed",   "3",     "--out",     model};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(rc == 0);
  return pid;
}

// Waits until the child's stderr holds `text`; false if it ended or 60 s passed.
bool wait_for_text(pid_t pid, const std::string& err, const std::string& text) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    if (fs::exists(err) && saae::read_file(err).find(text) != std::string::npos) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The child's exit code (or 128 + signal); kills it after 60 s and fails.
int wait_exit(pid_t pid) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > until) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL("saae train did not exit after the signal");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

TEST_CASE("saae train stops on SIGINT after the first epoch and saves a loadable model", "[cli][signal]") {
  const auto dir = saae::test::scratch_dir("train_sigint");
  const std::string model = (dir / "m.safetensors").string(), err = (dir / "stderr.txt").string();
  const pid_t pid = spawn_train(model, err);
  const bool progressed = wait_for_text(pid, err, "epoch 1/500");
  if (!progressed) kill(pid, SIGKILL);
  INFO(saae::read_file(err));
  REQUIRE(progressed);
  REQUIRE(kill(pid, SIGINT) == 0);
  const int code = wait_exit(pid);
  const std::string log = saae::read_file(err);
  INFO(log);
  CHECK(code == 0);
  CHECK(log.find("interrupted: stopping after the current step") != std::string::npos);
  CHECK(log.find("stopped early by a signal") != std::string::npos);
  const saae::ModelBundle b = saae::load_model_file(model);
  // It stopped long before the 500 epochs, with what it had learned.
  CHECK(b.training.epochs >= 1);
  CHECK(b.training.epochs < 500);
  CHECK(b.training.steps > 0);
  CHECK(fs::exists(dir / "m.csv"));
}

TEST_CASE("saae train quits at once on a second signal, leaving the previous model file intact",
          "[cli][signal]") {
  const auto dir = saae::test::scratch_dir("train_sigint_twice");
  const std::string model = (dir / "m.safetensors").string(), err = (dir / "stderr.txt").string();
  const std::string previous = "a previous model file";
  saae::write_file_atomic(model, previous);
  const pid_t pid = spawn_train(model, err);
  const bool progressed = wait_for_text(pid, err, "epoch 1/500");
  if (!progressed) kill(pid, SIGKILL);
  REQUIRE(progressed);
  // Both signals before the wait loop can act on the first one; two kinds,
  // since a second SIGINT pending beside the first would be merged into it.
  REQUIRE(kill(pid, SIGINT) == 0);
  REQUIRE(kill(pid, SIGTERM) == 0);
  const int code = wait_exit(pid);
  INFO(saae::read_file(err));
  CHECK(code == 130);
  CHECK(saae::read_file(model) == previous);
}
