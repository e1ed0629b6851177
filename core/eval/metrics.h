// core/eval/metrics.h: the sample-quality numbers of the motion-generation
// literature that need no network: Fréchet distance between feature sets (the
// FID formula), diversity and multimodality (Action2Motion, ACTOR), and the
// plausibility measures foot skating and jerk on joint trajectories.
// The evaluator network that produces the features lives elsewhere
// (core/eval/evaluator.h); these functions take its features as plain matrices.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/motion/foot_contacts.h"  // foot_joints, the feet measured here
#include "core/motion/motion.h"

namespace saae {

// Fréchet distance between Gaussians fitted to the rows of a and b:
// |mu_a - mu_b|^2 + Tr(S_a + S_b - 2 (S_a S_b)^(1/2)), computed in double
// through the symmetric form (S_a^(1/2) S_b S_a^(1/2))^(1/2) for stability.
double frechet_distance(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b);

// Diversity: the mean Euclidean distance between `pairs` random pairs of rows
// (Action2Motion uses 200 pairs).
double diversity(const Eigen::MatrixXf& features, int pairs, std::uint64_t seed);

// Multimodality: for each label, the mean distance between `pairs_per_label`
// random pairs of rows with that label (20 in Action2Motion), averaged over
// the labels that have at least two rows.
double multimodality(const Eigen::MatrixXf& features, const std::vector<int>& labels,
                     int pairs_per_label, std::uint64_t seed);

struct Plausibility {
  double foot_skating = 0;  // mean horizontal foot speed in contact, skeleton units per second
  double contact_fraction = 0;  // fraction of foot-frames judged in contact
  double jerk = 0;          // mean |d^3 p / dt^3| over joints and frames, units per s^3
  // Fraction of frames on which the body floats: no foot comes within the
  // contact height H of the ground in the second around the frame (half a
  // second either side). A jump's flight is shorter than that, so real
  // clips of people on the ground score about 0.
  double hover_fraction = 0;
};

// Foot skating as in Holden et al. / Zhang et al. (mode-adaptive networks): a
// foot is in contact when its height is under H; its skating on a frame is its
// horizontal speed weighted by (2 - 2^(h/H)), clamped to [0, 1]. H defaults to
// 2.5 cm scaled to the skeleton's rest height (170 cm), so it works in any unit.
// The ground is the lowest foot height of the clip.
Plausibility plausibility(const Motion& motion, double contact_height = -1);

// The q-quantile of `values` (nearest rank; 0.5 is the median), 0 when empty.
double quantile(std::vector<double> values, double q);

// How a clip moves, from its joints' local rotations: what an animator sees
// as "it moves", "it pops" and "the loop jumps".
struct MotionStats {
  // Median over frames of the joints' mean angular speed (radians per
  // second): near 0 for a statue.
  double median_angular_speed = 0;
  // Angular acceleration per frame (the joints' mean |v_f - v_{f-1}|, with v
  // the rotation-vector velocity in radians per frame): its 99th percentile
  // over its median. A seam or a pop shows as a high ratio.
  double accel_p99_over_median = 0;
  // The pose gap from the last frame to the first (the joints' mean angle
  // between them, the body's heading left out) over the median
  // frame-to-frame step: about 1 for a clip that loops, large for one that
  // does not.
  double loop_gap_over_step = 0;
};
MotionStats motion_stats(const Motion& motion);

}  // namespace saae
