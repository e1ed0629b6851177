// saae eval on model files written by saae train (tiny configuration, demo
// corpus): the JSON's fields, the evaluator cache and bad input.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/data/demo_corpus.h"
#include "core/data/split.h"
#include "core/model/model_file.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

namespace {

using Run = saae::test::Run;
using saae::test::run;

std::string train_tiny(const std::filesystem::path& dir, const std::string& kind) {
  const std::string model = (dir / (kind + ".safetensors")).string();
  const Run r = run(saae::app::cmd_train,
                    {"train", "--data", "demo", "--model", kind, "--config", "tiny", "--epochs", "1", "--min-steps", "0", "--threads",
                     "1", "--seed", "1", "--out", model},
                    dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  return model;
}

}  // namespace

TEST_CASE("saae eval prints a models list with the Parzen figures and reuses its evaluator", "[cli][eval]") {
  const auto dir = saae::test::scratch_dir("cli_eval_models");
  const std::string s2s = train_tiny(dir, "seq2seq"), cs = train_tiny(dir, "csaae");
  const std::string ev = (dir / "ev.safetensors").string();
  const std::vector<std::string> args{"eval", s2s, cs, "--data", "demo", "--json", "--n-gen", "120", "--n-metric",
                                      "30", "--seeds", "2", "--evaluator-epochs", "1", "--evaluator", ev,
                                      "--out", (dir / "report.md").string()};
  const Run r = run(saae::app::cmd_eval, args, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  // The csaae twice (--latent both): z near its label pairs' codes, z ~ prior.
  REQUIRE(j.at("models").size() == 3);
  CHECK(j["models"][0]["model"] == "seq2seq");
  CHECK(j["models"][1]["model"] == "csaae");
  CHECK(j["models"][2]["model"] == "csaae");
  CHECK(j["models"][2]["name"] == "csaae, z ~ prior");
  CHECK(j["models"][1]["parzen_ll"].get<double>() != j["models"][2]["parzen_ll"].get<double>());
  for (const auto& m : j["models"]) {
    CHECK(std::isfinite(m.at("parzen_ll").get<double>()));
    CHECK(m.at("parzen_se").get<double>() > 0);
    CHECK(m.at("fid").at("n") == 2);
  }
  CHECK_FALSE(j["models"][0].contains("activity_acc"));
  CHECK(j["models"][1].contains("activity_acc"));
  CHECK(j["models"][1].contains("restyle_emotion_acc"));
  CHECK(std::filesystem::exists(dir / "report.md"));
  CHECK(r.err.find("evaluator: training") != std::string::npos);

  // Same data: the cached evaluator is reused, and the figures are the same.
  const Run again = run(saae::app::cmd_eval, args, dir);
  REQUIRE(again.code == 0);
  CHECK(again.err.find("evaluator: reusing") != std::string::npos);
  const auto j2 = nlohmann::json::parse(again.out);
  CHECK(j2["models"][0]["parzen_ll"].get<double>() == Approx(j["models"][0]["parzen_ll"].get<double>()));

  // --latent picks one of the two; 'label' gives the first csaae row's figures.
  std::vector<std::string> label_args = args;
  label_args.insert(label_args.end(), {"--latent", "label"});
  const Run one = run(saae::app::cmd_eval, label_args, dir);
  REQUIRE(one.code == 0);
  const auto j3 = nlohmann::json::parse(one.out);
  REQUIRE(j3.at("models").size() == 2);
  CHECK(j3["models"][1]["parzen_ll"].get<double>() == Approx(j["models"][1]["parzen_ll"].get<double>()));

  // A csaae file without label latents (an earlier version's) gets them
  // fitted to the training windows' codes, the same ones training fitted.
  saae::ModelBundle bare = saae::load_model_file(cs);
  REQUIRE(bare.label_latents);
  bare.label_latents.reset();
  const std::string bare_path = (dir / "bare.safetensors").string();
  saae::save_model_file(bare_path, bare);
  REQUIRE_FALSE(saae::load_model_file(bare_path).label_latents);
  std::vector<std::string> bare_args = label_args;
  bare_args[2] = bare_path;
  const Run fitted = run(saae::app::cmd_eval, bare_args, dir);
  REQUIRE(fitted.code == 0);
  CHECK(fitted.err.find("fitting its label latents") != std::string::npos);
  const auto j4 = nlohmann::json::parse(fitted.out);
  CHECK(j4["models"][1]["parzen_ll"].get<double>() == Approx(j["models"][1]["parzen_ll"].get<double>()));
}

TEST_CASE("saae eval: usage errors and files that are not models", "[cli][eval]") {
  const auto dir = saae::test::scratch_dir("cli_eval_bad");
  const std::string junk = (dir / "junk.safetensors").string();
  saae::write_file_atomic(junk, "not a model");
  CHECK(run(saae::app::cmd_eval, {"eval", junk}, dir).code == 2);  // no --data
  const Run r = run(saae::app::cmd_eval, {"eval", junk, "--data", "demo"}, dir);
  CHECK(r.code == 1);
  CHECK(r.err.find("junk.safetensors") != std::string::npos);
  CHECK(run(saae::app::cmd_eval, {"eval", "--help"}, dir).code == 0);
}

TEST_CASE("saae eval-clips checks every asked pair's long clip and loop against the real clips",
          "[cli][eval]") {
  const auto dir = saae::test::scratch_dir("cli_eval_clips");
  const std::string cs = train_tiny(dir, "csaae");
  const std::vector<std::string> args{
      "eval-clips",   cs,         "--data",     "demo",  "--seconds", "3", "--loop-frames", "40",
      "--activities", "walk,bow", "--emotions", "happy", "--json"};
  const Run r = run(saae::app::cmd_eval_clips, args, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.at("models").size() == 1);
  const auto& m = j["models"][0];
  CHECK(m.at("model") == cs);
  CHECK(m.at("seconds") == 3.0);
  REQUIRE(m.at("pairs").size() == 2);
  CHECK(m["pairs"][1].at("activity") == "bow");
  CHECK(m["pairs"][1].at("real_clips") == 3);  // the demo's three takes of the pair
  for (const auto& p : m["pairs"]) {
    CHECK(p.at("median_angular_speed").get<double>() > 0);
    CHECK(p.at("motion_ratio").get<double>() ==
          Approx(p["median_angular_speed"].get<double>() /
                 p["real_median_angular_speed"].get<double>()));
    CHECK(p.contains("loop_gap_over_step"));
  }
  CHECK(r.err.find("eval-clips: walk/happy: motion") != std::string::npos);
  // The markdown report names the counts; bad input is an error that says what.
  const Run md =
      run(saae::app::cmd_eval_clips,
          {"eval-clips", cs, "--data", "demo", "--seconds", "2", "--loop-frames", "0",
           "--activities", "walk", "--emotions", "sad", "--out", (dir / "clips.md").string()},
          dir);
  REQUIRE(md.code == 0);
  CHECK(md.out.find("both: **") != std::string::npos);
  CHECK(md.out.find("loops closing") == std::string::npos);
  CHECK(saae::read_file((dir / "clips.md").string()) == md.out);
  const Run bad = run(saae::app::cmd_eval_clips,
                      {"eval-clips", cs, "--data", "demo", "--emotions", "glum"}, dir);
  CHECK(bad.code == 1);
  CHECK(bad.err.find("unknown emotion 'glum'") != std::string::npos);
  const Run s2s = run(saae::app::cmd_eval_clips,
                      {"eval-clips", train_tiny(dir, "seq2seq"), "--data", "demo"}, dir);
  CHECK(s2s.code == 1);
  CHECK(s2s.err.find("needs a csaae") != std::string::npos);
}

TEST_CASE("saae train --split-by take records its split, and saae eval measures novelty against it",
          "[cli][eval][novelty]") {
  const auto dir = saae::test::scratch_dir("cli_eval_novelty");
  const std::string model = (dir / "take.safetensors").string();
  const Run trained = run(
      saae::app::cmd_train,
      {"train", "--data", "demo", "--model", "csaae", "--config", "tiny", "--epochs", "1",
       "--min-steps", "0", "--threads", "1", "--seed", "1", "--split-by", "take", "--out", model},
      dir);
  INFO(trained.err);
  REQUIRE(trained.code == 0);
  CHECK(trained.err.find("split by take") != std::string::npos);
  const saae::ModelBundle b = saae::load_model_file(model);
  REQUIRE(b.training_data);
  CHECK(b.training_data->split_by == saae::SplitBy::take);
  CHECK(b.training_data->source == "demo");
  // The demo corpus has three takes of every label pair: one take number each side.
  REQUIRE(b.training_data->train_takes.size() == 1);
  CHECK(b.training_data->train.size() == 36);
  for (const std::string& name : b.training_data->train)
    CHECK(saae::take_number(name) == b.training_data->train_takes[0]);

  const std::string ev = (dir / "ev.safetensors").string();
  auto eval_args = [&](const std::string& data) {
    return std::vector<std::string>{"eval",   model,
                                    "--data", data,
                                    "--json", "--latent",
                                    "prior",  "--n-gen",
                                    "100",    "--n-metric",
                                    "30",     "--seeds",
                                    "2",      "--evaluator-epochs",
                                    "1",      "--evaluator",
                                    ev,       "--split",
                                    "all"};
  };
  // Every clip scored, the training take among them: novelty still measures
  // against the training windows, with the other takes as the reference.
  const Run all = run(saae::app::cmd_eval, eval_args("demo"), dir);
  INFO(all.err);
  REQUIRE(all.code == 0);
  CHECK(all.err.find("split by take, as") != std::string::npos);
  const auto j = nlohmann::json::parse(all.out);
  REQUIRE(j["models"][0].contains("novelty"));
  CHECK(j["models"][0]["novelty"].get<double>() > 0.05);
  CHECK(all.err.find("the 36 training clips its file records (split by take") != std::string::npos);

  // Other takes of the same labels: no novelty without the training folder...
  const auto other = dir / "other";
  saae::save_demo_corpus(other.string(), {.seed = 5, .takes = 3});
  const Run blind = run(saae::app::cmd_eval, eval_args(other.string()), dir);
  INFO(blind.err);
  REQUIRE(blind.code == 0);
  CHECK_FALSE(nlohmann::json::parse(blind.out)["models"][0].contains("novelty"));
  CHECK(blind.err.find("novelty cannot be measured and is left out") != std::string::npos);
  CHECK(blind.err.find("--train-data") != std::string::npos);
  // ...and with it, against the windows of the demo corpus it trained on.
  std::vector<std::string> with_train = eval_args(other.string());
  with_train.insert(with_train.end(), {"--train-data", "demo"});
  const Run seen = run(saae::app::cmd_eval, with_train, dir);
  INFO(seen.err);
  REQUIRE(seen.code == 0);
  const auto js = nlohmann::json::parse(seen.out);
  REQUIRE(js["models"][0].contains("novelty"));
  CHECK(js["models"][0]["novelty"].get<double>() > 0.05);
  CHECK(seen.err.find("in demo)") != std::string::npos);

  // A model evaluated on a split that holds clips it trained on is warned of.
  std::vector<std::string> clip_split = eval_args("demo");
  clip_split.resize(clip_split.size() - 2);  // --split test
  clip_split.insert(clip_split.end(), {"--split-by", "clip"});
  const Run mixed = run(saae::app::cmd_eval, clip_split, dir);
  REQUIRE(mixed.code == 0);
  CHECK(mixed.err.find("warning: " + model + " trained on") != std::string::npos);
  CHECK(mixed.err.find("--split-by take --seed 1") != std::string::npos);
}
