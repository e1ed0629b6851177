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

}  // namespace saae
