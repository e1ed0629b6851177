// write_file_atomic: the target holds the old or the new bytes, and the
// temporary files of writers that were killed before their rename are
// cleaned up by the next successful save, never those of a live process.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "tests/test_paths.h"

namespace fs = std::filesystem;

TEST_CASE("write_file_atomic replaces the target and removes dead writers' temporary files", "[atomic]") {
  const auto dir = saae::test::scratch_dir("atomic_stale_tmp");
  const std::string target = (dir / "model.safetensors").string();
  // A process id that is certainly free: a child that has exited and been reaped.
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) ::_exit(0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  const std::string dead = std::to_string(child), self = std::to_string(::getpid());
  const std::vector<std::string> stale = {"model.safetensors.tmp." + dead + ".77", "model.safetensors.tmp." + dead};
  const std::vector<std::string> kept = {
      "model.safetensors.tmp." + self + ".5",  // this process: perhaps another thread's save in flight
      "model.safetensors.tmp.1.1",             // pid 1 is alive
      "model.safetensors.tmpx",                // not a temporary of ours
      "model.safetensors.tmp.12ab",            // not a pid
      "other.safetensors.tmp." + dead + ".1"}; // another target's
  for (const auto& n : stale) saae::write_file_atomic((dir / n).string(), "half");
  for (const auto& n : kept) saae::write_file_atomic((dir / n).string(), "keep");
  saae::write_file_atomic(target, "new model");
  CHECK(saae::read_file(target) == "new model");
  for (const auto& n : stale) CHECK_FALSE(fs::exists(dir / n));
  for (const auto& n : kept) CHECK(fs::exists(dir / n));
  // A failed write leaves the target and the survivors as they were.
  CHECK_THROWS_AS(saae::write_file_atomic((dir / "missing-folder" / "x").string(), "y"), saae::Error);
  CHECK(saae::read_file(target) == "new model");
}
