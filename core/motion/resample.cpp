#include "core/motion/resample.h"

#include <cmath>
#include <string>

#include "core/base/error.h"

namespace saae {

Motion resample(const Motion& motion, float fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw Error("resample: the frame rate must be a positive number, got " + std::to_string(fps));
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = 1.0f / fps;
  const int J = motion.joint_count();
  if (motion.frames == 0) return out;
  // Computed in double so that a clip of many frames lands on whole frames
  // (30 -> 60 fps gives exactly twice the frames).
  const double duration = static_cast<double>(motion.frames) * motion.frame_time;
  const long long n = std::llround(duration * fps);
  if (n < 1 || n > 100'000'000) throw Error("resample: " + std::to_string(n) + " frames is out of range");
  out.frames = static_cast<int>(n);
  out.rotations.resize(static_cast<size_t>(n) * J);
  out.translations.resize(static_cast<size_t>(n) * J);
  const double step = 1.0 / (static_cast<double>(fps) * motion.frame_time);  // source frames per output frame
  for (int k = 0; k < out.frames; ++k) {
    const double s = k * step;
    int a = static_cast<int>(std::floor(s));
    double w = s - a;
    // Snap to a source frame when the sample lies on it up to rounding, so
    // resampling to a multiple of the frame rate and back returns the
    // original frames exactly.
    if (w < 1e-6) w = 0;
    if (w > 1 - 1e-6) {
      ++a;
      w = 0;
    }
    if (a >= motion.frames - 1) {
      a = motion.frames - 1;
      w = 0;
    }
    const int b = w > 0 ? a + 1 : a;
    const float wf = static_cast<float>(w);
    for (int j = 0; j < J; ++j) {
      out.rotation(k, j) = w > 0 ? motion.rotation(a, j).slerp(wf, motion.rotation(b, j)).normalized()
                                 : motion.rotation(a, j);
      out.translation(k, j) = (1 - wf) * motion.translation(a, j) + wf * motion.translation(b, j);
    }
  }
  return out;
}

}  // namespace saae
