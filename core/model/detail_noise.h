// core/model/detail_noise.h: the fast detail a decoder's mean leaves out,
// fitted after training and sampled into generated clips.
//
// The decoder is trained on a squared error, so it gives the mean of what
// could follow a code: where the data shakes with a phase no code can
// carry (a tremor, the flutter of a tired stance), the mean is still. On
// the demo corpus the angry and tired takes are mostly such shake (a bow
// keeps 0.22 of its motion once averaged over 5 frames), and the generated
// bows stood still between bows, at 0.43 of the real motion. The detail is
// modelled as noise, which is what it is to the model: for each label pair
// and feature, an autoregressive process whose autocovariance is what the
// model's reconstructions of the training windows lack against the windows
// themselves in their fast part (what a Gaussian of kDetailSeconds leaves).
// Where the decoder already has as much fast motion as the data, nothing
// is added.
#pragma once

#include <cstdint>
#include <vector>

#include "core/model/saae_model.h"
#include "core/motion/skeleton.h"

namespace saae {

struct WindowSet;

// The standard deviation, in seconds, of the Gaussian whose residue is the
// fast part: 2 frames at 30 fps, which keeps a 4 to 8 Hz shake and passes
// under half of anything slower than 2 Hz.
constexpr float kDetailSeconds = 1.0f / 15.0f;

// The order of each feature's autoregression: three past frames, so that
// the fit can match the missing part's autocovariance up to the lag a third
// difference (the jerk) reads.
constexpr int kDetailOrder = 3;
constexpr int kDetailStride = kDetailOrder + 1;  // floats per feature: a_1..a_p, sigma
// Steps each process runs before the first frame (add_detail_noise).
constexpr int kDetailBurnIn = 256;

struct DetailNoise {
  int A = 0, E = 0, D = 0;
  // (A*E, D, kDetailStride), row a*E + e: per feature a_1..a_p and the
  // innovation's standard deviation of x_t = sum_k a_k x_{t-k} + sigma e_t,
  // in normalised feature units. sigma 0: nothing is added to that feature.
  std::vector<float> ar;
  const float* pair(int activity, int emotion) const {
    return ar.data() + (static_cast<std::size_t>(activity) * E + emotion) * D * kDetailStride;
  }
};

// Detail for A x E label pairs (at least 1 each) and D features that adds
// nothing: every coefficient 0.
DetailNoise empty_detail(int A, int E, int D);

// Fits the detail of the training windows (normalised, with their labels)
// that `model`'s reconstructions lack, for A x E label pairs at `fps`
// frames per second, on the features `shaken` marks (D flags;
// detail_features). A pair with fewer than two windows takes the fit of
// all windows together. Frames within an eighth of a window of its ends,
// where the low-pass runs out and the decoder settles, are left out.
// Throws saae::Error on windows of another size than the model's.
DetailNoise fit_detail_noise(const SaaeModel& model, const WindowSet& windows, int A, int E,
                             float fps, const std::vector<bool>& shaken);

// The features that get detail (D flags) for a skeleton whose features
// follow make_feature_layout (core/data/features.h) with the trajectory
// joint `trajectory_joint`: the rotations of every joint but the trajectory
// joint and those above it. Those carry the whole body, and a shake of
// them that no step causes moves the body against its planted feet
// (measured: on the demo the trajectory's shake was half of the jerk the
// detail added; on dataset-2 the Hips' a quarter). Every feature for a
// layout that is not the skeleton's.
std::vector<bool> detail_features(const Skeleton& skeleton, int trajectory_joint, int D);

// Whether every coefficient is finite and each feature's process is
// stationary (its noise does not grow without bound), as a model file must
// hold.
bool detail_noise_valid(const DetailNoise& detail);

// Adds the pair's detail to x (frames, D row-major, normalised), drawn from
// `seed`; with emotion_b >= 0 the two emotions' detail is mixed by `mix`
// (its variance moves linearly from the first's to the second's). Each
// process runs in before the first frame (kDetailBurnIn), so the first
// frames shake as much as the rest.
void add_detail_noise(const DetailNoise& detail, int activity, int emotion, int emotion_b, float mix,
                      float* x, int frames, std::uint64_t seed);

}  // namespace saae
