// saae train killed (SIGKILL, as a crash or a power cut) and resumed with
// --resume ends at the model of a run never stopped, bit for bit; a resume
// with other options is refused, naming the option; and a run that cannot
// write its files (a file-size limit, as a full disk) says which, trains to
// its end and leaves the last good files as they were.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/base/atomic_file.h"
#include "core/model/checkpoint/checkpoint.h"
#include "core/model/model_file.h"
#include "tests/app/child_process.h"
#include "tests/test_paths.h"

namespace {

namespace fs = std::filesystem;
using saae::test::wait_exit;

std::vector<std::string> train_args(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"train", "--data",   "demo", "--model",     "csaae", "--config",
                             "tiny",  "--epochs", "6",    "--min-steps", "0",     "--threads",
                             "1",     "--seed",   "3",    "--out",       out};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Runs saae to its end; returns its exit code, its stderr in `log`.
int run_saae(const std::vector<std::string>& args, const std::string& err, std::string& log) {
  const int code = wait_exit(saae::test::spawn_saae(args, "/dev/null", err), 300);
  log = saae::read_file(err);
  return code;
}

// Starts a run that checkpoints every 20 steps and kills it (SIGKILL) as
// soon as its first checkpoint is on disk, while it still trains.
void kill_after_first_checkpoint(const std::string& out, const std::string& err) {
  const std::string ckpt = saae::checkpoint_path_for(out);
  const pid_t pid =
      saae::test::spawn_saae(train_args(out, {"--checkpoint-every", "20steps"}), "/dev/null", err);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  bool ended = false;
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() < until)
    if ((ended = ::waitpid(pid, &status, WNOHANG) == pid))
      break;
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
  if (!ended) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  INFO(saae::read_file(err));
  REQUIRE_FALSE(ended);
  REQUIRE(fs::exists(ckpt));
}

bool same_bits(const saae::AlignedVector<float>& a, const saae::AlignedVector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// `saae ARGS` with its file size limited to `bytes` (SIGXFSZ ignored, so a
// write past it fails with EFBIG as on a full disk) and stderr to `err`.
int run_saae_limited(const std::vector<std::string>& args, const std::string& err, rlim_t bytes) {
  const std::string exe = saae::test::saae_exe().string();
  std::vector<std::string> all{exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int null = ::open("/dev/null", O_WRONLY);
  REQUIRE(fd >= 0);
  REQUIRE(null >= 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    const struct rlimit limit { bytes, bytes };
    ::setrlimit(RLIMIT_FSIZE, &limit);
    ::signal(SIGXFSZ, SIG_IGN);
    ::dup2(null, 1);
    ::dup2(fd, 2);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fd);
  ::close(null);
  return wait_exit(pid, 300);
}

}  // namespace

TEST_CASE("saae train killed and resumed ends at the unbroken run's model, bit for bit",
          "[cli][checkpoint]") {
  const auto dir = saae::test::scratch_dir("train_resume");
  const std::string a = (dir / "a.safetensors").string(), b = (dir / "b.safetensors").string(),
                    err = (dir / "stderr.txt").string();
  std::string log;
  REQUIRE(run_saae(train_args(a), err, log) == 0);
  CHECK_FALSE(fs::exists(saae::checkpoint_path_for(a)));  // a finished, saved run keeps none

  kill_after_first_checkpoint(b, err);
  const std::string ckpt = saae::checkpoint_path_for(b);
  const long step = saae::load_checkpoint(ckpt).step;
  CHECK(step >= 20);

  // Other options than the checkpoint's are refused, naming them.
  CHECK(run_saae(train_args(b, {"--resume", "--lr", "0.002"}), err, log) == 1);
  CHECK_THAT(
      log, Catch::Contains(ckpt) && Catch::Contains("--lr is 0.002 here, 0.005 in the checkpoint"));
  CHECK(run_saae(train_args(b, {"--resume", "--hidden", "16"}), err, log) == 1);
  CHECK_THAT(log, Catch::Contains("the model's configuration"));

  REQUIRE(run_saae(train_args(b, {"--resume"}), err, log) == 0);
  INFO(log);
  CHECK_THAT(log, Catch::Contains("resumed from step " + std::to_string(step)));
  CHECK_FALSE(fs::exists(ckpt));
  const saae::ModelBundle ma = saae::load_model_file(a), mb = saae::load_model_file(b);
  CHECK(same_bits(ma.model.enc, mb.model.enc));
  CHECK(same_bits(ma.model.dec, mb.model.dec));
  CHECK(same_bits(ma.model.disc, mb.model.disc));
  CHECK(ma.training.steps == mb.training.steps);
  // The loss history, steps before the kill included, is the same file.
  CHECK(saae::read_file((dir / "a.csv").string()) == saae::read_file((dir / "b.csv").string()));

  // Nothing to resume after a finished run.
  CHECK(run_saae(train_args(b, {"--resume"}), err, log) == 1);
  CHECK_THAT(log, Catch::Contains("there is no checkpoint " + ckpt));
}

TEST_CASE(
    "saae train that cannot write its files names them, trains to its end and keeps the last good "
    "ones",
    "[cli][checkpoint][faults]") {
  const auto dir = saae::test::scratch_dir("train_fsize");
  const std::string out = (dir / "c.safetensors").string(), err = (dir / "stderr.txt").string(),
                    ckpt = saae::checkpoint_path_for(out);
  kill_after_first_checkpoint(out, err);
  const std::string previous_model = "the model file of an earlier run";
  saae::write_file_atomic(out, previous_model);
  const std::string previous_ckpt = saae::read_file(ckpt);
  REQUIRE(previous_ckpt.size() > 64 * 1024);

  // 64 KiB: less than a checkpoint or a model file, more than the log.
  const int code = run_saae_limited(train_args(out, {"--resume", "--checkpoint-every", "300steps"}),
                                    err, 64 * 1024);
  const std::string log = saae::read_file(err);
  INFO(log);
  CHECK(code == 1);
  CHECK_THAT(log, Catch::Contains("checkpoint failed, training goes on") && Catch::Contains(ckpt));
  CHECK_THAT(log, Catch::Contains("training finished; save failed") && Catch::Contains(out));
  CHECK_THAT(log, Catch::Contains("the model was not saved to " + out));
  CHECK(saae::read_file(out) == previous_model);
  CHECK(saae::read_file(ckpt) == previous_ckpt);
  // No temporary file is left beside them.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    CHECK((name == "c.safetensors" || name == "c.ckpt" || name == "stderr.txt" || name == "c.csv"));
  }
}
