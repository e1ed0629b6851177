// core/model/saae_model.cpp: the float SAAE model: presets, initialisation, named
// views, the three-phase training step, inference, priors, threads.
#include "core/model/saae_model.h"

#include <omp.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <thread>

#include "core/base/error.h"
#include "core/model/saae_net.h"

namespace saae {

// ---- configurations ---------------------------------------------------------

ModelConfig model_preset(std::string_view name, ModelKind kind, int D, int A, int E) {
  ModelConfig c;
  c.kind = kind;
  c.D = D;
  c.A = A;
  c.E = E;
  if (name == "default" || name == "small") {
    c.B = 64, c.T = 64, c.H = name == "default" ? 256 : 128, c.Z = 32;
    // A csaae's additions to the reference model (saae_model.h, ModelConfig).
    const bool conditional = kind == ModelKind::csaae;
    c.disc_labels = conditional;
    c.bidirectional_encoder = conditional;
    c.decoder_clock = conditional ? default_decoder_clock : 0;
  } else if (name == "tiny") {
    c.B = 8, c.T = 16, c.H = 32, c.Z = 8;
  } else if (name == "bench") {
    c.B = 64, c.T = 64, c.D = 136, c.H = 256, c.Z = 32, c.A = 17, c.E = 15;
  } else {
    throw Error("unknown model preset '" + std::string(name) + "' (expected default, small, tiny or bench)");
  }
  return c;
}

ModelKind parse_model_kind(std::string_view name) {
  if (name == "seq2seq") return ModelKind::seq2seq;
  if (name == "saae") return ModelKind::saae;
  if (name == "csaae") return ModelKind::csaae;
  throw Error("unknown model kind '" + std::string(name) + "' (expected seq2seq, saae or csaae)");
}

std::string_view model_kind_name(ModelKind k) {
  switch (k) {
    case ModelKind::seq2seq: return "seq2seq";
    case ModelKind::saae: return "saae";
    case ModelKind::csaae: return "csaae";
  }
  return "?";
}

std::size_t encoder_size(const ModelConfig& c) { return static_cast<std::size_t>(encoder_param_count(net_dims(c))); }
std::size_t decoder_size(const ModelConfig& c) { return static_cast<std::size_t>(decoder_param_count(net_dims(c))); }
std::size_t discriminator_size(const ModelConfig& c) { return static_cast<std::size_t>(disc_param_count(net_dims(c))); }

// ---- initialisation and named views -----------------------------------------

namespace {

void check_config(const ModelConfig& c) {
  if (c.B <= 0 || c.T <= 0 || c.D <= 0 || c.H <= 0 || c.Z <= 0 || c.disc_width <= 0 || c.A < 0 || c.E < 0)
    throw Error("invalid model configuration: B=" + std::to_string(c.B) + " T=" + std::to_string(c.T) +
                " D=" + std::to_string(c.D) + " H=" + std::to_string(c.H) + " Z=" + std::to_string(c.Z) +
                " A=" + std::to_string(c.A) + " E=" + std::to_string(c.E) +
                " disc_width=" + std::to_string(c.disc_width) + " (sizes must be positive)");
  if (c.reverse_encoder && c.bidirectional_encoder)
    throw Error(
        "invalid model configuration: reverse_encoder and bidirectional_encoder are both set (the "
        "bidirectional encoder reads the frames both ways; choose one)");
  if (!(c.velocity_loss >= 0 && c.velocity_loss <= max_velocity_loss))
    throw Error("invalid model configuration: velocity_loss = " + std::to_string(c.velocity_loss) +
                " (a weight from 0 to " + std::to_string(static_cast<int>(max_velocity_loss)) +
                ")");
  if (!(c.amplitude_loss >= 0 && c.amplitude_loss <= max_amplitude_loss))
    throw Error(
        "invalid model configuration: amplitude_loss = " + std::to_string(c.amplitude_loss) +
        " (a weight from 0 to " + std::to_string(static_cast<int>(max_amplitude_loss)) + ")");
}

// Uniform in [0,1) from the top 24 bits: the same numbers on every platform,
// unlike std::uniform_real_distribution.
float uniform01(std::mt19937_64& rng) { return static_cast<float>(rng() >> 40) * (1.0f / 16777216.0f); }

// Box-Muller on 53-bit uniforms, again platform-independent.
double standard_normal(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * (1.0 / 9007199254740992.0);  // (0,1]
  const double u2 = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

struct TensorSpec {
  std::string name;
  std::vector<int> shape;
  float bound;  // PyTorch default init: U(-bound, bound)
};

// The parameters of the three networks in PyTorch's order; `net` 0, 1, 2 are
// encoder, decoder, discriminator.
std::vector<std::pair<int, TensorSpec>> tensor_specs(const ModelConfig& c) {
  const int H = c.H, G = 3 * H, C = c.C(), K = c.Z + C, W = c.disc_width, Zd = c.disc_input(),
            P = c.clock_inputs();
  const float gb = 1.0f / std::sqrt(static_cast<float>(H));
  auto lb = [](int fan_in) { return 1.0f / std::sqrt(static_cast<float>(fan_in)); };
  const int He = c.bidirectional_encoder ? 2 * H : H;
  // clang-format off
  std::vector<std::pair<int, TensorSpec>> specs = {
      {0, {"enc.weight_ih_l0", {G, c.D + C}, gb}}, {0, {"enc.weight_hh_l0", {G, H}, gb}},
      {0, {"enc.bias_ih_l0", {G}, gb}},            {0, {"enc.bias_hh_l0", {G}, gb}},
      {1, {"dec_h0.weight", {H, K}, lb(K)}},       {1, {"dec_h0.bias", {H}, lb(K)}},
      {1, {"dec.weight_ih_l0", {G, P + K}, gb}},   {1, {"dec.weight_hh_l0", {G, H}, gb}},
      {1, {"dec.bias_ih_l0", {G}, gb}},            {1, {"dec.bias_hh_l0", {G}, gb}},
      {1, {"dec_y.weight", {c.D, H}, lb(H)}},      {1, {"dec_y.bias", {c.D}, lb(H)}},
      {2, {"disc.0.weight", {W, Zd}, lb(Zd)}},     {2, {"disc.0.bias", {W}, lb(Zd)}},
      {2, {"disc.2.weight", {W, W}, lb(W)}},       {2, {"disc.2.bias", {W}, lb(W)}},
      {2, {"disc.4.weight", {1, W}, lb(W)}},       {2, {"disc.4.bias", {1}, lb(W)}},
  };
  std::vector<std::pair<int, TensorSpec>> enc_z = {
      {0, {"enc_z.weight", {c.Z, He}, lb(He)}},    {0, {"enc_z.bias", {c.Z}, lb(He)}},
  };
  std::vector<std::pair<int, TensorSpec>> enc_reverse = {
      {0, {"enc.weight_ih_l0_reverse", {G, c.D + C}, gb}}, {0, {"enc.weight_hh_l0_reverse", {G, H}, gb}},
      {0, {"enc.bias_ih_l0_reverse", {G}, gb}},            {0, {"enc.bias_hh_l0_reverse", {G}, gb}},
  };
  // clang-format on
  if (c.bidirectional_encoder) enc_z.insert(enc_z.begin(), enc_reverse.begin(), enc_reverse.end());
  specs.insert(specs.begin() + 4, enc_z.begin(), enc_z.end());
  return specs;
}

std::size_t shape_size(const std::vector<int>& s) {
  std::size_t n = 1;
  for (int k : s) n *= static_cast<std::size_t>(k);
  return n;
}

}  // namespace

std::size_t NamedTensor::size() const { return shape_size(shape); }

SaaeModel make_model(const ModelConfig& config, std::uint64_t seed) {
  check_config(config);
  SaaeModel m;
  m.config = config;
  m.enc.resize(encoder_size(config));
  m.dec.resize(decoder_size(config));
  m.disc.resize(discriminator_size(config));
  std::mt19937_64 rng(seed);
  for (auto& t : named_tensors(m)) {
    const float bound = [&] {
      for (auto& [net, spec] : tensor_specs(config))
        if (spec.name == t.name) return spec.bound;
      return 0.0f;
    }();
    for (std::size_t i = 0; i < t.size(); ++i) t.data[i] = bound * (2.0f * uniform01(rng) - 1.0f);
  }
  return m;
}

std::vector<NamedTensor> named_tensors(SaaeModel& m) {
  std::vector<NamedTensor> out;
  float* base[3] = {m.enc.data(), m.dec.data(), m.disc.data()};
  std::size_t off[3] = {0, 0, 0};
  for (auto& [net, spec] : tensor_specs(m.config)) {
    out.push_back({spec.name, spec.shape, base[net] + off[net]});
    off[net] += shape_size(spec.shape);
  }
  return out;
}

Optimizers make_optimizers(const SaaeModel& m) {
  return {make_adam(m.enc.size() + m.dec.size(), 1e-3f, 0.9f, 0.999f),
          make_adam(m.disc.size(), 1e-4f, 0.5f, 0.999f), make_adam(m.enc.size(), 1e-4f, 0.5f, 0.999f)};
}

// ---- training and inference ---------------------------------------------------

namespace {
constexpr float clip_norm = 5.0f;
}

StepLosses train_step(SaaeModel& m, Optimizers& opt, const float* x, const float* c, const float* z_real,
                      Workspace& ws) {
  const ModelConfig& cfg = m.config;
  const NetDims d = net_dims(cfg);
  const int B = cfg.B, T = cfg.T;
  ws.reserve(cfg, B, T);
  StepLosses out;
  std::span<float> genc(ws.g_enc), gdec(ws.g_dec), gdisc(ws.g_disc);
  std::span<float> penc(m.enc), pdec(m.dec), pdisc(m.disc);

  // 1. Reconstruction: Adam on encoder + decoder, clipped together.
  out.L_rec = ae_loss_grad(genc.data(), gdec.data(), m.enc.data(), m.dec.data(), d, x, c, B, T, ws);
  {
    const std::span<float> g[] = {genc, gdec};
    out.norm_ae = clip_global_norm(g, clip_norm);
    const std::span<float> p[] = {penc, pdec};
    const std::span<const float> gc[] = {genc, gdec};
    adam_step(opt.ae, p, gc);
  }
  if (cfg.kind == ModelKind::seq2seq) return out;

  // 2. Discriminator on z_real and z_fake = Enc(x) from the updated encoder.
  //    The encoder does not change before phase 3, so its caches serve both.
  encoder_forward(m.enc.data(), d, x, c, B, T, ws);
  out.L_D = disc_loss_grad(gdisc.data(), m.disc.data(), d, z_real, ws.z.data(), c, B, ws, &out.disc_acc);
  {
    const std::span<float> g[] = {gdisc};
    out.norm_d = clip_global_norm(g, clip_norm);
    const std::span<float> p[] = {pdisc};
    const std::span<const float> gc[] = {gdisc};
    adam_step(opt.d, p, gc);
  }

  // 3. Regularisation through the updated D: Adam on the encoder only.
  out.L_G = gen_loss_grad_cached(genc.data(), m.enc.data(), m.disc.data(), d, B, T, ws);
  {
    const std::span<float> g[] = {genc};
    out.norm_g = clip_global_norm(g, clip_norm);
    const std::span<float> p[] = {penc};
    const std::span<const float> gc[] = {genc};
    adam_step(opt.g, p, gc);
  }
  return out;
}

void encode(const SaaeModel& m, const float* x, const float* c, int B, int T, float* z, Workspace& ws) {
  ws.reserve(m.config, B, T);
  const NetDims d = net_dims(m.config);
  encoder_forward(m.enc.data(), d, x, c, B, T, ws);
  std::copy_n(ws.z.data(), static_cast<long>(B) * d.Z, z);
}

void decode(const SaaeModel& m, const float* z, const float* c, int B, int T, float* y, Workspace& ws) {
  ws.reserve(m.config, B, T);
  const NetDims d = net_dims(m.config);
  decoder_forward(m.dec.data(), d, z, c, B, T, ws);
  // Back from time-major (T,B,D) to the caller's (B,T,D).
  for (int t = 0; t < T; ++t)
    for (int b = 0; b < B; ++b)
      std::copy_n(ws.y_tm.data() + (static_cast<long>(t) * B + b) * d.D, d.D,
                  y + (static_cast<long>(b) * T + t) * d.D);
}

float reconstruction_loss(const SaaeModel& m, const float* x, const float* c, int B, int T, Workspace& ws) {
  ws.reserve(m.config, B, T);
  const NetDims d = net_dims(m.config);
  encoder_forward(m.enc.data(), d, x, c, B, T, ws);
  decoder_forward(m.dec.data(), d, ws.z.data(), c, B, T, ws);
  return rec_loss(d, B, T, false, ws);
}

// ---- priors -------------------------------------------------------------------

Eigen::VectorXf mixture_mode_mean(const ModelConfig& cfg, int mode) {
  // A fixed direction per mode, from a generator seeded by the mode alone.
  std::mt19937_64 rng(0x5AAE0000ULL + static_cast<std::uint64_t>(mode));
  Eigen::VectorXd v(cfg.Z);
  for (int i = 0; i < cfg.Z; ++i) v[i] = standard_normal(rng);
  return (4.0 * v / v.norm()).cast<float>();
}

void sample_prior(const ModelConfig& cfg, std::mt19937_64& rng, const int* activity, const int* emotion, int B,
                  float* z) {
  for (int b = 0; b < B; ++b) {
    float* zb = z + static_cast<long>(b) * cfg.Z;
    if (cfg.prior == PriorKind::gaussian) {
      for (int i = 0; i < cfg.Z; ++i) zb[i] = static_cast<float>(standard_normal(rng));
      continue;
    }
    const int a = activity ? activity[b] : 0, e = emotion ? emotion[b] : 0;
    if (a < 0 || (cfg.A > 0 && a >= cfg.A) || e < 0 || (cfg.E > 0 && e >= cfg.E))
      throw Error("sample_prior: label (activity " + std::to_string(a) + ", emotion " + std::to_string(e) +
                  ") is outside the model's " + std::to_string(cfg.A) + " activities and " +
                  std::to_string(cfg.E) + " emotions");
    const Eigen::VectorXf mu = mixture_mode_mean(cfg, a * std::max(1, cfg.E) + e);
    for (int i = 0; i < cfg.Z; ++i) zb[i] = mu[i] + 0.5f * static_cast<float>(standard_normal(rng));
  }
}

LatentGaussian fit_gaussian(const float* codes, int N, int Z) {
  if (N < 2 || Z <= 0)
    throw Error("fit_gaussian: need at least 2 latent codes, got " + std::to_string(N));
  Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> X(codes, N, Z);
  const Eigen::MatrixXd Xd = X.cast<double>();
  const Eigen::VectorXd mean = Xd.colwise().mean().transpose();
  const Eigen::MatrixXd Xc = Xd.rowwise() - mean.transpose();
  Eigen::MatrixXd cov = (Xc.transpose() * Xc) / static_cast<double>(N - 1);
  cov.diagonal().array() += 1e-6;  // keeps the factorisation defined for degenerate codes
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) throw Error("fit_gaussian: the latent covariance is not positive definite");
  return {mean.cast<float>(), Eigen::MatrixXd(llt.matrixL()).cast<float>()};
}

void sample(const LatentGaussian& g, std::mt19937_64& rng, int B, float* z) {
  const int Z = static_cast<int>(g.mean.size());
  Eigen::VectorXf e(Z);
  for (int b = 0; b < B; ++b) {
    for (int i = 0; i < Z; ++i) e[i] = static_cast<float>(standard_normal(rng));
    Eigen::Map<Eigen::VectorXf>(z + static_cast<long>(b) * Z, Z) = g.mean + g.chol * e;
  }
}

LabelLatents fit_label_latents(const float* codes, const int* activity, const int* emotion, int N, int A,
                               int E, int Z) {
  if (N < 2 || A < 1 || E < 1 || Z < 1)
    throw Error("fit_label_latents: need at least 2 labelled codes, got " + std::to_string(N));
  const int P = A * E;
  Eigen::MatrixXd pair_sum = Eigen::MatrixXd::Zero(P, Z), act_sum = Eigen::MatrixXd::Zero(A, Z),
                  emo_sum = Eigen::MatrixXd::Zero(E, Z);
  Eigen::VectorXd all_sum = Eigen::VectorXd::Zero(Z);
  std::vector<int> pair_n(P, 0), act_n(A, 0), emo_n(E, 0);
  auto code = [&](int n) {
    return Eigen::Map<const Eigen::VectorXf>(codes + static_cast<std::size_t>(n) * Z, Z).cast<double>();
  };
  for (int n = 0; n < N; ++n) {
    const int a = activity[n], e = emotion[n];
    if (a < 0 || a >= A || e < 0 || e >= E)
      throw Error("fit_label_latents: code " + std::to_string(n) + " has label (" + std::to_string(a) + ", " +
                  std::to_string(e) + "), outside " + std::to_string(A) + " activities x " + std::to_string(E) +
                  " emotions");
    const Eigen::VectorXd z = code(n);
    pair_sum.row(a * E + e) += z.transpose();
    act_sum.row(a) += z.transpose();
    emo_sum.row(e) += z.transpose();
    all_sum += z;
    ++pair_n[a * E + e];
    ++act_n[a];
    ++emo_n[e];
  }
  const Eigen::VectorXd all_mean = all_sum / N;
  LabelLatents out;
  out.A = A;
  out.E = E;
  out.count = pair_n;
  out.mean.resize(P, Z);
  for (int a = 0; a < A; ++a)
    for (int e = 0; e < E; ++e) {
      const int p = a * E + e;
      if (pair_n[p] >= 2) {
        out.mean.row(p) = (pair_sum.row(p) / pair_n[p]).cast<float>();
        continue;
      }
      // Too few codes of its own: the activity's and the emotion's shifts from
      // the overall mean, added (a label never seen contributes no shift).
      Eigen::VectorXd m = all_mean;
      if (act_n[a] > 0) m += act_sum.row(a).transpose() / act_n[a] - all_mean;
      if (emo_n[e] > 0) m += emo_sum.row(e).transpose() / emo_n[e] - all_mean;
      out.mean.row(p) = m.transpose().cast<float>();
    }
  // Pooled spread around the pair means, over pairs with at least 2 codes;
  // the spread around the overall mean if no pair has two.
  Eigen::VectorXd sq = Eigen::VectorXd::Zero(Z);
  long dof = 0;
  for (int n = 0; n < N; ++n) {
    const int p = activity[n] * E + emotion[n];
    if (pair_n[p] < 2) continue;
    sq += (code(n) - out.mean.row(p).transpose().cast<double>()).array().square().matrix();
    ++dof;
  }
  dof -= std::count_if(pair_n.begin(), pair_n.end(), [](int k) { return k >= 2; });
  if (dof < 1) {
    sq.setZero();
    for (int n = 0; n < N; ++n) sq += (code(n) - all_mean).array().square().matrix();
    dof = N - 1;
  }
  out.std = (sq / static_cast<double>(dof)).cwiseSqrt().cwiseMax(1e-4).cast<float>();
  return out;
}

Eigen::VectorXf label_latent_mean(const LabelLatents& l, int activity, int emotion) {
  if (activity < 0 || activity >= l.A || emotion < 0 || emotion >= l.E)
    throw Error("label_latent_mean: label (activity " + std::to_string(activity) + ", emotion " +
                std::to_string(emotion) + ") is outside the model's " + std::to_string(l.A) + " activities and " +
                std::to_string(l.E) + " emotions");
  return l.mean.row(activity * l.E + emotion).transpose();
}

Eigen::VectorXf label_latent_shift(const LabelLatents& l, int from_activity, int from_emotion, int to_activity,
                                   int to_emotion) {
  return label_latent_mean(l, to_activity, to_emotion) - label_latent_mean(l, from_activity, from_emotion);
}

void sample_label_latents(const LabelLatents& l, std::mt19937_64& rng, const int* activity, const int* emotion,
                          int B, float* z) {
  const int Z = static_cast<int>(l.std.size());
  for (int b = 0; b < B; ++b) {
    const Eigen::VectorXf mean = label_latent_mean(l, activity[b], emotion[b]);
    float* zb = z + static_cast<std::size_t>(b) * Z;
    for (int i = 0; i < Z; ++i) zb[i] = mean[i] + l.std[i] * static_cast<float>(standard_normal(rng));
  }
}

// ---- threads and FLOPs ------------------------------------------------------------

void set_threads(int n) {
  // The model parallelises by itself over row blocks (core/base/parallel.h);
  // Eigen's own GEMM threads stay off. That setting is one global inside
  // Eigen which every product reads, so it is written once only: a second
  // write from the trainer's thread while the UI's thread multiplies would
  // be a data race. OpenMP's thread count is per thread, set every time.
  static std::once_flag eigen_single;  // NOLINT: the once-only guard of Eigen's own global
  std::call_once(eigen_single, [] { Eigen::setNbThreads(1); });
  omp_set_num_threads(std::max(1, n));
}

int default_threads() {
  const int hw = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, hw - 1);
}

int get_threads() { return omp_get_max_threads(); }

double flops_per_step(const ModelConfig& c) {
  const double B = c.B, T = c.T, D = c.D, H = c.H, Z = c.Z, C = c.A + c.E, W = c.disc_width;
  auto gru = [&](double I) { return T * 2 * B * 3 * H * (I + H); };
  const double enc = (c.bidirectional_encoder ? 2 : 1) * gru(D + C) +
                     2 * B * (c.bidirectional_encoder ? 2 : 1) * H * Z;
  const double dec = 2 * B * (Z + C) * H + gru(Z + C + c.clock_inputs()) + T * 2 * B * H * D;
  const double disc = 2 * B * (c.disc_input() * W + W * W + W);
  return 3 * (enc + dec + enc + 3 * disc);
}

}  // namespace saae
