// core/model/saae_model.h: the SAAE model of ../shared/design/saae-model.md in Eigen.
//
// What it is: a GRU encoder x -> z, a GRU decoder z -> y and an MLP
// discriminator on z, each network's parameters in ONE flat float32 buffer
// (PyTorch's parameter order and row-major layout, so `named_tensors` gives
// the peer's names as views), three Adams with separate state, and the
// three-phase training step (reconstruction, discriminator, regularisation).
// Why flat buffers: Adam, clipping, checkpoints and the UI's weight snapshots
// all walk one contiguous array per network, and there is no per-tensor
// bookkeeping to get out of sync (llm.c).
//
// The layer code lives in core/nn/linear.h and core/nn/gru.h and the network code in
// core/model/saae_net.h, all templated on the scalar type, so that the double-
// precision gradient checks exercise the very code the model runs in float.
// This header is the public API that the trainer, the CLI and the studio use.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/nn/adam.h"
#include "core/nn/saae_workspace.h"

namespace saae {

// seq2seq: the autoencoder alone (phase 1). saae: unconditional adversarial
// autoencoder. csaae: encoder and decoder are fed c = onehot(activity) ++
// onehot(emotion).
enum class ModelKind { seq2seq, saae, csaae };
// gaussian: p(z) = N(0, I). mixture: one Gaussian mode per (activity, emotion)
// label pair, the supervised prior of the AAE paper (see sample_prior).
enum class PriorKind { gaussian, mixture };

struct ModelConfig {
  ModelKind kind = ModelKind::saae;
  int B = 64, T = 64, D = 136, H = 256, Z = 32, A = 0, E = 0;
  int disc_width = 256;
  PriorKind prior = PriorKind::gaussian;
  // csaae only: the discriminator judges [z ; c], so that the codes of every
  // label pair, not only all codes together, are pushed to p(z). The encoder
  // then cannot leave the labels in z, and a z drawn from the prior carries
  // no label of its own: c alone says what the decoder shows. Off, the model
  // is the reference definition (saae-model.md), as the bench and tiny
  // configurations keep it.
  bool disc_labels = false;
  // The encoder reads the window from its last frame to its first, as
  // Sutskever et al. (2014) reversed the source sentence: the state z is
  // made of then holds the first frames best, which are the frames the
  // decoder has to start from (and the phase of a quick cycle, a wave's,
  // that a decoder running on from h_0 must continue), and the last frames
  // worst. The default csaae of an earlier version.
  bool reverse_encoder = false;
  // The encoder reads the window both ways (Schuster & Paliwal 1997; the
  // encoder of Sketch-RNN, Ha & Eck 2018): a second GRU reads it last frame
  // first and z is made of both last states, so that it holds the first
  // frames, which the decoder starts from, as well as the last ones, which a
  // reversed encoder alone holds worst. It replaces reverse_encoder.
  bool bidirectional_encoder = false;
  // Octaves of a clock fed to the decoder beside [z ; c] at every step:
  // sin and cos of 2 pi t / p for periods p = 4, 8, ..., 4 * 2^(n-1) frames
  // (decoder_clock_period). With [z ; c] alone, constant over the window, a
  // cycle has to arise in the GRU's own dynamics and is hard to learn where
  // it is fast and moves few joints (a wave: its forearm was reconstructed
  // as the mean, never waving); the clock gives the decoder a time base
  // whose sines z can phase. 0: the reference decoder.
  int decoder_clock = 0;
  // Weight of a velocity term in the reconstruction loss: the mean squared
  // error of the frame-to-frame steps, (y_t - y_t-1) - (x_t - x_t-1). Under
  // the squared error alone a quick cycle whose phase the code does not pin
  // down (a wave's forearm) is reconstructed as its mean, which stands
  // still; the term makes standing still cost what the cycle's steps are
  // worth, and the decoder waves, at some cost in the squared error itself
  // (README). Training only; 0, the default: the reference loss.
  float velocity_loss = 0;
  // Weight of an amplitude term in the reconstruction loss: each feature's
  // spread (standard deviation) and speed (root mean square step) over the
  // window against the real window's. The term is blind to phase, so the
  // decoder no longer gains by averaging a cycle whose phase it cannot tell
  // (a wave, a tremor) into a still mean (README). Training only; 0: the
  // reference loss.
  float amplitude_loss = 0;
  // Width of the condition vector fed to encoder and decoder: A+E for csaae, else 0.
  int C() const { return kind == ModelKind::csaae ? A + E : 0; }
  // Width of the discriminator's input: Z, or Z + C when it sees the labels.
  int disc_input() const { return Z + (disc_labels ? C() : 0); }
  // The decoder's per-step clock inputs: 2 per octave.
  int clock_inputs() const { return 2 * decoder_clock; }
};

// Period in frames of octave k of the decoder's clock (ModelConfig::decoder_clock).
inline float decoder_clock_period(int k) {
  return 4.0f * static_cast<float>(1 << k);
}
// The most octaves a model may have (a period of 4 * 2^15 frames is far past any window).
inline constexpr int max_decoder_clock = 16;
// The largest weight of the velocity term (ModelConfig::velocity_loss).
inline constexpr float max_velocity_loss = 100.0f;
// The largest weight of the amplitude term (ModelConfig::amplitude_loss).
inline constexpr float max_amplitude_loss = 100.0f;
// The octaves of the default and small csaae's clock: periods 4 to 64 frames.
inline constexpr int default_decoder_clock = 5;

// The configurations of saae-model.md: "default" (B=64,T=64,H=256,Z=32),
// "small" (H=128), "tiny" (B=8,T=16,H=32,Z=8) and "bench" (default sizes
// with D=136, A=17, E=15 whatever D, A, E are passed). "default" and "small"
// csaae models have a discriminator that sees the labels (disc_labels), an
// encoder that reads both ways and a decoder clock of 5 octaves
// (bidirectional_encoder, decoder_clock); "tiny" and "bench", and the other kinds, keep the
// reference math. Throws saae::Error on an
// unknown name.
ModelConfig model_preset(std::string_view name, ModelKind kind, int D, int A, int E);
ModelKind parse_model_kind(std::string_view name);  // "seq2seq" | "saae" | "csaae"; throws saae::Error
std::string_view model_kind_name(ModelKind);

// Sizes of the three flat buffers for a configuration.
std::size_t encoder_size(const ModelConfig&);
std::size_t decoder_size(const ModelConfig&);
std::size_t discriminator_size(const ModelConfig&);

struct SaaeModel {
  ModelConfig config;
  AlignedVector<float> enc; // enc.weight_ih_l0, enc.weight_hh_l0, enc.bias_ih_l0, enc.bias_hh_l0, enc_z.weight, enc_z.bias
  AlignedVector<float> dec; // dec_h0.weight, dec_h0.bias, dec.weight_ih_l0, dec.weight_hh_l0, dec.bias_ih_l0, dec.bias_hh_l0, dec_y.weight, dec_y.bias
  AlignedVector<float> disc; // disc.0.weight, disc.0.bias, disc.2.weight, disc.2.bias, disc.4.weight, disc.4.bias
};

// PyTorch's default initialisation: GRU parameters U(-1/sqrt(H), 1/sqrt(H)),
// Linear weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in)). The generator
// is a fixed-algorithm mt19937_64, so a seed gives the same model everywhere.
// Throws saae::Error on non-positive sizes.
SaaeModel make_model(const ModelConfig&, std::uint64_t seed);

// A view into one of the flat buffers under the peer's parameter name
// ("enc.weight_ih_l0", "disc.2.weight", ...), shape as in PyTorch.
struct NamedTensor {
  std::string name;
  std::vector<int> shape;
  float* data;
  std::size_t size() const;
};
std::vector<NamedTensor> named_tensors(SaaeModel&);

// ae: encoder+decoder (lr 1e-3, betas 0.9/0.999); d: discriminator (1e-4,
// 0.5/0.999); g: encoder in phase 3 (1e-4, 0.5/0.999). Separate moments.
struct Optimizers {
  AdamState ae, d, g;
};
Optimizers make_optimizers(const SaaeModel&);

struct StepLosses {
  float L_rec = 0, L_D = 0, L_G = 0;
  float disc_acc = 0;                  // phase 2: fraction of real logits > 0 and fake logits < 0
  float norm_ae = 0, norm_d = 0, norm_g = 0;  // global gradient norms before clipping
};

// One training step on a minibatch: x (B,T,D) row-major, c (B,C) (may be null
// when C = 0), z_real (B,Z) prior samples for phase 2 (unused by seq2seq,
// which runs phase 1 only). B and T are the model's config.B and config.T.
StepLosses train_step(SaaeModel&, Optimizers&, const float* x, const float* c,
                      const float* z_real, Workspace&);

// x (B,T,D), c (B,C) -> z (B,Z). Any B and T.
void encode(const SaaeModel&, const float* x, const float* c, int B, int T, float* z, Workspace&);
// z (B,Z), c (B,C) -> y (B,T,D). Any B and T: the decoder runs for T steps.
void decode(const SaaeModel&, const float* z, const float* c, int B, int T, float* y, Workspace&);
// mean (y-x)^2 of the autoencoder on a batch, for validation; no update.
float reconstruction_loss(const SaaeModel&, const float* x, const float* c, int B, int T, Workspace&);

// Samples B codes of the prior into z (B,Z). For the mixture prior, the code
// of sample b is drawn from the mode of label pair (activity[b], emotion[b])
// (either array may be null, meaning label 0): mode m = activity*E + emotion
// (E counted as 1 when 0) has a fixed mean of norm 4 (a deterministic
// function of m) and standard deviation 0.5 per dimension.
void sample_prior(const ModelConfig&, std::mt19937_64&, const int* activity, const int* emotion,
                  int B, float* z);
Eigen::VectorXf mixture_mode_mean(const ModelConfig&, int mode);

// Seq2Seq sampling: a full-covariance Gaussian fitted to the training codes.
struct LatentGaussian {
  Eigen::VectorXf mean;  // (Z)
  Eigen::MatrixXf chol;  // (Z,Z) lower-triangular L with L L^T = covariance (+1e-6 I)
};
// codes (N,Z) row-major, N >= 2. Throws saae::Error on too few codes.
LatentGaussian fit_gaussian(const float* codes, int N, int Z);
// Draws B codes into z (B,Z).
void sample(const LatentGaussian&, std::mt19937_64&, int B, float* z);

// Conditional sampling: where the training codes of each (activity, emotion)
// pair lie. The adversarial prior matches the codes of all labels together
// to p(z), not those of each label, so the encoder, which sees the labels,
// still writes them into z: on the demo corpus the pairs' mean codes lie
// 2.9 to 6.0 from the origin (median 4.0) with a spread of 0.7 per
// dimension around them, and a z drawn from N(0, I) carries some other
// pair's style, which the decoder follows rather than c. Drawing
// z around the asked pair's codes instead gives clips that show the labels.
struct LabelLatents {
  int A = 0, E = 0;
  Eigen::MatrixXf mean;    // (A*E, Z): row a*E + e
  Eigen::VectorXf std;     // (Z): spread of the codes around their pair's mean, pooled over pairs
  std::vector<int> count;  // (A*E): training codes of each pair
};
// codes (N,Z) row-major with their labels. A pair with at least 2 codes gets
// their mean; any other the additive estimate mean(a) + mean(e) - mean(all),
// from the codes of its activity and of its emotion. Throws saae::Error on
// fewer than 2 codes or a label outside [0, A) x [0, E).
LabelLatents fit_label_latents(const float* codes, const int* activity, const int* emotion, int N, int A,
                               int E, int Z);
// The mean code of a label pair (row a*E + e); throws saae::Error outside.
Eigen::VectorXf label_latent_mean(const LabelLatents&, int activity, int emotion);
// How far a code moves when its labels change from one pair to another:
// the difference of the two pairs' means (restyling moves codes by it).
Eigen::VectorXf label_latent_shift(const LabelLatents&, int from_activity, int from_emotion, int to_activity,
                                   int to_emotion);
// Draws B codes into z (B,Z), code b around the pair (activity[b], emotion[b]):
// mean + std * N(0, I).
void sample_label_latents(const LabelLatents&, std::mt19937_64&, const int* activity, const int* emotion,
                          int B, float* z);

// Threads for the model's OpenMP loops (the calling thread's setting; Eigen's
// own product threads are switched off once, process-wide). The default is
// max(1, hardware threads - 1), which leaves one core for the UI.
void set_threads(int n);
int default_threads();
int get_threads();

// The peer's FLOP count of one training step (torch_saae.py flops_per_step):
// 3 x the forward matmul FLOPs. Used to report GFLOP/s comparable with the peer.
double flops_per_step(const ModelConfig&);

}  // namespace saae
