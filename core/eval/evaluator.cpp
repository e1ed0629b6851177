#include "core/eval/evaluator.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "core/nn/adam.h"
#include "core/base/error.h"
#include "core/nn/gru.h"
#include "core/motion/kinematics.h"
#include "core/nn/linear.h"
#include "core/base/safetensors.h"

namespace saae {

namespace {

// Offsets of each tensor in the flat parameter buffer.
struct EvalLayout {
  std::size_t g1_wih, g1_whh, g1_bih, g1_bhh, g2_wih, g2_whh, g2_bih, g2_bhh, f_w, f_b, a_w, a_b,
      e_w, e_b, total;
};

EvalLayout eval_layout(const EvaluatorConfig& c) {
  EvalLayout l{};
  std::size_t o = 0;
  auto take = [&](std::size_t n) {
    const std::size_t at = o;
    o += n;
    return at;
  };
  const std::size_t G = 3 * std::size_t(c.H);
  l.g1_wih = take(G * c.I);
  l.g1_whh = take(G * c.H);
  l.g1_bih = take(G);
  l.g1_bhh = take(G);
  l.g2_wih = take(G * c.H);
  l.g2_whh = take(G * c.H);
  l.g2_bih = take(G);
  l.g2_bhh = take(G);
  l.f_w = take(std::size_t(c.F) * c.H);
  l.f_b = take(c.F);
  l.a_w = take(std::size_t(c.A) * c.F);
  l.a_b = take(c.A);
  l.e_w = take(std::size_t(c.E) * c.F);
  l.e_b = take(c.E);
  l.total = o;
  return l;
}

template <class S>
struct EvalScratch {
  GruBuffers<S> g1, g2;
  WorkspaceT<S> ws;  // only the backward scratch of the GRU (dgi, dgh, dh, dsum) is used
  std::vector<S> x_tm, pre_f, f, la, le, dla, dle, df, dhT, dH1;
};

template <class S>
void resize_gru(GruBuffers<S>& g, int B, int T, int H) {
  const std::size_t G = 3 * std::size_t(H);
  g.h.assign(std::size_t(T + 1) * B * H, S(0));
  g.gates.resize(std::size_t(T) * B * G);
  g.ghn.resize(std::size_t(T) * B * H);
  g.gi.resize(std::size_t(T) * B * G);
  g.gc.resize(std::size_t(B) * G);
  g.gh.resize(std::size_t(B) * G);
}

template <class S>
GruParams<S> gru_params(const EvaluatorConfig& c, const S* p, std::size_t wih, std::size_t whh,
                        std::size_t bih, std::size_t bhh, int in) {
  return {p + wih, p + whh, p + bih, p + bhh, in, 0, c.H};
}

template <class S>
GruGrads<S> gru_grads(S* g, std::size_t wih, std::size_t whh, std::size_t bih, std::size_t bhh) {
  return {g + wih, g + whh, g + bih, g + bhh};
}

// Mean cross-entropy of logits (B, K) against labels; writes d(loss)/d(logits)
// into dl when it is not null and the argmax into pred when it is not null.
template <class S>
S cross_entropy(const S* logits, const int* labels, int B, int K, S* dl, int* pred) {
  S loss = 0;
  for (int b = 0; b < B; ++b) {
    const S* l = logits + std::size_t(b) * K;
    const S mx = *std::max_element(l, l + K);
    S sum = 0;
    for (int k = 0; k < K; ++k) sum += std::exp(l[k] - mx);
    if (labels) loss += -(l[labels[b]] - mx - std::log(sum));
    if (pred) pred[b] = int(std::max_element(l, l + K) - l);
    if (dl && labels)
      for (int k = 0; k < K; ++k)
        dl[std::size_t(b) * K + k] = (std::exp(l[k] - mx) / sum - (k == labels[b] ? S(1) : S(0))) / S(B);
  }
  return loss / S(B);
}

// Forward (and backward when grad is not null) on one batch x (B, T, I).
// Returns the loss when labels are given (0 otherwise).
template <class S>
S eval_pass(const EvaluatorConfig& c, const S* p, S* grad, const S* x, const int* act, const int* emo,
            int B, int T, EvalScratch<S>& s, float* features_out, int* pred_a, int* pred_e) {
  const EvalLayout L = eval_layout(c);
  const int H = c.H, I = c.I, F = c.F;
  s.x_tm.resize(std::size_t(T) * B * I);
  for (int b = 0; b < B; ++b)
    for (int t = 0; t < T; ++t)
      std::copy_n(x + (std::size_t(b) * T + t) * I, I, s.x_tm.data() + (std::size_t(t) * B + b) * I);
  resize_gru(s.g1, B, T, H);
  resize_gru(s.g2, B, T, H);
  const GruParams<S> p1 = gru_params<S>(c, p, L.g1_wih, L.g1_whh, L.g1_bih, L.g1_bhh, I);
  const GruParams<S> p2 = gru_params<S>(c, p, L.g2_wih, L.g2_whh, L.g2_bih, L.g2_bhh, H);
  gru_forward(s.g1, s.x_tm.data(), static_cast<const S*>(nullptr), p1, B, T);
  const S* h1 = s.g1.h.data() + std::size_t(B) * H;  // h_1..h_T of layer 1, (T, B, H)
  gru_forward(s.g2, h1, static_cast<const S*>(nullptr), p2, B, T);
  const S* hT = s.g2.h.data() + std::size_t(T) * B * H;
  const LinearParams<S> pf{p + L.f_w, p + L.f_b, H, F}, pa{p + L.a_w, p + L.a_b, F, c.A},
      pe{p + L.e_w, p + L.e_b, F, c.E};
  s.f.resize(std::size_t(B) * F);
  linear_forward(s.f.data(), hT, pf, B);
  for (auto& v : s.f) v = std::tanh(v);
  if (features_out)
    for (std::size_t i = 0; i < s.f.size(); ++i) features_out[i] = static_cast<float>(s.f[i]);
  s.la.resize(std::size_t(B) * c.A);
  s.le.resize(std::size_t(B) * c.E);
  linear_forward(s.la.data(), s.f.data(), pa, B);
  linear_forward(s.le.data(), s.f.data(), pe, B);
  s.dla.assign(s.la.size(), S(0));
  s.dle.assign(s.le.size(), S(0));
  const S loss = cross_entropy(s.la.data(), act, B, c.A, grad ? s.dla.data() : nullptr, pred_a) +
                 cross_entropy(s.le.data(), emo, B, c.E, grad ? s.dle.data() : nullptr, pred_e);
  if (!grad) return loss;

  // Backward: heads -> feature layer -> layer 2 -> layer 1.
  s.df.assign(std::size_t(B) * F, S(0));
  linear_backward(s.df.data(), LinearGrads<S>{grad + L.a_w, grad + L.a_b}, s.dla.data(), s.f.data(), pa, B);
  linear_backward(s.df.data(), LinearGrads<S>{grad + L.e_w, grad + L.e_b}, s.dle.data(), s.f.data(), pe, B);
  for (std::size_t i = 0; i < s.df.size(); ++i) s.df[i] *= S(1) - s.f[i] * s.f[i];
  s.dhT.assign(std::size_t(B) * H, S(0));
  linear_backward(s.dhT.data(), LinearGrads<S>{grad + L.f_w, grad + L.f_b}, s.df.data(), hT, pf, B);
  const std::size_t G = 3 * std::size_t(H);
  s.ws.dgi.resize(std::size_t(T) * B * G);
  s.ws.dgh.resize(std::size_t(T) * B * G);
  s.ws.dh.resize(std::size_t(B) * H);
  s.ws.dsum.resize(std::size_t(B) * G);
  s.dH1.assign(std::size_t(T) * B * H, S(0));
  gru_backward(gru_grads(grad, L.g2_wih, L.g2_whh, L.g2_bih, L.g2_bhh), s.dH1.data(),
               static_cast<S*>(nullptr), static_cast<S*>(nullptr), static_cast<const S*>(nullptr),
               s.dhT.data(), s.g2, h1, static_cast<const S*>(nullptr), p2, B, T, s.ws);
  gru_backward(gru_grads(grad, L.g1_wih, L.g1_whh, L.g1_bih, L.g1_bhh), static_cast<S*>(nullptr),
               static_cast<S*>(nullptr), static_cast<S*>(nullptr), s.dH1.data(),
               static_cast<const S*>(nullptr), s.g1, s.x_tm.data(), static_cast<const S*>(nullptr),
               p1, B, T, s.ws);
  return loss;
}

float rest_height(const Skeleton& skeleton) {
  Motion rest = make_rest_motion(skeleton, 1, 1.0f);
  Eigen::Vector3f lo, hi;
  motion_bounds(rest, lo, hi);
  const float h = hi.y() - lo.y();
  return h > 1e-6f ? h : 1.0f;
}

}  // namespace

std::size_t evaluator_size(const EvaluatorConfig& c) { return eval_layout(c).total; }

Evaluator make_evaluator(const EvaluatorConfig& c, std::uint64_t seed) {
  if (c.I <= 0 || c.H <= 0 || c.F <= 0 || c.A <= 0 || c.E <= 0 || c.T <= 0)
    throw Error("evaluator: every size must be positive");
  Evaluator ev;
  ev.config = c;
  const EvalLayout L = eval_layout(c);
  ev.params.resize(L.total);
  std::mt19937_64 rng(seed);
  auto fill = [&](std::size_t at, std::size_t n, double bound) {
    std::uniform_real_distribution<float> u(float(-bound), float(bound));
    for (std::size_t i = 0; i < n; ++i) ev.params[at + i] = u(rng);
  };
  const double gb = 1.0 / std::sqrt(double(c.H));
  fill(0, L.f_w, gb);  // both GRUs, as PyTorch: U(-1/sqrt(H), 1/sqrt(H))
  fill(L.f_w, L.a_w - L.f_w, 1.0 / std::sqrt(double(c.H)));
  fill(L.a_w, L.total - L.a_w, 1.0 / std::sqrt(double(c.F)));
  return ev;
}

int evaluator_input_width(int joints) { return 3 * joints + 2; }

void evaluator_input(const Motion& motion, int root, int start, int T, float* out) {
  if (start < 0 || start + T > motion.frames)
    throw Error("evaluator: window [" + std::to_string(start) + ", " + std::to_string(start + T) +
                ") is outside a clip of " + std::to_string(motion.frames) + " frames");
  const int J = motion.joint_count(), I = evaluator_input_width(J);
  const float scale = 1.0f / rest_height(motion.skeleton);
  std::vector<Eigen::Vector3f> pos, prev;
  std::vector<Eigen::Quaternionf> rot;
  forward_kinematics(motion, start, pos, &rot);
  // Heading of the first frame: the root's forward (local +Z) on the ground.
  const Eigen::Vector3f fwd = rot[root] * Eigen::Vector3f::UnitZ();
  const float yaw = (std::abs(fwd.x()) + std::abs(fwd.z()) > 1e-6f) ? std::atan2(fwd.x(), fwd.z()) : 0.0f;
  const Eigen::Matrix3f unyaw = Eigen::AngleAxisf(-yaw, Eigen::Vector3f::UnitY()).toRotationMatrix();
  for (int t = 0; t < T; ++t) {
    forward_kinematics(motion, start + t, pos);
    const Eigen::Vector3f ground(pos[root].x(), 0.0f, pos[root].z());
    float* o = out + std::size_t(t) * I;
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3f q = unyaw * (pos[j] - ground) * scale;
      o[3 * j] = q.x();
      o[3 * j + 1] = q.y();
      o[3 * j + 2] = q.z();
    }
    Eigen::Vector3f v = Eigen::Vector3f::Zero();
    if (t > 0) v = unyaw * (pos[root] - prev[root]) * (scale / motion.frame_time);
    o[3 * J] = v.x();
    o[3 * J + 1] = v.z();
    prev = pos;
  }
}

EvaluatorOutput evaluate(const Evaluator& ev, const float* x, int N, int T) {
  const EvaluatorConfig& c = ev.config;
  EvaluatorOutput out;
  out.features.resize(std::size_t(N) * c.F);
  out.activity.resize(N);
  out.emotion.resize(N);
  EvalScratch<float> s;
  const int batch = 256;
  for (int b0 = 0; b0 < N; b0 += batch) {
    const int B = std::min(batch, N - b0);
    eval_pass<float>(c, ev.params.data(), nullptr, x + std::size_t(b0) * T * c.I, nullptr, nullptr, B, T,
                     s, out.features.data() + std::size_t(b0) * c.F, out.activity.data() + b0,
                     out.emotion.data() + b0);
  }
  return out;
}

float train_evaluator(Evaluator& ev, const float* x, const int* activity, const int* emotion, int N,
                      int T, const EvaluatorTrainOptions& o) {
  const EvaluatorConfig& c = ev.config;
  AdamState adam = make_adam(ev.params.size(), o.lr, 0.9f, 0.999f);
  std::vector<float> grad(ev.params.size());
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(o.seed);
  std::vector<float> xb;
  std::vector<int> ab, eb;
  EvalScratch<float> s;
  float last = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    double sum = 0;
    int batches = 0;
    for (int b0 = 0; b0 + o.batch <= std::max(N, o.batch) && b0 < N; b0 += o.batch) {
      const int B = std::min(o.batch, N - b0);
      xb.resize(std::size_t(B) * T * c.I);
      ab.resize(B);
      eb.resize(B);
      for (int b = 0; b < B; ++b) {
        const int i = order[b0 + b];
        std::copy_n(x + std::size_t(i) * T * c.I, std::size_t(T) * c.I, xb.data() + std::size_t(b) * T * c.I);
        ab[b] = activity[i];
        eb[b] = emotion[i];
      }
      std::fill(grad.begin(), grad.end(), 0.0f);
      sum += eval_pass<float>(c, ev.params.data(), grad.data(), xb.data(), ab.data(), eb.data(), B, T, s,
                              nullptr, nullptr, nullptr);
      ++batches;
      const std::span<float> g[] = {grad};
      clip_global_norm(g, 5.0f);
      const std::span<float> p[] = {ev.params};
      const std::span<const float> gc[] = {grad};
      adam_step(adam, p, gc);
    }
    last = batches ? float(sum / batches) : 0.0f;
  }
  return last;
}

double evaluator_loss_grad_double(const EvaluatorConfig& c, const std::vector<double>& params,
                                  const double* x, const int* activity, const int* emotion, int B,
                                  int T, std::vector<double>* grad) {
  EvalScratch<double> s;
  if (grad) grad->assign(params.size(), 0.0);
  return eval_pass<double>(c, params.data(), grad ? grad->data() : nullptr, x, activity, emotion, B, T,
                           s, nullptr, nullptr, nullptr);
}

void save_evaluator(const std::string& path, const Evaluator& ev) {
  SafetensorsData d;
  FloatTensor t;
  t.shape = {static_cast<std::int64_t>(ev.params.size())};
  t.data = ev.params;
  d.tensors["evaluator.params"] = std::move(t);
  const EvaluatorConfig& c = ev.config;
  d.metadata["saae.kind"] = "evaluator";
  d.metadata["evaluator.config"] =
      nlohmann::json{{"I", c.I}, {"H", c.H}, {"F", c.F}, {"A", c.A}, {"E", c.E}, {"T", c.T}}.dump();
  d.metadata["evaluator.activities"] = nlohmann::json(ev.activities).dump();
  d.metadata["evaluator.emotions"] = nlohmann::json(ev.emotions).dump();
  d.metadata["evaluator.dataset_id"] = ev.dataset_id;
  d.metadata["evaluator.real_accuracy"] =
      nlohmann::json{{"activity", ev.real_activity_acc}, {"emotion", ev.real_emotion_acc}}.dump();
  save_safetensors(path, d);
}

Evaluator load_evaluator(const std::string& path) {
  const SafetensorsData d = load_safetensors(path, true);
  auto meta = [&](const char* key) -> const std::string& {
    const auto it = d.metadata.find(key);
    if (it == d.metadata.end()) throw Error(path + ": not an evaluator file (no metadata '" + key + "')");
    return it->second;
  };
  if (meta("saae.kind") != "evaluator") throw Error(path + ": not an evaluator file");
  Evaluator ev;
  try {
    const auto cfg = nlohmann::json::parse(meta("evaluator.config"));
    ev.config = {cfg.at("I"), cfg.at("H"), cfg.at("F"), cfg.at("A"), cfg.at("E"), cfg.at("T")};
    ev.activities = nlohmann::json::parse(meta("evaluator.activities")).get<std::vector<std::string>>();
    ev.emotions = nlohmann::json::parse(meta("evaluator.emotions")).get<std::vector<std::string>>();
    const auto acc = nlohmann::json::parse(meta("evaluator.real_accuracy"));
    ev.real_activity_acc = acc.at("activity");
    ev.real_emotion_acc = acc.at("emotion");
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": damaged evaluator metadata: " + e.what());
  }
  ev.dataset_id = meta("evaluator.dataset_id");
  const auto it = d.tensors.find("evaluator.params");
  if (it == d.tensors.end()) throw Error(path + ": evaluator file has no tensor 'evaluator.params'");
  if (it->second.data.size() != evaluator_size(ev.config))
    throw Error(path + ": evaluator parameters do not match its configuration");
  ev.params = it->second.data;
  return ev;
}

}  // namespace saae
