// saae export-windows, run in-process with its output captured.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "app/cli/commands.h"
#include "core/model/window_export.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

TEST_CASE("saae export-windows writes the demo's windows and reports their counts", "[cli]") {
  const auto dir = saae::test::scratch_dir("cli-export-windows");
  const std::string path = (dir / "w.safetensors").string();
  const saae::test::Run r =
      saae::test::run(saae::app::cmd_export_windows,
                      {"export-windows", "--data", "demo", "-o", path, "--window", "16"}, dir);
  REQUIRE(r.code == 0);
  const saae::WindowFile w = saae::load_window_file(path);
  CHECK(w.metadata.at("window") == "16");
  CHECK(w.metadata.at("stride") == "4");
  CHECK(r.err.find("train " + std::to_string(w.clips[0].size()) + " clips, " +
                   std::to_string(w.sets[0].count()) + " windows") != std::string::npos);
  CHECK(r.err.find("statistics of") != std::string::npos);  // a progress line
}

TEST_CASE("saae export-windows names a missing folder and exits 2 on usage errors", "[cli]") {
  const auto dir = saae::test::scratch_dir("cli-export-windows-bad");
  const std::string missing = (dir / "missing").string();
  const saae::test::Run bad = saae::test::run(
      saae::app::cmd_export_windows,
      {"export-windows", "--data", missing, "-o", (dir / "w.safetensors").string()}, dir);
  CHECK(bad.code == 1);
  CHECK(bad.err.find(missing) != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "w.safetensors"));
  CHECK(saae::test::run(saae::app::cmd_export_windows, {"export-windows", "--data", "demo"}, dir)
            .code == 2);
  CHECK(saae::test::run(saae::app::cmd_export_windows, {"export-windows", "--help"}, dir).code ==
        0);
}
