// tests/render/golden.h: golden-image comparison for the render tests.
//
// The rendered image is always written to build/test-scratch/golden-NAME/
// NAME.png. It is compared with tests/golden/NAME.png: a pixel differs when
// a channel is off by more than `channel`, and the test fails when more than
// `max_fraction` of the pixels differ (or the sizes differ); a diff image is
// then written beside the output and both paths are in the message. A missing
// golden fails. Only scripts/update-goldens (SAAE_UPDATE_GOLDENS=1) writes
// goldens; the test never does so on its own.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "render/gl/gl_context.h"
#include "render/image.h"
#include "render/renderer.h"
#include "tests/test_paths.h"

namespace saae::test {

struct GoldenTolerance {
  int channel = 12;            // llvmpipe builds differ in rounding by a few levels
  double max_fraction = 0.004;  // of the pixels
};

inline std::filesystem::path golden_path(const std::string& name) {
  return std::filesystem::path(SAAE_SOURCE_DIR) / "tests" / "golden" / (name + ".png");
}

inline bool updating_goldens() {
  const char* env = std::getenv("SAAE_UPDATE_GOLDENS");
  return env && std::string(env) == "1";
}

inline void check_golden(const Image& img, const std::string& name, GoldenTolerance tol = {}) {
  const auto out_dir = scratch_dir("golden-" + name);
  const std::string out = (out_dir / (name + ".png")).string();
  const std::string golden = golden_path(name).string();
  write_png(out, img);
  if (updating_goldens()) {
    write_png(golden, img);
    WARN("updated golden " << golden);
    return;
  }
  if (!std::filesystem::exists(golden))
    FAIL("missing golden " << golden << " (rendered: " << out
                           << "); run scripts/update-goldens to create it, then look at it");
  const Image expected = read_png(golden);
  const ImageDiff d = compare_images(img, expected, tol.channel);
  const long allowed = static_cast<long>(tol.max_fraction * img.width * img.height);
  if (!d.same_size || d.differing_pixels > allowed) {
    const std::string diff = (out_dir / (name + ".diff.png")).string();
    if (d.same_size) write_png(diff, d.diff);
    FAIL("render differs from golden " << golden << ": " << d.differing_pixels
                                       << " pixels differ by more than " << tol.channel
                                       << " (allowed " << allowed << "), largest difference "
                                       << d.max_channel_diff << (d.same_size ? "" : ", sizes differ")
                                       << "\n  rendered: " << out << "\n  diff:     " << diff);
  }
  SUCCEED("matches " << golden << " (" << d.differing_pixels << " pixels over tolerance)");
}

// A headless context and a renderer for one test.
struct Headless {
  explicit Headless(const RendererOptions& options = {})
      : context(make_context("osmesa", 16, 16, false)), renderer(*context, options) {}
  std::unique_ptr<GlContext> context;
  Renderer renderer;
};

// The fraction of pixels whose colour differs between a and b by more than `tol`.
inline long count_changed(const Image& a, const Image& b, int tol) {
  return compare_images(a, b, tol).differing_pixels;
}

}  // namespace saae::test
