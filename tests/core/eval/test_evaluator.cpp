#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/eval/evaluator.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {
// Sequences whose class is the frequency (activity) and amplitude (emotion)
// of a sine on a random phase: a GRU must integrate over time to tell them apart.
void make_sines(int N, int T, int I, std::vector<float>& x, std::vector<int>& a, std::vector<int>& e,
                unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ph(0, 6.28f);
  std::normal_distribution<float> noise(0, 0.05f);
  x.resize(std::size_t(N) * T * I);
  a.resize(N);
  e.resize(N);
  for (int n = 0; n < N; ++n) {
    a[n] = n % 3;
    e[n] = (n / 3) % 2;
    const float w = 0.2f + 0.25f * a[n], amp = e[n] ? 1.0f : 0.4f, p0 = ph(rng);
    for (int t = 0; t < T; ++t)
      for (int i = 0; i < I; ++i)
        x[(std::size_t(n) * T + t) * I + i] = amp * std::sin(w * t + p0 + i) + noise(rng);
  }
}
}  // namespace

TEST_CASE("evaluator gradients match central differences in double", "[evaluator][gradcheck]") {
  EvaluatorConfig c{4, 6, 5, 3, 2, 5};
  const Evaluator ev = make_evaluator(c, 7);
  std::vector<double> p(ev.params.begin(), ev.params.end());
  const int B = 3, T = 5;
  std::mt19937 rng(1);
  std::normal_distribution<double> nd;
  std::vector<double> x(std::size_t(B) * T * c.I);
  for (auto& v : x) v = nd(rng);
  const int act[] = {0, 2, 1}, emo[] = {1, 0, 1};
  std::vector<double> grad;
  evaluator_loss_grad_double(c, p, x.data(), act, emo, B, T, &grad);
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); i += 3) {  // every third parameter covers every tensor
    const double keep = p[i], h = 1e-6;
    p[i] = keep + h;
    const double lp = evaluator_loss_grad_double(c, p, x.data(), act, emo, B, T, nullptr);
    p[i] = keep - h;
    const double lm = evaluator_loss_grad_double(c, p, x.data(), act, emo, B, T, nullptr);
    p[i] = keep;
    const double num = (lp - lm) / (2 * h);
    worst = std::max(worst, std::abs(num - grad[i]) / std::max(1e-3, std::abs(num) + std::abs(grad[i])));
  }
  CHECK(worst < 1e-5);
}

TEST_CASE("evaluator learns to classify sequences and round-trips through its file", "[evaluator]") {
  const int T = 20, I = 4;
  std::vector<float> x, xt;
  std::vector<int> a, e, at, et;
  make_sines(300, T, I, x, a, e, 1);
  make_sines(120, T, I, xt, at, et, 2);
  Evaluator ev = make_evaluator({I, 32, 30, 3, 2, T}, 3);
  EvaluatorTrainOptions o;
  o.epochs = 20;
  o.batch = 32;
  train_evaluator(ev, x.data(), a.data(), e.data(), 300, T, o);
  const EvaluatorOutput out = evaluate(ev, xt.data(), 120, T);
  int ca = 0, ce = 0;
  for (int n = 0; n < 120; ++n) {
    ca += out.activity[n] == at[n];
    ce += out.emotion[n] == et[n];
  }
  CHECK(ca >= 100);  // chance is 40 of 120
  CHECK(ce >= 100);  // chance is 60 of 120
  const auto dir = saae::test::scratch_dir("evaluator_file");
  ev.activities = {"slow", "mid", "fast"};
  ev.emotions = {"soft", "loud"};
  ev.dataset_id = "sines";
  save_evaluator((dir / "ev.safetensors").string(), ev);
  const Evaluator back = load_evaluator((dir / "ev.safetensors").string());
  CHECK(back.params == ev.params);
  CHECK(back.activities == ev.activities);
  const EvaluatorOutput out2 = evaluate(back, xt.data(), 120, T);
  CHECK(out2.features == out.features);
  CHECK_THROWS_AS(load_evaluator((dir / "missing.safetensors").string()), Error);
}
