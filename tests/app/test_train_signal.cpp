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

#include "core/base/atomic_file.h"
#include "core/model/model_file.h"
#include "tests/app/child_process.h"
#include "tests/test_paths.h"

namespace {

namespace fs = std::filesystem;
using saae::test::wait_exit;
using saae::test::wait_for_text;

// Starts `saae train` on the demo corpus with stderr sent to `err`.
pid_t spawn_train(const std::string& model, const std::string& err) {
  return saae::test::spawn_saae({"train", "--data", "demo", "--model", "saae", "--config", "tiny", "--epochs", "500",
                                 "--threads", "1", "--seed", "3", "--out", model},
                                "/dev/null", err);
}

}  // namespace

TEST_CASE("saae train stops on SIGINT after the first epoch and saves a loadable model", "[cli][signal]") {
  const auto dir = saae::test::scratch_dir("train_sigint");
  const std::string model = (dir / "m.safetensors").string(), err = (dir / "stderr.txt").string();
  const pid_t pid = spawn_train(model, err);
  const bool progressed = wait_for_text(pid, err, "epoch 1/500", 60);
  if (!progressed) kill(pid, SIGKILL);
  INFO(saae::read_file(err));
  REQUIRE(progressed);
  REQUIRE(kill(pid, SIGINT) == 0);
  const int code = wait_exit(pid, 60);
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
  const bool progressed = wait_for_text(pid, err, "epoch 1/500", 60);
  if (!progressed) kill(pid, SIGKILL);
  REQUIRE(progressed);
  // Both signals before the wait loop can act on the first one; two kinds,
  // since a second SIGINT pending beside the first would be merged into it.
  REQUIRE(kill(pid, SIGINT) == 0);
  REQUIRE(kill(pid, SIGTERM) == 0);
  const int code = wait_exit(pid, 60);
  INFO(saae::read_file(err));
  CHECK(code == 130);
  CHECK(saae::read_file(model) == previous);
}
