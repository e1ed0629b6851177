// core/eval/evaluator.h: an independent evaluator network for generated motion.
//
// The recognition accuracy, FID, diversity and multimodality of generated
// clips are measured in the feature space of a classifier trained on real
// clips only (Action2Motion, ACTOR): a 2-layer GRU(128) over per-frame joint
// positions, h_0 = 0, a 30-D tanh feature layer on the last state and two
// heads, activity and emotion. It reuses the model's GRU layer (core/nn/gru.h),
// and its parameters sit in one flat buffer that Adam walks.
//
// Input of a frame (evaluator_input): every joint's position relative to the
// trajectory root's ground point, in the heading frame of the window's first
// frame, divided by the skeleton's rest height, plus the root's planar
// velocity in that frame; dimension 3J + 2. Positions (not the model's
// features) keep the evaluator independent of the model's representation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/motion/motion.h"

namespace saae {

struct EvaluatorConfig {
  int I = 0;        // input width per frame (3J + 2)
  int H = 128;      // GRU width, both layers
  int F = 30;       // feature width
  int A = 0, E = 0; // classes of the two heads
  int T = 64;       // window length it was trained on
};

struct Evaluator {
  EvaluatorConfig config;
  std::vector<float> params;  // gru1 (W_ih, W_hh, b_ih, b_hh), gru2 (...), feat (W, b), head_a (W, b), head_e (W, b)
  std::vector<std::string> activities, emotions;
  std::string dataset_id;     // fingerprint of the data it was trained on
  float real_activity_acc = 0, real_emotion_acc = 0;  // on the real test split: the ceiling
};

std::size_t evaluator_size(const EvaluatorConfig&);
Evaluator make_evaluator(const EvaluatorConfig&, std::uint64_t seed);

// Per-frame evaluator input of frames [start, start + T) of a motion, into
// out (T, I) row-major. `root` is the trajectory joint. Throws on a window
// past the clip's end.
void evaluator_input(const Motion& motion, int root, int start, int T, float* out);
int evaluator_input_width(int joints);

struct EvaluatorOutput {
  std::vector<float> features;        // (N, F)
  std::vector<int> activity, emotion; // argmax of each head, (N)
};
// x (N, T, I) row-major; runs in batches.
EvaluatorOutput evaluate(const Evaluator&, const float* x, int N, int T);

struct EvaluatorTrainOptions {
  int epochs = 30, batch = 64;
  float lr = 1e-3f;
  std::uint64_t seed = 0;
};
// Trains on x (N, T, I) with labels; returns the mean loss of the last epoch.
float train_evaluator(Evaluator&, const float* x, const int* activity, const int* emotion, int N,
                      int T, const EvaluatorTrainOptions&);

// Double-precision loss and gradient of one batch, for gradient checks:
// mean cross-entropy of both heads. grad has evaluator_size entries.
double evaluator_loss_grad_double(const EvaluatorConfig&, const std::vector<double>& params,
                                  const double* x, const int* activity, const int* emotion, int B,
                                  int T, std::vector<double>* grad);

// Saved as safetensors (tensor "evaluator.params") with the configuration,
// labels, dataset id and real accuracies in the metadata.
void save_evaluator(const std::string& path, const Evaluator&);
Evaluator load_evaluator(const std::string& path);

}  // namespace saae
