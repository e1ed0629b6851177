// Tests of the evaluation pipeline (core/eval/eval.h) and the experiment's
// training loop (core/eval/experiment.h), on tiny models and the demo corpus.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/eval/eval.h"
#include "core/eval/experiment.h"
#include "core/model/training_data.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

Dataset small_demo(int takes = 2, float seconds = 3.0f) {
  DemoCorpusOptions o;
  o.takes = takes;
  o.seconds = seconds;
  return make_demo_corpus(o);
}

TrainedModel tiny_trained(const EvalData& data, ModelKind kind, long steps) {
  const Dataset& ds = *data.dataset;
  TrainBudget b;
  b.epochs = 1000;
  b.max_steps = steps;
  b.seed = 3;
  return train_for_experiment(
      data, model_preset("tiny", kind, ds.dim(), int(ds.activities.size()), int(ds.emotions.size())), b);
}

}  // namespace

TEST_CASE("mean_ci is the mean +- 1.96 population std over sqrt(n)", "[eval]") {
  const MeanCI a = mean_ci({1, 2, 3, 4});
  CHECK(a.n == 4);
  CHECK(a.mean == Approx(2.5));
  CHECK(a.ci == Approx(1.96 * std::sqrt(1.25) / 2.0));
  // 20 seeds, as the evaluation reports them.
  std::vector<double> v;
  for (int i = 0; i < 20; ++i) v.push_back(i % 2 ? 10.0 : 12.0);  // std 1 exactly
  const MeanCI b = mean_ci(v);
  CHECK(b.mean == Approx(11.0));
  CHECK(b.ci == Approx(1.96 / std::sqrt(20.0)));
  CHECK(mean_ci({5.0}).ci == 0.0);
  CHECK(mean_ci({}).n == 0);
}

TEST_CASE("dataset fingerprint follows clip names, frame counts and labels", "[eval]") {
  Dataset a = small_demo(1, 2.0f);
  const std::string fa = dataset_fingerprint(a);
  CHECK(fa.size() == 16);
  CHECK(dataset_fingerprint(small_demo(1, 2.0f)) == fa);
  Dataset b = a;
  b.clips[3].frames -= 1;
  CHECK(dataset_fingerprint(b) != fa);
  Dataset c = a;
  c.clips[5].emotion = (c.clips[5].emotion + 1) % int(c.emotions.size());
  CHECK(dataset_fingerprint(c) != fa);
  Dataset d = a;
  d.clips[0].name += "x";
  CHECK(dataset_fingerprint(d) != fa);
}

TEST_CASE("parzen ranks a trained model's samples above noise on held-out windows", "[eval][parzen]") {
  const Dataset ds = small_demo();
  const EvalData data = make_eval_data(ds, 16, 4, 1);
  const TrainedModel t = tiny_trained(data, ModelKind::seq2seq, 150);
  const EvalModel m = eval_model(t);
  const RowMatrixXf val = window_rows(ds, t.stats, data.val), test = window_rows(ds, t.stats, data.test);
  const RowMatrixXf gen = generate_rows(m, 600, 16, {}, {}, 5);
  // Noise: independent unit normals in the normalised feature space, the
  // scale of the data with none of its structure.
  std::mt19937_64 rng(9);
  std::normal_distribution<float> nd;
  RowMatrixXf noise(600, gen.cols());
  for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = nd(rng);
  const auto grid = log_grid(0.05, 2.0, 12);
  const ParzenEvaluation pm = parzen_evaluate(val, test, gen, grid);
  const ParzenEvaluation pn = parzen_evaluate(val, test, noise, grid);
  INFO("model " << pm.test.mean_ll << " +- " << pm.test.std_error << ", noise " << pn.test.mean_ll);
  CHECK(std::isfinite(pm.test.mean_ll));
  CHECK(pm.test.mean_ll > pn.test.mean_ll + 3 * (pm.test.std_error + pn.test.std_error));
}

TEST_CASE("generation refuses a seq2seq model without a latent Gaussian and labels outside the model", "[eval]") {
  const Dataset ds = small_demo(1, 2.0f);
  const EvalData data = make_eval_data(ds, 16, 8, 1);
  const ModelConfig cfg = model_preset("tiny", ModelKind::seq2seq, ds.dim(), 6, 6);
  const SaaeModel s2s = make_model(cfg, 1);
  EvalModel m;
  m.model = &s2s;
  m.name = "bare";
  CHECK_THROWS_AS(generate_rows(m, 4, 16, {}, {}, 1), Error);
  const SaaeModel cs = make_model(model_preset("tiny", ModelKind::csaae, ds.dim(), 6, 6), 1);
  m.model = &cs;
  CHECK_THROWS_AS(generate_rows(m, 2, 16, {0, 6}, {0, 0}, 1), Error);
  CHECK_THROWS_AS(generate_rows(m, 2, 16, {}, {}, 1), Error);
  CHECK(generate_rows(m, 2, 16, {0, 5}, {0, 5}, 1).cols() == 16 * ds.dim());
}

TEST_CASE("restyle targets are another emotion and restyling decodes with them", "[eval][restyle]") {
  std::vector<int> emo;
  for (int i = 0; i < 600; ++i) emo.push_back(i % 4);
  const std::vector<int> t = restyle_targets(emo, 4, 3);
  std::vector<int> seen(4 * 4);
  for (std::size_t i = 0; i < emo.size(); ++i) {
    CHECK(t[i] != emo[i]);
    ++seen[emo[i] * 4 + t[i]];
  }
  for (int s = 0; s < 4; ++s)
    for (int d = 0; d < 4; ++d)
      if (s != d) CHECK(seen[s * 4 + d] > 30);  // each of the 3 others, ~50 times
  CHECK(restyle_targets({0, 0}, 1, 1) == std::vector<int>{0, 0});

  // The trivial case: restyling must be encode with the source labels, then
  // decode with the target ones. Check it against the model's own calls.
  const Dataset ds = small_demo(1, 2.0f);
  const int A = int(ds.activities.size()), E = int(ds.emotions.size());
  const SaaeModel cs = make_model(model_preset("tiny", ModelKind::csaae, ds.dim(), A, E), 4);
  const EvalData data = make_eval_data(ds, 16, 8, 1);
  EvalModel m;
  m.model = &cs;
  m.stats = compute_norm_stats(ds, data.split.train);
  std::vector<Window> w(data.test.begin(), data.test.begin() + 2);
  const RowMatrixXf rows = window_rows(ds, m.stats, w);
  const std::vector<int> a{ds.clips[w[0].clip].activity, ds.clips[w[1].clip].activity};
  const std::vector<int> e{ds.clips[w[0].clip].emotion, ds.clips[w[1].clip].emotion};
  const std::vector<int> tgt = restyle_targets(e, E, 1);
  const RowMatrixXf re = restyle_rows(m, rows, a, e, tgt);
  auto onehot = [&](const std::vector<int>& em) {
    std::vector<float> c(2 * (A + E), 0.0f);
    for (int b = 0; b < 2; ++b) {
      c[b * (A + E) + a[b]] = 1;
      c[b * (A + E) + A + em[b]] = 1;
    }
    return c;
  };
  Workspace ws;
  std::vector<float> z(2 * cs.config.Z);
  RowMatrixXf want(2, rows.cols()), swapped(2, rows.cols());
  encode(cs, rows.data(), onehot(e).data(), 2, 16, z.data(), ws);
  decode(cs, z.data(), onehot(tgt).data(), 2, 16, want.data(), ws);
  encode(cs, rows.data(), onehot(tgt).data(), 2, 16, z.data(), ws);
  decode(cs, z.data(), onehot(e).data(), 2, 16, swapped.data(), ws);
  CHECK((re - want).cwiseAbs().maxCoeff() < 1e-6f);
  CHECK((re - swapped).cwiseAbs().maxCoeff() > 1e-4f);
  CHECK(agreement({1, 2, 3, 4}, {1, 0, 3, 0}) == Approx(0.5));
  const SaaeModel un = make_model(model_preset("tiny", ModelKind::saae, ds.dim(), A, E), 4);
  m.model = &un;
  CHECK_THROWS_AS(restyle_rows(m, rows, a, e, tgt), Error);
}

TEST_CASE("the evaluator is reused when the dataset fingerprint matches and retrained when not", "[eval][evaluator]") {
  const auto dir = test::scratch_dir("eval_evaluator_reuse");
  const std::string cache = (dir / "ev.safetensors").string();
  const Dataset ds = small_demo(1, 2.0f);
  const EvalData data = make_eval_data(ds, 16, 8, 1);
  EvaluatorSetup s;
  s.cache_path = cache;
  s.epochs = 1;
  bool reused = true;
  const Evaluator first = prepare_evaluator(data, 1, s, &reused);
  CHECK_FALSE(reused);
  REQUIRE(std::filesystem::exists(cache));
  CHECK(first.dataset_id == evaluator_dataset_id(data, 1));
  CHECK(first.real_activity_acc >= 0.0f);

  s.epochs = 3;  // would give other weights if it retrained
  const Evaluator again = prepare_evaluator(data, 1, s, &reused);
  CHECK(reused);
  CHECK(again.params == first.params);
  CHECK(again.real_activity_acc == first.real_activity_acc);

  // Another split of the same clips is other data for the evaluator.
  const EvalData other_split = make_eval_data(ds, 16, 8, 2);
  const Evaluator resplit = prepare_evaluator(other_split, 2, s, &reused);
  CHECK_FALSE(reused);
  CHECK(resplit.params != first.params);

  // One clip a frame shorter: a different fingerprint, so retrained.
  Dataset shorter = ds;
  shorter.clips[0].frames -= 1;
  shorter.clips[0].features.conservativeResize(shorter.clips[0].frames, Eigen::NoChange);
  const EvalData d2 = make_eval_data(shorter, 16, 8, 1);
  s.epochs = 1;
  const Evaluator third = prepare_evaluator(d2, 1, s, &reused);
  CHECK_FALSE(reused);
  CHECK(third.dataset_id != first.dataset_id);
  CHECK(load_evaluator(cache).dataset_id == third.dataset_id);

  // Held windows name themselves in the id: an evaluator trained before
  // short clips had windows is not reused for windows that hold them.
  const int n = ds.clips[0].frames;
  const EvalData long_windows = make_eval_data(ds, n + 2, 8, 1);
  long held = 0;
  for (const Window& w : long_windows.train) held += held_window(ds, w);
  REQUIRE(held > 0);
  CHECK_THAT(evaluator_dataset_id(long_windows, 1),
             Catch::EndsWith(":T" + std::to_string(n + 2) + ":held" + std::to_string(held)));
  CHECK_THAT(evaluator_dataset_id(data, 1), Catch::EndsWith(":T16"));
}

TEST_CASE("evaluate_models reports every metric where it applies, on tiny models", "[eval]") {
  const Dataset ds = small_demo();
  const EvalData data = make_eval_data(ds, 16, 4, 1);
  EvaluatorSetup s;
  s.epochs = 4;
  const Evaluator ev = prepare_evaluator(data, 1, s);
  std::vector<TrainedModel> trained;
  for (ModelKind k : {ModelKind::seq2seq, ModelKind::saae, ModelKind::csaae})
    trained.push_back(tiny_trained(data, k, 30));
  std::vector<EvalModel> models;
  for (const auto& t : trained) models.push_back(eval_model(t));
  EvalOptions o;
  o.n_gen = 200;
  o.n_metric = 60;
  o.seeds = 3;
  const EvalReport rep = evaluate_models(data, ev, models, o);
  const nlohmann::json j = nlohmann::json::parse(eval_report_json(rep));
  REQUIRE(j.at("models").size() == 3);
  const char* kinds[] = {"seq2seq", "saae", "csaae"};
  for (int i = 0; i < 3; ++i) {
    const auto& m = j["models"][i];
    CHECK(m.at("model") == kinds[i]);
    CHECK(std::isfinite(m.at("parzen_ll").get<double>()));
    CHECK(m.at("parzen_se").get<double>() > 0);
    CHECK(m.at("fid").at("mean").get<double>() > 0);
    CHECK(m.at("fid").at("n") == 3);
    CHECK(m.at("diversity").at("mean").get<double>() > 0);
    CHECK(m.at("foot_skating").at("mean").get<double>() >= 0);
    CHECK(m.at("recon_mse").get<double>() > 0);
    CHECK(m.at("recon_mse").get<double>() < m.at("recon_mse_mean_pose").get<double>() * 1.5);
    CHECK(m.contains("activity_acc") == (i == 2));
    CHECK(m.contains("restyle_emotion_acc") == (i == 2));
  }
  const auto& cs = j["models"][2];
  CHECK(cs.at("activity_acc").at("mean").get<double>() >= 0);
  CHECK(cs.at("activity_acc").at("mean").get<double>() <= 1);
  // Parzen in the JSON is the test result of the grid's best validation bandwidth.
  CHECK(j["models"][0]["parzen_ll"].get<double>() == Approx(rep.models[0].parzen.test.mean_ll));
  double best = -1e300;
  for (const auto& v : rep.models[0].parzen.validation) best = std::max(best, v.mean_ll);
  for (const auto& v : rep.models[0].parzen.validation)
    if (v.mean_ll == best) CHECK(v.sigma == rep.models[0].parzen.test.sigma);
  CHECK(j.at("real").at("test_windows") == int(data.test.size()));
  CHECK(j.at("real").at("fid_train_test").at("mean").get<double>() >= 0);
  // The real training windows are closer to the real test windows than an
  // untrained-for-long generator's are.
  CHECK(j["real"]["fid_train_test"]["mean"].get<double>() < j["models"][1]["fid"]["mean"].get<double>());
  CHECK(eval_report_markdown(rep).find("| csaae |") != std::string::npos);
}

TEST_CASE("restyle reports the activity kept against the true label and against the evaluator's reading of "
          "the source clip", "[eval][restyle]") {
  const Dataset ds = small_demo();
  const EvalData data = make_eval_data(ds, 16, 4, 1);
  EvaluatorSetup s;
  s.epochs = 2;  // a weak evaluator, which misreads some real clips
  const Evaluator ev = prepare_evaluator(data, 1, s);
  const TrainedModel t = tiny_trained(data, ModelKind::csaae, 30);
  EvalOptions o;
  o.n_gen = 50;
  o.n_metric = 20;
  o.seeds = 1;
  const EvalReport rep = evaluate_models(data, ev, {eval_model(t)}, o);
  REQUIRE(rep.models.size() == 1);
  const ModelMetrics& mm = rep.models[0];
  REQUIRE(mm.restyle_activity_as_source.has_value());

  // The same restyle by hand: seed o.seed + 1000 is the first metric seed.
  std::vector<int> act, emo;
  for (const Window& w : data.test) {
    act.push_back(ds.clips[w.clip].activity);
    emo.push_back(ds.clips[w.clip].emotion);
  }
  const int n = static_cast<int>(data.test.size());
  const NormStats real_stats = compute_norm_stats(ds, data.split.train);
  const std::vector<float> rx = evaluator_inputs(ds, real_stats, window_rows(ds, real_stats, data.test));
  const std::vector<int> real_reading = evaluate(ev, rx.data(), n, data.T).activity;
  const EvalModel m = eval_model(t);
  const RowMatrixXf re = restyle_rows(m, window_rows(ds, t.stats, data.test), act, emo,
                                      restyle_targets(emo, t.model.config.E, o.seed + 1000));
  const std::vector<float> x = evaluator_inputs(ds, t.stats, re);
  const std::vector<int> restyled = evaluate(ev, x.data(), n, data.T).activity;
  CHECK(mm.restyle_activity->mean == Approx(agreement(restyled, act)));
  CHECK(mm.restyle_activity_as_source->mean == Approx(agreement(restyled, real_reading)));
  // Where the evaluator misreads real clips the two differ.
  if (agreement(real_reading, act) < 1.0 && agreement(restyled, act) != agreement(restyled, real_reading))
    CHECK(mm.restyle_activity->mean != Approx(mm.restyle_activity_as_source->mean));
  const nlohmann::json j = nlohmann::json::parse(eval_report_json(rep));
  CHECK(j["models"][0].at("restyle_activity_as_source").at("mean").get<double>() ==
        Approx(mm.restyle_activity_as_source->mean));
}

TEST_CASE("reconstruction error is the model's L_rec on test windows beside predicting the mean pose",
          "[eval][reconstruction]") {
  const Dataset ds = small_demo();
  const EvalData data = make_eval_data(ds, 16, 4, 1);
  const TrainedModel t = tiny_trained(data, ModelKind::csaae, 150);
  const EvalModel m = eval_model(t);
  const RowMatrixXf rows = window_rows(ds, t.stats, data.test);
  std::vector<int> a, e;
  for (const Window& w : data.test) {
    a.push_back(ds.clips[w.clip].activity);
    e.push_back(ds.clips[w.clip].emotion);
  }
  const Reconstruction r = reconstruction_error(m, rows, a, e);
  // The baseline by hand: the mean of the squared normalised features.
  double sq = 0;
  for (Eigen::Index i = 0; i < rows.size(); ++i) sq += double(rows.data()[i]) * rows.data()[i];
  CHECK(r.mse_mean_pose == Approx(sq / double(rows.size())).epsilon(1e-9));
  // The model's error by hand: encode and decode the first windows with their labels.
  const ModelConfig& cfg = t.model.config;
  const int n = 3, A = cfg.A, E = cfg.E;
  std::vector<float> c(std::size_t(n) * (A + E), 0.0f);
  for (int b = 0; b < n; ++b) {
    c[b * (A + E) + a[b]] = 1;
    c[b * (A + E) + A + e[b]] = 1;
  }
  Workspace ws;
  std::vector<float> z(std::size_t(n) * cfg.Z);
  RowMatrixXf back(n, rows.cols());
  encode(t.model, rows.data(), c.data(), n, 16, z.data(), ws);
  decode(t.model, z.data(), c.data(), n, 16, back.data(), ws);
  const Reconstruction r3 = reconstruction_error(m, rows.topRows(n), {a.begin(), a.begin() + n},
                                                 {e.begin(), e.begin() + n});
  CHECK(r3.mse == Approx((back - rows.topRows(n)).cast<double>().squaredNorm() / double(back.size())).epsilon(1e-6));
  // 150 steps already reconstruct better than the mean pose; an untrained model does not.
  INFO("trained " << r.mse << ", mean pose " << r.mse_mean_pose);
  CHECK(r.mse < 0.8 * r.mse_mean_pose);
  const SaaeModel raw = make_model(cfg, 11);
  EvalModel u = m;
  u.model = &raw;
  CHECK(reconstruction_error(u, rows, a, e).mse > r.mse);
}

TEST_CASE("novelty is measured against the windows the model trained on, whatever data is scored",
          "[eval][novelty]") {
  const Dataset ds = small_demo(3, 2.0f);
  const EvalData test_split = make_eval_data(ds, 16, 4, 1);
  const EvalData all = make_eval_data(ds, 16, 4, 1, "all");
  const Split trained_on = make_split(ds, SplitBy::take, 2);
  const TrainingDataRecord record = training_data_record(ds, trained_on, SplitBy::take, 2, 8);
  std::set<std::string> train_names(record.train.begin(), record.train.end());
  std::string why;

  // The evaluated data is the training data: the record's clips, its stride,
  // and only the evaluated windows of other clips as the reference.
  const auto on_all = novelty_base(record, all, nullptr, 1, 4, why);
  REQUIRE(on_all);
  CHECK(on_all->dataset == &ds);
  CHECK(on_all->train.size() == make_windows(ds, trained_on.train, 16, 8).size());
  for (const Window& w : on_all->train) CHECK(train_names.count(ds.clips[w.clip].name));
  REQUIRE_FALSE(on_all->unseen.empty());
  CHECK(on_all->unseen.size() < all.test.size());
  for (int i : on_all->unseen) CHECK_FALSE(train_names.count(ds.clips[all.test[i].clip].name));
  // Every window of a clip outside the training take is a reference.
  std::size_t outside = 0;
  for (const Window& w : all.test) outside += !train_names.count(ds.clips[w.clip].name);
  CHECK(on_all->unseen.size() == outside);

  // Other data: not measurable without its training folder, which --train-data gives.
  const Dataset other = make_demo_corpus({.seed = 9, .takes = 2, .seconds = 2.0f});
  REQUIRE(dataset_fingerprint(other) != dataset_fingerprint(ds));
  const EvalData on_other = make_eval_data(other, 16, 4, 1, "all");
  CHECK_FALSE(novelty_base(record, on_other, nullptr, 1, 4, why));
  CHECK(why.find("--train-data") != std::string::npos);
  const auto with_train = novelty_base(record, on_other, &ds, 1, 4, why);
  REQUIRE(with_train);
  CHECK(with_train->dataset == &ds);
  CHECK(with_train->train.size() == on_all->train.size());
  // Clips of the same names are the same takes: those the model trained on are no reference.
  for (int i : with_train->unseen)
    CHECK_FALSE(train_names.count(other.clips[on_other.test[i].clip].name));
  std::size_t other_outside = 0;
  for (const Window& w : on_other.test)
    other_outside += !train_names.count(other.clips[w.clip].name);
  CHECK(with_train->unseen.size() == other_outside);
  // A --train-data that is not the data trained on is said to be so.
  CHECK_FALSE(novelty_base(record, on_other, &other, 1, 4, why));
  CHECK(why.find("neither") != std::string::npos);

  // A file without a record: the split by clip of the given seed, as saae train cuts it by default.
  const auto older = novelty_base(std::nullopt, test_split, nullptr, 1, 4, why);
  REQUIRE(older);
  const std::vector<Window> clip_windows = make_windows(ds, split_by_clip(ds, 1).train, 16, 4);
  REQUIRE(older->train.size() == clip_windows.size());
  for (std::size_t i = 0; i < clip_windows.size(); ++i) {
    CHECK(older->train[i].clip == clip_windows[i].clip);
    CHECK(older->train[i].start == clip_windows[i].start);
  }
  CHECK(older->unseen.size() == test_split.test.size());
  CHECK(older->how.find("records no training data") != std::string::npos);

  // Trained on every clip, scored on every clip: nothing unseen to measure against.
  Split everything;
  for (int i = 0; i < static_cast<int>(ds.clips.size()); ++i) everything.train.push_back(i);
  CHECK_FALSE(novelty_base(training_data_record(ds, everything, SplitBy::clip, 1, 4), all, nullptr,
                           1, 4, why));
  CHECK(why.find("comes from a clip it trained on") != std::string::npos);
}

TEST_CASE("a figure that cannot be measured is left out of the report, not written as 0",
          "[eval][novelty]") {
  const Dataset ds = small_demo();
  const EvalData data = make_eval_data(ds, 16, 4, 1);
  EvaluatorSetup s;
  s.epochs = 2;
  const Evaluator ev = prepare_evaluator(data, 1, s);
  const TrainedModel t = tiny_trained(data, ModelKind::saae, 20);
  std::string why;
  EvalModel known = eval_model(t, "known");
  known.novelty = novelty_base(training_data_record(ds, data.split, SplitBy::clip, 1, 4), data,
                               nullptr, 1, 4, why);
  REQUIRE(known.novelty);
  EvalModel unknown = eval_model(t, "unknown");
  EvalOptions o;
  o.n_gen = 100;
  o.n_metric = 30;
  o.seeds = 2;
  std::vector<std::string> lines;
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  const EvalReport rep = evaluate_models(data, ev, {known, unknown}, o);
  REQUIRE(rep.models[0].novelty);
  CHECK(*rep.models[0].novelty > 0);
  CHECK_FALSE(rep.models[1].novelty);
  const nlohmann::json j = nlohmann::json::parse(eval_report_json(rep));
  CHECK(j["models"][0].at("novelty").get<double>() == Approx(*rep.models[0].novelty));
  CHECK_FALSE(j["models"][1].contains("novelty"));
  CHECK(std::count_if(lines.begin(), lines.end(), [](const std::string& l) {
          return l.find("unknown: novelty left out") != std::string::npos;
        }) == 1);
  const std::string md = eval_report_markdown(rep);
  CHECK(md.find("| unknown |") != std::string::npos);
  CHECK(md.substr(md.find("| unknown |")).find("| – |\n") != std::string::npos);
}
