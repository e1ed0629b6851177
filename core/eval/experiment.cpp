#include "core/eval/experiment.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include "core/base/error.h"

namespace saae {

namespace {

// c = onehot(activity) ++ onehot(emotion) for B windows.
void fill_condition(const ModelConfig& cfg, const int* a, const int* e, int B, std::vector<float>& c) {
  c.assign(std::size_t(B) * cfg.C(), 0.0f);
  if (cfg.C() == 0) return;
  for (int b = 0; b < B; ++b) {
    c[std::size_t(b) * cfg.C() + a[b]] = 1.0f;
    c[std::size_t(b) * cfg.C() + cfg.A + e[b]] = 1.0f;
  }
}

}  // namespace

WindowCodes encode_windows_of(const SaaeModel& model, const NormStats& stats, const Dataset& ds,
                              const std::vector<Window>& windows) {
  const ModelConfig& cfg = model.config;
  const int N = static_cast<int>(windows.size()), T = cfg.T, D = cfg.D;
  WindowCodes out;
  out.z.resize(std::size_t(N) * cfg.Z);
  out.activity.resize(N);
  out.emotion.resize(N);
  const int chunk = 256;
  std::vector<float> xb, cb;
  Workspace ws;
  for (int b0 = 0; b0 < N; b0 += chunk) {
    const int nb = std::min(chunk, N - b0);
    xb.resize(std::size_t(nb) * T * D);
    fill_batch(ds, stats, std::span<const Window>(windows.data() + b0, nb), xb.data(), out.activity.data() + b0,
               out.emotion.data() + b0);
    fill_condition(cfg, out.activity.data() + b0, out.emotion.data() + b0, nb, cb);
    encode(model, xb.data(), cb.empty() ? nullptr : cb.data(), nb, T, out.z.data() + std::size_t(b0) * cfg.Z, ws);
  }
  return out;
}

LabelLatents label_latents_of(const SaaeModel& model, const NormStats& stats, const Dataset& ds,
                              const std::vector<Window>& windows) {
  const ModelConfig& cfg = model.config;
  const WindowCodes wc = encode_windows_of(model, stats, ds, windows);
  return fit_label_latents(wc.z.data(), wc.activity.data(), wc.emotion.data(), static_cast<int>(windows.size()),
                           cfg.A, cfg.E, cfg.Z);
}

TrainedModel train_for_experiment(const EvalData& data, const ModelConfig& cfg, const TrainBudget& budget) {
  const Dataset& ds = *data.dataset;
  if (cfg.T != data.T) throw Error("experiment: model T differs from the windows' T");
  const int N = static_cast<int>(data.train.size()), B = cfg.B, T = cfg.T, D = cfg.D;
  if (N < B)
    throw Error("experiment: " + std::to_string(N) + " training windows, fewer than a batch of " +
                std::to_string(B));
  const auto t0 = std::chrono::steady_clock::now();
  TrainedModel out;
  out.stats = compute_norm_stats(ds, data.split.train);
  out.model = make_model(cfg, budget.seed);
  Optimizers opt = make_optimizers(out.model);
  Workspace ws;
  // One generator for the batch order and one for the prior, both from the
  // seed, so every model kind sees the same batches.
  std::mt19937_64 order_rng(budget.seed), prior_rng(budget.seed ^ 0x9e3779b97f4a7c15ull);
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::vector<Window> batch(B);
  std::vector<float> x(std::size_t(B) * T * D), c, z(std::size_t(B) * cfg.Z);
  std::vector<int> a(B), e(B);
  auto say = [&](const std::string& s) {
    if (budget.progress) budget.progress(s);
  };
  bool done = false;
  for (int epoch = 0; epoch < budget.epochs && !done; ++epoch) {
    std::shuffle(order.begin(), order.end(), order_rng);
    double sum = 0;
    int steps = 0;
    for (int b0 = 0; b0 + B <= N; b0 += B) {
      for (int b = 0; b < B; ++b) batch[b] = data.train[order[b0 + b]];
      fill_batch(ds, out.stats, batch, x.data(), a.data(), e.data());
      fill_condition(cfg, a.data(), e.data(), B, c);
      sample_prior(cfg, prior_rng, a.data(), e.data(), B, z.data());
      const StepLosses l = train_step(out.model, opt, x.data(), c.empty() ? nullptr : c.data(), z.data(), ws);
      sum += l.L_rec;
      ++steps;
      if (++out.steps == budget.max_steps) {
        done = true;
        break;
      }
    }
    out.last_L_rec = steps ? float(sum / steps) : 0.0f;
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    say(std::string(model_kind_name(cfg.kind)) + ": epoch " + std::to_string(epoch + 1) + "/" +
        std::to_string(budget.epochs) + " L_rec " + std::to_string(out.last_L_rec) + " (" +
        std::to_string(static_cast<int>(sec)) + " s)");
  }

  // Codes of every training window, for the Seq2Seq sampling Gaussian and
  // the csaae's label latents.
  const WindowCodes codes = encode_windows_of(out.model, out.stats, ds, data.train);
  out.gaussian = fit_gaussian(codes.z.data(), N, cfg.Z);
  if (cfg.kind == ModelKind::csaae)
    out.label_latents =
        fit_label_latents(codes.z.data(), codes.activity.data(), codes.emotion.data(), N, cfg.A, cfg.E, cfg.Z);

  std::vector<float> xb, cb;
  std::vector<int> ab, eb;
  // Validation reconstruction, a check that training did what it should.
  const int nv = std::min<int>(256, static_cast<int>(data.val.size()));
  xb.resize(std::size_t(nv) * T * D);
  ab.resize(nv);
  eb.resize(nv);
  fill_batch(ds, out.stats, std::span<const Window>(data.val.data(), nv), xb.data(), ab.data(), eb.data());
  fill_condition(cfg, ab.data(), eb.data(), nv, cb);
  out.val_L_rec = reconstruction_loss(out.model, xb.data(), cb.empty() ? nullptr : cb.data(), nv, T, ws);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

EvalModel eval_model(const TrainedModel& t, const std::string& name) {
  EvalModel m;
  m.model = &t.model;
  m.stats = t.stats;
  m.gaussian = t.gaussian;
  m.label_latents = t.label_latents;
  m.name = name.empty() ? std::string(model_kind_name(t.model.config.kind)) : name;
  return m;
}

}  // namespace saae
