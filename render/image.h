// render/image.h: RGBA8 images in memory (rows top-down), PNG files, the
// comparisons golden-image tests need, and the few 2D operations a contact
// sheet needs (tiling, a small bitmap font for frame numbers). GL-free.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace saae {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // (height, width, 4), first row is the top

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4, 0) {}
  std::uint8_t* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const std::uint8_t* pixel(int x, int y) const {
    return &rgba[(static_cast<size_t>(y) * width + x) * 4];
  }
};

// PNG bytes of an image, and a PNG file written atomically (throws saae::Error).
std::string encode_png(const Image& img);
void write_png(const std::string& path, const Image& img);
// Reads a PNG (any channel count, converted to RGBA8); throws saae::Error naming the path.
Image read_png(const std::string& path);
// Decodes PNG or JPEG bytes (any channel count) to RGBA8, rows top to
// bottom; throws saae::Error naming `name` (the file and image it came from).
Image decode_image(std::string_view bytes, const std::string& name);

struct ImageDiff {
  bool same_size = false;
  int max_channel_diff = 0;    // largest |a - b| over all pixels and channels
  long differing_pixels = 0;   // pixels with some channel differing by more than the tolerance
  Image diff;                  // per-pixel visualisation: red where differing, dimmed copy elsewhere
};
// Compares two images; a pixel "differs" when any channel differs by more than
// `channel_tolerance`.
ImageDiff compare_images(const Image& a, const Image& b, int channel_tolerance);

// Tiles equally sized images into `columns` columns (left to right, top to
// bottom); missing tiles are filled with `background`.
Image tile_images(const std::vector<Image>& tiles, int columns, std::uint32_t background_rgba);

// Draws `text` (digits, letters, space and a few signs) with its top-left at
// (x, y) in a 5x7 pixel font scaled by `scale`, with a one-pixel dark outline
// so it reads on any background. Unknown characters draw as a box.
void draw_label(Image& img, int x, int y, std::string_view text, int scale, std::uint32_t rgba);
// A caption along the bottom of the image, one row of text per line, each
// in its colour (default a light grey), on a darkened band: what a preview
// video or a contact sheet shows, so the picture says what it is. Long lines
// wrap at spaces (doubled font) or, on small images, are cut with "..".
void draw_caption(Image& img, const std::vector<std::string>& lines, const std::vector<std::uint32_t>& colours = {});
// Width in pixels of draw_label's text.
int label_width(std::string_view text, int scale);

}  // namespace saae
