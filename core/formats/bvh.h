// core/formats/bvh.h: BVH import and export.
//
// The importer reads the dialects real exporters write (any channel count and
// order per joint, position channels below the root, CRLF or LF, End Site or
// not) from a whole-file buffer with std::from_chars, and refuses a malformed
// file with "file:line:col: message" without returning anything partial.
// The exporter writes the conventional layout every reader agrees on.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/motion/motion.h"

namespace saae {

struct BvhReadOptions {
  // Strict (default): fewer frame lines than `Frames:` declares is an error.
  // Lenient: keep the complete frames that are there, with a warning.
  bool lenient = false;
};

struct BvhReadResult {
  Motion motion;
  std::vector<std::string> warnings;  // e.g. "file:140:1: 3 frame lines beyond Frames: 120 ignored"
};

// Parse BVH text; `name` is used in messages (usually the path).
BvhReadResult parse_bvh(std::string_view text, const std::string& name,
                        const BvhReadOptions& options = {});
// Read and parse a file. Throws saae::Error on any failure.
BvhReadResult load_bvh(const std::string& path, const BvhReadOptions& options = {});

struct BvhWriteResult {
  std::string text;
  std::vector<std::string> warnings;  // e.g. a non-root translation that varies over frames
};

struct BvhWriteOptions {
  // Off (default): the conventional layout, where a non-root translation
  // that varies over frames is flattened to its first frame's value (with a
  // warning). On: such joints keep Xposition Yposition Zposition channels,
  // which is lossless (e.g. the Bandai-Namco hips) but read differently by
  // readers that add position channels to OFFSET (three.js).
  bool keep_varying_positions = false;
};

// The conventional layout: position channels on the root only, three rotation
// channels elsewhere in each joint's own order, constant per-joint
// translations folded into OFFSET. One common case of a moving non-root joint
// is exported exactly: a static chain from the root (constant rotations and
// translations, one child each) above a joint that moves, such as Bandai
// Namco's still `joint_Root` above its moving `Hips`. The joint's motion is
// then carried by the root's position channels (composed through the chain's
// constant rotations), the root is placed under the joint on the first frame
// (at the root's own height: the ground of such sources) and the joint's
// OFFSET is what is left of its first frame's translation, so the joint and
// everything below it keep their world positions and the static chain
// travels with them, the root on the ground below the hips on every frame. Any other varying non-root translation is
// flattened to its first frame with a warning.
BvhWriteResult write_bvh(const Motion& motion, const BvhWriteOptions& options = {});
// write_bvh to a file, atomically. Returns the warnings.
std::vector<std::string> save_bvh(const std::string& path, const Motion& motion,
                                  const BvhWriteOptions& options = {});

}  // namespace saae
