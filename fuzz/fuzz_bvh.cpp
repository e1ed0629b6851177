// fuzz/fuzz_bvh.cpp: libFuzzer target for the BVH reader (core/formats/bvh.h).
//
// Any input must either parse or throw saae::Error; anything else (a crash,
// a sanitizer report, another exception) is a bug. A file that parses must
// also survive the writer, and what the writer produces must parse again with
// the same joints and frames, since `saae convert` does exactly that.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/formats/bvh.h"
#include "core/base/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (bool lenient : {false, true}) {
    saae::BvhReadOptions options;
    options.lenient = lenient;
    saae::BvhReadResult r;
    try {
      r = saae::parse_bvh(text, "fuzz.bvh", options);
    } catch (const saae::Error&) {
      continue;
    }
    saae::BvhWriteResult w;
    try {
      w = saae::write_bvh(r.motion);
    } catch (const saae::Error&) {
      continue;  // e.g. a joint name BVH cannot hold is refused on export
    }
    const saae::BvhReadResult again = saae::parse_bvh(w.text, "fuzz-written.bvh");
    if (again.motion.frames != r.motion.frames ||
        again.motion.joint_count() != r.motion.joint_count())
      std::abort();
  }
  return 0;
}
