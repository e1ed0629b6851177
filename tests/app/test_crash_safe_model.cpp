// Crash safety of model files, tested on the real `saae` executable: a
// training run killed with SIGKILL at any moment (mid-epoch, mid-save) must
// leave a model file that loads, and every command that takes a model must
// refuse an empty or random file with exit code 1 and a message naming it.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/model/model_file.h"
#include "tests/app/child_process.h"
#include "tests/test_paths.h"

namespace {

namespace fs = std::filesystem;

using saae::test::saae_exe;
using saae::test::wait_exit;
using saae::test::wait_for_text;

// Starts `saae ARGS...` with stdout and stderr sent to `log`.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  return saae::test::spawn_saae(args, log.string(), log.string());
}

std::vector<std::string> train_args(const std::string& model, int epochs, int seed = 1) {
  return {"train", "--data", "demo", "--model", "csaae", "--config", "tiny", "--min-steps", "0", "--epochs", std::to_string(epochs),
          "--threads", "1", "--save-every", "1", "--seed", std::to_string(seed), "--out", model};
}

}  // namespace

TEST_CASE("saae train killed with SIGKILL at random moments always leaves a model file that loads",
          "[cli][train][crash]") {
  REQUIRE(fs::exists(saae_exe()));
  const auto dir = saae::test::scratch_dir("kill_during_save");
  const std::string model = (dir / "model.safetensors").string();
  // One complete run first, so that every kill has a previous file to spoil.
  REQUIRE(wait_exit(spawn(train_args(model, 1), dir / "first.log")) == 0);
  REQUIRE_NOTHROW(saae::load_model_file(model));

  std::mt19937 rng(20261214);
  // Each kill comes at a random moment up to about two epochs after the
  // first epoch's save, whatever the machine's load: the moments are spread
  // over training steps and saves alike.
  std::uniform_int_distribution<int> delay_ms(0, 3000);
  std::string last = saae::read_file(model);
  int replaced = 0;  // kills after which a newer model stood in the file
  for (int kill = 0; kill < 20; ++kill) {
    // A seed of its own, so that its saves differ from every earlier run's.
    // A log of its own, so that no earlier run's lines are mistaken for its.
    const fs::path log = dir / ("killed-" + std::to_string(kill) + ".log");
    const pid_t pid = spawn(train_args(model, 1000, 100 + kill), log);
    REQUIRE(wait_for_text(pid, log.string(), "epoch 2/"));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    ::kill(pid, SIGKILL);
    REQUIRE(wait_exit(pid) == 128 + SIGKILL);
    INFO("kill " << kill);
    REQUIRE(fs::exists(model));
    CHECK_NOTHROW(saae::load_model_file(model));
    const std::string now = saae::read_file(model);
    if (now != last) ++replaced;
    last = now;
  }
  // Every run saved at least once before its kill (the file changed), so
  // each kill spoiled a file that a save of that run had written.
  CHECK(replaced == 20);
  // The next complete run removes whatever temporary files the killed ones left.
  REQUIRE(wait_exit(spawn(train_args(model, 1), dir / "last.log")) == 0);
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("every command that takes a model refuses an empty or random file with exit 1", "[cli][damage]") {
  REQUIRE(fs::exists(saae_exe()));
  const auto dir = saae::test::scratch_dir("cli_empty_random_model");
  const std::string empty = (dir / "empty.safetensors").string();
  const std::string random = (dir / "random.safetensors").string();
  const std::string huge = (dir / "huge.safetensors").string();
  saae::write_file_atomic(empty, "");
  std::mt19937 rng(7);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  saae::write_file_atomic(random, noise);
  // A header that claims a (2^20, 2^20) tensor over 8 bytes of data: the
  // loader must refuse it from the header, without allocating 4 TiB.
  std::string header =
      R"({"__metadata__": {"format": "saae-model"}, "enc.weight_ih_l0": {"dtype": "F32", "shape": [1048576, 1048576], "data_offsets": [0, 8]}})";
  while (header.size() % 8) header += ' ';
  std::string bytes;
  for (int i = 0; i < 8; ++i) bytes += static_cast<char>((header.size() >> (8 * i)) & 0xff);
  saae::write_file_atomic(huge, bytes + header + std::string(8, '\0'));
  CHECK_THROWS_WITH(saae::load_model_file(huge), Catch::Contains(huge) && Catch::Contains("shape"));

  // A clip for restyle and encode.
  const std::string clip = (dir / "clip.bvh").string();
  saae::write_file_atomic(clip,
                          "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
                          "Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\n"
                          "Frame Time: 0.0333333\n0 0 0 0 0 0\n");
  const std::string out = (dir / "out.bvh").string();
  for (const std::string& bad : {empty, random, huge}) {
    std::vector<std::vector<std::string>> commands{
        {"generate", bad, "--activity", "walk", "--emotion", "sad", "-o", out},
        {"restyle", bad, clip, "--from-activity", "walk", "--from-emotion", "sad", "--emotion", "happy", "-o", out},
        {"encode", bad, clip},
        {"eval", bad, "--data", "demo", "--n-gen", "10"}};
#ifdef SAAE_HAVE_RENDER
    commands.push_back({"render", bad, "--activity", "walk", "--emotion", "sad", "-o", out + ".png"});
#endif
    for (const auto& args : commands) {
      INFO(args[0] << " " << bad);
      const fs::path log = dir / "cmd.log";
      CHECK(wait_exit(spawn(args, log)) == 1);
      CHECK_THAT(saae::read_file(log.string()), Catch::Contains(bad));
    }
  }
  CHECK(!fs::exists(out));
  CHECK(!fs::exists(out + ".png"));
}
