// `saae experiment paper` end to end on the demo corpus in the tiny
// configuration: exit codes, the report and the JSON it writes.
#include <catch2/catch.hpp>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/model/model_file.h"
#ifdef SAAE_HAVE_RENDER
#include "render/image.h"
#endif
#include "tests/test_paths.h"

namespace {
int run_experiment(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return saae::app::cmd_experiment(static_cast<int>(args.size()), argv.data());
}
std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("saae experiment: usage errors and bad data", "[cli][experiment]") {
  CHECK(run_experiment({"experiment", "--help"}) == 0);
  CHECK(run_experiment({"experiment", "paper", "--out", "x"}) == 2);             // no --data
  CHECK(run_experiment({"experiment", "nosuch", "--data", "demo", "--out", "x"}) == 2);
  const auto dir = saae::test::scratch_dir("cli_experiment_bad");
  CHECK(run_experiment({"experiment", "paper", "--data", (dir / "missing").string(), "--out",
                        (dir / "out").string(), "--config", "tiny"}) == 1);
  CHECK_FALSE(std::filesystem::exists(dir / "out" / "report.md"));
}

TEST_CASE("saae experiment paper writes the report and the JSON on the demo corpus", "[cli][experiment]") {
  const auto dir = saae::test::scratch_dir("cli_experiment_demo");
  const std::string out = (dir / "out").string();
  REQUIRE(run_experiment({"experiment", "paper", "--data", "demo", "--out", out, "--config", "tiny", "--epochs",
                          "1", "--max-steps", "20", "--n-gen", "150", "--n-metric", "40", "--seeds", "2",
                          "--evaluator-epochs", "1"}) == 0);
  const std::string report = slurp(dir / "out" / "report.md");
  CHECK(report.find("1704.85") != std::string::npos);  // the paper's column beside ours
  CHECK(report.find("| Seq2Seq |") != std::string::npos);
  CHECK(report.find("| SAAE |") != std::string::npos);
  const auto j = nlohmann::json::parse(slurp(dir / "out" / "eval.json"));
  // The conditional SAAE twice: z near its label pairs' codes, and z ~ prior.
  REQUIRE(j.at("models").size() == 4);
  CHECK(j["models"][0]["model"] == "seq2seq");
  CHECK(j["models"][1]["model"] == "saae");
  CHECK(j["models"][2]["model"] == "csaae");
  CHECK(j["models"][3]["model"] == "csaae");
  CHECK(j["models"][2].contains("emotion_acc"));
  CHECK(j["models"][3].contains("emotion_acc"));
  CHECK(j["models"][2]["parzen_ll"].get<double>() != j["models"][3]["parzen_ll"].get<double>());
  CHECK(report.find("| conditional SAAE, z ~ prior |") != std::string::npos);
  CHECK(j["models"][1]["fid"]["n"] == 2);
  CHECK(std::filesystem::exists(dir / "out" / "evaluator.safetensors"));
  CHECK(report.find("reconstruction MSE") != std::string::npos);
  // The three trained models are kept and load; the csaae with its label latents.
  for (const char* kind : {"seq2seq", "saae", "csaae"}) {
    const auto path = dir / "out" / (std::string(kind) + ".safetensors");
    REQUIRE(std::filesystem::exists(path));
    const saae::ModelBundle b = saae::load_model_file(path.string());
    CHECK(saae::model_kind_name(b.model.config.kind) == std::string(kind));
    CHECK(b.label_latents.has_value() == (std::string(kind) == "csaae"));
  }
  CHECK((report.find("of the evaluator's real accuracy for activity") != std::string::npos ||
         report.find("not measurable for activity") != std::string::npos));
#ifdef SAAE_HAVE_RENDER
  // Fig. 2: one contact-sheet row per (activity, emotion), two of each.
  const auto fig = dir / "out" / "fig2-generated.png";
  REQUIRE(std::filesystem::exists(fig));
  CHECK(report.find("![generated clips](fig2-generated.png)") != std::string::npos);
  const saae::Image img = saae::read_png(fig.string());
  CHECK(img.width == 6 * 160);
  REQUIRE(img.height >= 4 * 200);
  // The four rows are four different generated clips, not one drawn four times.
  long differ = 0;
  const int rh = img.height / 4;
  for (int y = 0; y < rh; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t *a = img.pixel(x, y), *b = img.pixel(x, y + 3 * rh);
      const int d = std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
      differ += d > 30;
    }
  CHECK(differ > 500);
#endif
}

TEST_CASE("saae experiment paper --split-by take holds a take number out of training",
          "[cli][experiment]") {
  const auto dir = saae::test::scratch_dir("cli_experiment_take");
  const std::string out = (dir / "out").string();
  REQUIRE(run_experiment({"experiment",
                          "paper",
                          "--data",
                          "demo",
                          "--out",
                          out,
                          "--config",
                          "tiny",
                          "--epochs",
                          "1",
                          "--max-steps",
                          "10",
                          "--n-gen",
                          "100",
                          "--n-metric",
                          "30",
                          "--seeds",
                          "2",
                          "--evaluator-epochs",
                          "1",
                          "--split-by",
                          "take"}) == 0);
  const std::string report = slurp(dir / "out" / "report.md");
  CHECK(report.find("--split-by take") != std::string::npos);
  CHECK(report.find("split by take: no test take number was seen in training") !=
        std::string::npos);
  const saae::ModelBundle b = saae::load_model_file((dir / "out" / "saae.safetensors").string());
  REQUIRE(b.training_data);
  CHECK(b.training_data->split_by == saae::SplitBy::take);
  REQUIRE(b.training_data->test_takes.size() == 1);
  for (int t : b.training_data->train_takes) CHECK(t != b.training_data->test_takes[0]);
  CHECK(report.find("takes " + std::to_string(b.training_data->test_takes[0]) + " in test") !=
        std::string::npos);
  const auto j = nlohmann::json::parse(slurp(dir / "out" / "eval.json"));
  for (const auto& m : j.at("models")) CHECK(m.at("novelty").get<double>() > 0);
}
