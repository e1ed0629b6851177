#include "core/motion/motion.h"

namespace saae {

Motion make_rest_motion(const Skeleton& skeleton, int frames, float frame_time) {
  Motion m;
  m.skeleton = skeleton;
  m.frame_time = frame_time;
  m.frames = frames;
  const int J = skeleton.joint_count();
  m.rotations.assign(static_cast<size_t>(frames) * J, Eigen::Quaternionf::Identity());
  m.translations.resize(static_cast<size_t>(frames) * J);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < J; ++j) m.translation(f, j) = skeleton.joints[j].offset;
  return m;
}

Motion motion_frames(const Motion& motion, int first, int count) {
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = motion.frame_time;
  out.frames = count;
  const std::size_t J = static_cast<std::size_t>(motion.joint_count());
  const std::size_t a = static_cast<std::size_t>(first) * J,
                    b = static_cast<std::size_t>(first + count) * J;
  out.rotations.assign(motion.rotations.begin() + a, motion.rotations.begin() + b);
  out.translations.assign(motion.translations.begin() + a, motion.translations.begin() + b);
  return out;
}

}  // namespace saae
