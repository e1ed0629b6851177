// core/motion/resample.h: change a motion's frame rate.
//
// Rotations are interpolated with slerp between the two nearest source
// frames and translations linearly, so a clip can be brought to the frame
// rate a model or an exporter expects. The duration (frames * frame_time) is
// kept: the result has round(duration * fps) frames, sampled at k / fps, and
// times past the last source frame hold that frame.
#pragma once

#include "core/motion/motion.h"

namespace saae {

// Throws saae::Error if fps is not a positive finite number.
Motion resample(const Motion& motion, float fps);

}  // namespace saae
