// saae train, generate, restyle and encode, run in-process on the demo
// corpus with the tiny configuration (one epoch: about a second).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/data/demo_corpus.h"
#include "core/eval/metrics.h"
#include "core/formats/bvh.h"
#include "core/model/model_file.h"
#include "core/model/trainer.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

namespace {

using Run = saae::test::Run;
using saae::test::run;

// Trains a tiny model on the demo corpus for one epoch.
std::string train_tiny(const std::filesystem::path& dir, const std::string& kind,
                       const std::string& prior = "gaussian") {
  const std::string model = (dir / (kind + ".safetensors")).string();
  const Run r = run(saae::app::cmd_train,
                    {"train", "--data", "demo", "--model", kind, "--config", "tiny", "--epochs", "1", "--min-steps", "0",
                     "--threads", "1", "--seed", "4", "--prior", prior, "--out", model},
                    dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  return model;
}

// A demo clip as a BVH file (walk, sad).
std::string demo_clip(const std::filesystem::path& dir) {
  saae::DemoCorpusOptions o;
  o.takes = 1;
  const auto motions = saae::demo_motions(o);
  for (const auto& m : motions) {
    if (m.name.rfind("walk_sad", 0) == 0) {
      const std::string path = (dir / "walk_sad.bvh").string();
      saae::save_bvh(path, m.motion);
      return path;
    }
  }
  FAIL("no walk_sad clip in the demo corpus");
  return "";
}

}  // namespace

TEST_CASE("saae train on the demo corpus writes a loadable model and a loss CSV", "[cli][train]") {
  const auto dir = saae::test::scratch_dir("cli_train");
  const std::string model = train_tiny(dir, "csaae");
  const saae::ModelBundle b = saae::load_model_file(model);
  CHECK(b.model.config.kind == saae::ModelKind::csaae);
  CHECK(b.model.config.T == 16);
  CHECK(b.activities == saae::demo_activities());
  CHECK(b.emotions == saae::demo_emotions());
  CHECK(b.training.epochs == 1);
  CHECK(b.training.steps > 0);
  CHECK(b.pca.has_value());
  CHECK(b.skeleton.joint_count() == saae::demo_skeleton().joint_count());

  const std::string csv = saae::read_file((dir / "csaae.csv").string());
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  CHECK(line == "kind,epoch,step,L_rec,L_D,L_G,disc_acc,val_L_rec");
  long steps = 0, epochs = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("step,", 0) == 0) ++steps;
    if (line.rfind("epoch,", 0) == 0) ++epochs;
  }
  CHECK(steps == b.training.steps);
  CHECK(epochs == 1);

  // A seq2seq model carries the Gaussian it samples from.
  CHECK(saae::load_model_file(train_tiny(dir, "seq2seq")).gaussian.has_value());
  // Bad input is refused with exit 1 (or 2 for usage) and no model file.
  const std::string none = (dir / "none.safetensors").string();
  CHECK(run(saae::app::cmd_train, {"train", "--data", (dir / "nowhere").string(), "--out", none}, dir)
            .code == 1);
  CHECK(run(saae::app::cmd_train, {"train", "--data", "demo", "--model", "gan", "--out", none}, dir)
            .code == 2);
  CHECK(!std::filesystem::exists(none));
}

TEST_CASE("saae train sizes the default network to a small corpus, and --hidden still rules",
          "[cli][train]") {
  const auto dir = saae::test::scratch_dir("cli_train_sizing");
  const auto train = [&](const std::string& name, std::vector<std::string> extra) {
    const std::string model = (dir / (name + ".safetensors")).string();
    std::vector<std::string> args = {"train",    "--data", "demo",        "--model", "csaae",
                                     "--epochs", "1",      "--min-steps", "2",       "--threads",
                                     "1",        "--out",  model};
    args.insert(args.end(), extra.begin(), extra.end());
    const Run r = run(saae::app::cmd_train, args, dir);
    INFO(r.err);
    REQUIRE(r.code == 0);
    return saae::load_model_file(model).model.config;
  };
  // The demo corpus's 338 training windows make a small corpus.
  const saae::ModelConfig defaults = train("auto", {});
  CHECK(defaults.H == saae::kTrainingDefaults.small_corpus_hidden);
  CHECK(train("wide", {"--hidden", "256"}).H == 256);
  // Another configuration keeps its own width.
  CHECK(train("tiny", {"--config", "tiny"}).H ==
        saae::model_preset("tiny", saae::ModelKind::csaae, 1, 1, 1).H);
  // A small corpus trains with the velocity and amplitude terms, each
  // weight given on its own still rules, and the file says what they were.
  CHECK(defaults.velocity_loss == saae::kTrainingDefaults.small_corpus_velocity_loss);
  CHECK(defaults.amplitude_loss == saae::kTrainingDefaults.small_corpus_amplitude_loss);
  REQUIRE(defaults.velocity_loss > 0.0f);
  REQUIRE(defaults.amplitude_loss > 0.0f);
  const saae::ModelConfig velocity = train("velocity", {"--velocity-loss", "10"});
  CHECK(velocity.velocity_loss == 10.0f);
  CHECK(velocity.amplitude_loss == defaults.amplitude_loss);
  const saae::ModelConfig reference =
      train("reference", {"--velocity-loss", "0", "--amplitude-loss", "0"});
  CHECK(reference.velocity_loss == 0.0f);
  CHECK(reference.amplitude_loss == 0.0f);
  // Another configuration keeps the reference loss.
  const saae::ModelConfig small = train("small", {"--config", "small"});
  CHECK(small.velocity_loss == 0.0f);
  CHECK(small.amplitude_loss == 0.0f);
}

TEST_CASE("saae generate with an unknown label exits 1 and lists the known ones", "[cli][generate]") {
  const auto dir = saae::test::scratch_dir("cli_generate_labels");
  const std::string model = train_tiny(dir, "csaae");
  const std::string out = (dir / "out.bvh").string();
  Run r = run(saae::app::cmd_generate,
              {"generate", model, "--activity", "walk", "--emotion", "ecstatic", "-o", out}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("unknown emotion 'ecstatic'"));
  CHECK_THAT(r.err, Catch::Contains("neutral, happy, sad, angry, proud, tired"));
  r = run(saae::app::cmd_generate,
          {"generate", model, "--activity", "swim", "--emotion", "sad", "-o", out}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("walk, run, jump, wave, bow, lift"));
  r = run(saae::app::cmd_generate, {"generate", model, "--emotion", "sad", "-o", out}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("needs --activity"));
  CHECK(!std::filesystem::exists(out));
}

TEST_CASE("saae generate writes a BVH clip of the requested length", "[cli][generate]") {
  const auto dir = saae::test::scratch_dir("cli_generate");
  const std::string model = train_tiny(dir, "csaae");
  auto gen = [&](const std::string& name, std::vector<std::string> extra) {
    const std::string out = (dir / name).string();
    std::vector<std::string> args{"generate", model, "--activity", "walk", "--emotion", "happy",
                                  "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Run r = run(saae::app::cmd_generate, args, dir);
    INFO(r.err);
    REQUIRE(r.code == 0);
    return saae::load_bvh(out).motion;
  };
  // 50 frames with windows of 16: four stitched windows.
  const saae::Motion a = gen("a.bvh", {"--frames", "50", "--seed", "1"});
  CHECK(a.frames == 50);
  CHECK(a.skeleton.joint_count() == saae::demo_skeleton().joint_count());
  CHECK(a.frame_time == Approx(1.0 / 30));
  const saae::Motion same = gen("same.bvh", {"--frames", "50", "--seed", "1"});
  const saae::Motion other = gen("other.bvh", {"--frames", "50", "--seed", "2"});
  CHECK(saae::read_file((dir / "a.bvh").string()) == saae::read_file((dir / "same.bvh").string()));
  CHECK(saae::read_file((dir / "a.bvh").string()) != saae::read_file((dir / "other.bvh").string()));
  CHECK(gen("short.bvh", {"--frames", "7"}).frames == 7);
  CHECK(gen("long.bvh", {"--frames", "400"}).frames == 400);
  // A given code: Z = 8 values in the tiny configuration.
  CHECK(gen("z.bvh", {"--z", "0,0.5,-1,0,0,0.25,0,1"}).frames == 16);
  const Run bad = run(saae::app::cmd_generate,
                      {"generate", model, "--activity", "walk", "--emotion", "happy", "--z", "1,2",
                       "-o", (dir / "bad.bvh").string()},
                      dir);
  CHECK(bad.code == 1);
  CHECK_THAT(bad.err, Catch::Contains("Z = 8"));
  // The trained csaae carries its label latents; --latent prior ignores them
  // (another clip from the same seed), --latent label is the default.
  REQUIRE(saae::load_model_file(model).label_latents);
  gen("prior.bvh", {"--frames", "50", "--seed", "1", "--latent", "prior"});
  gen("label.bvh", {"--frames", "50", "--seed", "1", "--latent", "label"});
  CHECK(saae::read_file((dir / "label.bvh").string()) == saae::read_file((dir / "a.bvh").string()));
  CHECK(saae::read_file((dir / "prior.bvh").string()) != saae::read_file((dir / "a.bvh").string()));
  CHECK(run(saae::app::cmd_generate,
            {"generate", model, "--activity", "walk", "--emotion", "happy", "--latent", "mode", "-o",
             (dir / "x.bvh").string()},
            dir)
            .code == 2);
}

TEST_CASE("saae generate makes seconds, loops and sequences, feet locked unless asked not to", "[cli][generate]") {
  const auto dir = saae::test::scratch_dir("cli_generate_plan");
  const std::string model = train_tiny(dir, "csaae");
  auto gen = [&](const std::string& name, std::vector<std::string> args, int want_code = 0) {
    const std::string out = (dir / name).string();
    args.insert(args.begin(), {"generate", model});
    args.insert(args.end(), {"-o", out});
    const Run r = run(saae::app::cmd_generate, args, dir);
    INFO(r.err);
    REQUIRE(r.code == want_code);
    return std::make_pair(r.err, want_code == 0 ? saae::load_bvh(out).motion : saae::Motion{});
  };
  // 30 fps: 2.5 s is 75 frames; the sequence's 3 + 2 + 2 s are 210.
  CHECK(gen("s.bvh", {"--activity", "walk", "--emotion", "sad", "--seconds", "2.5"}).second.frames == 75);
  const saae::Motion seq = gen("q.bvh", {"--sequence", "walk:neutral:3,run:angry:2,bow:sad:2"}).second;
  CHECK(seq.frames == 210);
  const saae::Motion loop =
      gen("l.bvh", {"--activity", "walk", "--emotion", "happy", "--frames", "90", "--loop", "--no-foot-lock"}).second;
  CHECK(loop.frames == 90);
  CHECK(saae::motion_stats(loop).loop_gap_over_step < 1.5);
  // The lock moves the legs, and lowers a body that floats (a one-epoch
  // model's often does; the lock itself is tested in core/motion): the root
  // keeps its ground track with and without it, and never goes up.
  const saae::Motion locked = gen("k.bvh", {"--activity", "run", "--emotion", "angry", "--frames", "60"}).second;
  const saae::Motion raw =
      gen("r.bvh", {"--activity", "run", "--emotion", "angry", "--frames", "60", "--no-foot-lock"}).second;
  REQUIRE(locked.frames == raw.frames);
  for (int f = 0; f < 60; f += 7) {
    const Eigen::Vector3f d = locked.translation(f, 0) - raw.translation(f, 0);
    CHECK(std::hypot(d.x(), d.z()) < 1e-3f);
    CHECK(d.y() < 1e-3f);
  }
  // Bad plans exit 1 naming what is wrong; conflicting options exit 2.
  CHECK_THAT(gen("x.bvh", {"--sequence", "walk:neutral:3,swim:sad:2"}, 1).first, Catch::Contains("swim"));
  CHECK_THAT(gen("x.bvh", {"--sequence", "walk:neutral"}, 1).first, Catch::Contains("activity:emotion:seconds"));
  CHECK_THAT(gen("x.bvh", {"--sequence", "walk:neutral:2", "--activity", "run"}, 1).first,
             Catch::Contains("leave out --activity"));
  gen("x.bvh", {"--sequence", "walk:neutral:2", "--frames", "20"}, 2);
}

TEST_CASE("saae restyle changes the output when the emotion changes", "[cli][restyle]") {
  const auto dir = saae::test::scratch_dir("cli_restyle");
  const std::string model = train_tiny(dir, "csaae");
  const std::string clip = demo_clip(dir);
  const int frames = saae::load_bvh(clip).motion.frames;
  auto restyle = [&](const std::string& emotion) {
    const std::string out = (dir / ("to_" + emotion + ".bvh")).string();
    const Run r = run(saae::app::cmd_restyle,
                      {"restyle", model, clip, "--from-activity", "walk", "--from-emotion", "sad",
                       "--emotion", emotion, "-o", out},
                      dir);
    INFO(r.err);
    REQUIRE(r.code == 0);
    return out;
  };
  const std::string happy = restyle("happy"), angry = restyle("angry"), happy2 = restyle("happy");
  CHECK(saae::load_bvh(happy).motion.frames == frames);
  CHECK(saae::read_file(happy) != saae::read_file(angry));
  CHECK(saae::read_file(happy) == saae::read_file(happy2));
  // Labels are required, and checked.
  const Run r = run(saae::app::cmd_restyle,
                    {"restyle", model, clip, "--from-activity", "walk", "--from-emotion", "glum",
                     "--emotion", "happy", "-o", (dir / "x.bvh").string()},
                    dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("unknown emotion 'glum'"));

  // Without --from-*, the labels come from walk/sad/ folders around the clip...
  std::filesystem::create_directories(dir / "walk" / "sad");
  const std::string filed = (dir / "walk" / "sad" / "clip.bvh").string();
  std::filesystem::copy_file(clip, filed);
  const std::string inferred = (dir / "inferred.bvh").string();
  const Run ri = run(saae::app::cmd_restyle, {"restyle", model, filed, "--emotion", "happy", "-o", inferred}, dir);
  INFO(ri.err);
  REQUIRE(ri.code == 0);
  CHECK_THAT(ri.err, Catch::Contains("is walk/sad (labels from its folders walk/sad)"));
  CHECK(saae::read_file(inferred) == saae::read_file(happy));
  // ...and a clip with nothing to tell needs the flags, saying so.
  const Run rn = run(saae::app::cmd_restyle, {"restyle", model, clip, "--emotion", "happy", "-o", inferred}, dir);
  CHECK(rn.code == 1);
  CHECK_THAT(rn.err, Catch::Contains("give --from-activity and --from-emotion"));

  // A clip shorter than the model's window of 16 frames, down to 8, is
  // held to one and comes back as long as it was; a shorter one is refused,
  // naming the file.
  const saae::Motion whole = saae::load_bvh(clip).motion;
  auto cut = [&](int n) {
    const std::string p = (dir / ("short" + std::to_string(n) + ".bvh")).string();
    saae::save_bvh(p, saae::motion_frames(whole, 20, n));
    return p;
  };
  for (int n : {8, 11}) {
    const std::string out = (dir / ("short_to_happy" + std::to_string(n) + ".bvh")).string();
    const Run rs = run(saae::app::cmd_restyle,
                       {"restyle", model, cut(n), "--from-activity", "walk", "--from-emotion",
                        "sad", "--emotion", "happy", "-o", out},
                       dir);
    INFO(rs.err);
    REQUIRE(rs.code == 0);
    CHECK(saae::load_bvh(out).motion.frames == n);
  }
  const std::string seven = cut(7);
  const Run r7 = run(saae::app::cmd_restyle,
                     {"restyle", model, seven, "--from-activity", "walk", "--from-emotion", "sad",
                      "--emotion", "happy", "-o", (dir / "x7.bvh").string()},
                     dir);
  CHECK(r7.code == 1);
  CHECK_THAT(r7.err, Catch::Contains(seven) && Catch::Contains("7 frames") &&
                         Catch::Contains("at least 8"));
  CHECK_FALSE(std::filesystem::exists(dir / "x7.bvh"));
}

TEST_CASE("saae encode prints one code per window", "[cli][encode]") {
  const auto dir = saae::test::scratch_dir("cli_encode");
  const std::string model = train_tiny(dir, "saae");
  const std::string clip = demo_clip(dir);
  const int frames = saae::load_bvh(clip).motion.frames;
  const Run r = run(saae::app::cmd_encode, {"encode", model, clip, "--json"}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["window"] == 16);
  const auto& w = j["windows"];
  REQUIRE(w.size() >= static_cast<std::size_t>((frames - 16) / 12 + 1));
  CHECK(w[0]["start"] == 0);
  CHECK(w.back()["start"] == frames - 16);  // the last window ends at the last frame
  CHECK(w[0]["z"].size() == 8);
  CHECK(w[0]["z"] != w[1]["z"]);
  const Run text = run(saae::app::cmd_encode, {"encode", model, clip}, dir);
  REQUIRE(text.code == 0);
  CHECK(static_cast<std::size_t>(std::count(text.out.begin(), text.out.end(), '\n')) == w.size());
}

TEST_CASE("every command that takes a model refuses a corrupt model file", "[cli][damage]") {
  const auto dir = saae::test::scratch_dir("cli_corrupt_model");
  const std::string model = train_tiny(dir, "csaae");
  const std::string clip = demo_clip(dir);
  std::string bytes = saae::read_file(model);
  const std::string flipped = (dir / "flipped.safetensors").string();
  std::string damaged = bytes;
  damaged[damaged.size() - 100] = static_cast<char>(damaged[damaged.size() - 100] ^ 0x04);
  saae::write_file_atomic(flipped, damaged);
  const std::string truncated = (dir / "truncated.safetensors").string();
  saae::write_file_atomic(truncated, bytes.substr(0, bytes.size() / 2));
  const std::string foreign = (dir / "foreign.safetensors").string();
  saae::write_file_atomic(foreign, "{\"not\": \"a model\"}");
  const std::string out = (dir / "out.bvh").string();
  for (const std::string& bad : {flipped, truncated, foreign}) {
    INFO(bad);
    Run r = run(saae::app::cmd_generate,
                {"generate", bad, "--activity", "walk", "--emotion", "sad", "-o", out}, dir);
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains(bad));
    r = run(saae::app::cmd_restyle,
            {"restyle", bad, clip, "--from-activity", "walk", "--from-emotion", "sad", "--emotion",
             "happy", "-o", out},
            dir);
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains(bad));
    r = run(saae::app::cmd_encode, {"encode", bad, clip}, dir);
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains(bad));
  }
  CHECK_THAT(run(saae::app::cmd_encode, {"encode", flipped, clip}, dir).err,
             Catch::Contains("checksum mismatch: the file is damaged"));
  CHECK(!std::filesystem::exists(out));
}

TEST_CASE("saae label-latents fits a csaae's label latents as training did and refuses other kinds",
          "[cli][label_latents]") {
  const auto dir = saae::test::scratch_dir("cli_label_latents");
  const std::string model = train_tiny(dir, "csaae");
  const saae::ModelBundle trained = saae::load_model_file(model);
  REQUIRE(trained.label_latents);
  saae::ModelBundle bare = trained;
  bare.label_latents.reset();
  const std::string bare_path = (dir / "bare.safetensors").string(), out = (dir / "refit.safetensors").string();
  saae::save_model_file(bare_path, bare);
  const Run r = run(saae::app::cmd_label_latents, {"label-latents", bare_path, "--data", "demo", "--seed", "4", "-o", out}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("label pairs with codes of their own"));  // the split of --seed 4, as trained
  const saae::ModelBundle refit = saae::load_model_file(out);
  REQUIRE(refit.label_latents);
  CHECK(refit.label_latents->count == trained.label_latents->count);
  CHECK(refit.label_latents->mean.isApprox(trained.label_latents->mean, 1e-5f));
  CHECK(refit.label_latents->std.isApprox(trained.label_latents->std, 1e-5f));
  CHECK_FALSE(saae::load_model_file(bare_path).label_latents);  // -o leaves the input as it was

  const Run wrong = run(saae::app::cmd_label_latents,
                        {"label-latents", train_tiny(dir, "saae"), "--data", "demo"}, dir);
  CHECK(wrong.code == 1);
  CHECK_THAT(wrong.err, Catch::Contains("conditional (csaae)"));
  CHECK(run(saae::app::cmd_label_latents, {"label-latents", model}, dir).code == 2);  // no --data
}

TEST_CASE(
    "saae detail fits a model's detail as training did, and --no-detail generates the decoder's "
    "mean",
    "[cli][detail_noise]") {
  const auto dir = saae::test::scratch_dir("cli_detail");
  const std::string model = train_tiny(dir, "csaae");
  const saae::ModelBundle trained = saae::load_model_file(model);
  REQUIRE(trained.detail);
  saae::ModelBundle bare = trained;
  bare.detail.reset();
  const std::string bare_path = (dir / "bare.safetensors").string(),
                    out = (dir / "refit.safetensors").string();
  saae::save_model_file(bare_path, bare);
  const Run r = run(saae::app::cmd_detail,
                    {"detail", bare_path, "--data", "demo", "--seed", "4", "-o", out}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("detail added to"));
  const saae::ModelBundle refit = saae::load_model_file(out);
  REQUIRE(refit.detail);
  REQUIRE(refit.detail->ar.size() == trained.detail->ar.size());
  double most = 0;
  for (std::size_t i = 0; i < refit.detail->ar.size(); ++i)
    most = std::max(most, double(std::abs(refit.detail->ar[i] - trained.detail->ar[i])));
  CHECK(most < 1e-4);
  CHECK_FALSE(saae::load_model_file(bare_path).detail);  // -o leaves the input as it was

  // The clip of the model with its detail differs from the mean; with
  // --no-detail it is the clip of the file without detail.
  const auto clip = [&](const std::string& m, const std::vector<std::string>& extra) {
    const std::string bvh = (dir / "clip.bvh").string();
    std::vector<std::string> args = {"generate",       m,     "--activity", "walk",
                                     "--emotion",      "sad", "--frames",   "120",
                                     "--no-foot-lock", "-o",  bvh};
    args.insert(args.end(), extra.begin(), extra.end());
    const Run g = run(saae::app::cmd_generate, args, dir);
    INFO(g.err);
    REQUIRE(g.code == 0);
    return saae::load_bvh(bvh).motion;
  };
  const auto apart = [](const saae::Motion& a, const saae::Motion& b) {
    REQUIRE(a.rotations.size() == b.rotations.size());
    double gap = 0;
    for (std::size_t i = 0; i < a.rotations.size(); ++i)
      gap = std::max(
          gap, double((a.rotations[i].coeffs() - b.rotations[i].coeffs()).cwiseAbs().maxCoeff()));
    return gap;
  };
  const saae::Motion mean = clip(bare_path, {});
  CHECK(apart(clip(model, {"--no-detail"}), mean) == 0.0);
  CHECK(apart(clip(model, {}), mean) > 1e-3);
  CHECK(run(saae::app::cmd_detail, {"detail", model}, dir).code == 2);  // no --data
}
