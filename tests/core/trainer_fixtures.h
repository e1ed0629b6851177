// tests/core/trainer_fixtures.h: the small trainer set-ups that the trainer
// tests share: learnable synthetic windows, a tiny model and its options.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/model/model_file.h"
#include "core/model/trainer.h"

namespace saae::test {

// N windows of smooth sinusoids whose frequency depends on the labels, so the
// autoencoder has something learnable.
inline WindowSet synthetic_windows(int N, int T, int D, int A, int E, int seed) {
  WindowSet w;
  w.T = T;
  w.D = D;
  for (int i = 0; i < N; ++i) {
    const int a = (i + seed) % A, e = (i / A + seed) % E;
    w.add_window(static_cast<std::int64_t>(i) * T, a, e);
    for (int t = 0; t < T; ++t)
      for (int d = 0; d < D; ++d)
        w.frames.push_back(std::sin(0.2f * (a + 1) * t + 0.5f * d + 0.3f * e + 0.1f * i));
  }
  return w;
}

struct TinySetup {
  SaaeModel model;
  WindowSet train, val;
};

// The tiny configuration on 12 features, 3 activities and 2 emotions.
inline TinySetup tiny_setup(ModelKind kind, int N = 40) {
  const ModelConfig cfg = model_preset("tiny", kind, 12, 3, 2);
  return {make_model(cfg, 5), synthetic_windows(N, cfg.T, 12, 3, 2, 0), synthetic_windows(12, cfg.T, 12, 3, 2, 1)};
}

// One thread, a fixed seed, and a file template that matches tiny_setup.
inline TrainerOptions tiny_options(int epochs) {
  TrainerOptions o;
  o.epochs = epochs;
  o.seed = 3;
  o.threads = 1;
  o.snapshot_every = 2;
  o.file_template.norm_mean.assign(12, 0.0f);
  o.file_template.norm_std.assign(12, 1.0f);
  o.file_template.activities = {"a0", "a1", "a2"};
  o.file_template.emotions = {"e0", "e1"};
  return o;
}

}  // namespace saae::test
