// tests/ui/studio_fixtures.h: what the App tests share: a headless App on
// the demo corpus with its own scratch settings folder, a small model file
// with random weights, and a measure of how far two motions differ.
#pragma once

#include <catch2/catch.hpp>
#include <string>

#include "app/studio/studio_app.h"
#include "tests/test_paths.h"

namespace saae::test {

inline app::StudioOptions headless(const std::string& name) {
  app::StudioOptions o;
  o.headless = true;
  o.data = "demo";
  o.config_dir = test::scratch_dir(name).string();
  o.save_settings = false;
  return o;
}

// A small conditional model on the demo corpus, random weights: enough for
// decoding to depend on z and on the labels.
inline std::string write_model(const std::string& dir, std::uint64_t seed,
                               bool label_latents = false) {
  const Dataset d = load_dataset_or_demo("demo");
  const Split split = split_by_clip(d, 1);
  const NormStats norm = compute_norm_stats(d, split.train);
  ModelBundle b = model_file_template(d, norm);
  ModelConfig cfg =
      model_preset("tiny", ModelKind::csaae, d.dim(), static_cast<int>(d.activities.size()),
                   static_cast<int>(d.emotions.size()));
  b.model = make_model(cfg, seed);
  if (label_latents) {
    // Pair p = a * E + e is centred on (p, p, ..., p), with a small spread.
    LabelLatents l;
    l.A = cfg.A;
    l.E = cfg.E;
    l.mean.resize(cfg.A * cfg.E, cfg.Z);
    for (int p = 0; p < cfg.A * cfg.E; ++p) l.mean.row(p).setConstant(static_cast<float>(p));
    l.std = Eigen::VectorXf::Constant(cfg.Z, 0.01f);
    l.count.assign(static_cast<std::size_t>(cfg.A * cfg.E), 3);
    b.label_latents = l;
  }
  const std::string path =
      dir + "/model-" + std::to_string(seed) + (label_latents ? "-ll" : "") + ".safetensors";
  save_model_file(path, b);
  return path;
}

inline double motion_difference(const Motion& a, const Motion& b) {
  REQUIRE(a.rotations.size() == b.rotations.size());
  double s = 0;
  for (std::size_t i = 0; i < a.rotations.size(); ++i)
    s += (a.rotations[i].coeffs() - b.rotations[i].coeffs()).norm();
  return s / static_cast<double>(a.rotations.size());
}

// n frames, each with the latent map (computed on a thread of its own)
// taken in before the next, so that a test sees the map a frame after the
// change that asked for it.
inline void frames(app::App& app, int n) {
  for (int i = 0; i < n; ++i) {
    app.frame(1.0 / 60);
    app.wait_for_map();
  }
}

}  // namespace saae::test
