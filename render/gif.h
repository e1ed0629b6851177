// render/gif.h: animated GIF89a files, written with no library, so that a
// preview video needs nothing installed at run time.
//
// Every frame is quantised to one fixed palette (a 6 x 7 x 6 colour cube,
// green finest since the eye is most sensitive to it; four entries unused) with
// a 4x4 ordered dither, so gradients such as the renderer's sky come out as
// a fine pattern instead of bands, and LZW-compressed as GIF specifies
// (variable code width from 9 to 12 bits, a clear code when the table is
// full). The file loops forever (the NETSCAPE2.0 extension). Frame delays are
// in hundredths of a second in GIF; they are rounded so that their running
// sum follows the frame rate asked for (30 fps: 3, 3, 4, 3, 3, 4, ...).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/image.h"

namespace saae {

// The fixed palette: 256 RGB triples.
std::vector<std::uint8_t> gif_palette();

// Palette index of one pixel at (x, y) (the position picks the dither threshold).
std::uint8_t gif_palette_index(std::uint8_t r, std::uint8_t g, std::uint8_t b, int x, int y);

// GIF's LZW of a stream of 8-bit indices, packed in bytes (least significant
// bit first) but not yet cut into sub-blocks. Exposed for tests.
std::string gif_lzw(const std::vector<std::uint8_t>& indices);

// Builds a GIF in memory, one frame at a time (each frame is quantised and
// compressed as it is added, so a long clip never holds all its frames).
struct GifEncoder {
  // Throws saae::Error when the size is outside 1..65535 or fps not positive.
  GifEncoder(int width, int height, double fps);
  // The frame must be width x height (its alpha is ignored).
  void add_frame(const Image& frame);
  // The whole file; the encoder is spent afterwards.
  std::string finish();

  int width = 0, height = 0;
  double fps = 30;
  int frames = 0;
  std::string bytes;
  long long centiseconds = 0;  // the delays written so far
};

}  // namespace saae
