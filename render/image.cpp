#include "render/image.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>

#include "core/base/atomic_file.h"
#include "core/base/error.h"

// stb's implementations live in this one translation unit. Reading takes
// PNG (goldens, test images) and JPEG (characters' base colour textures).
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace saae {

namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::string*>(context);
  out->append(static_cast<const char*>(data), static_cast<size_t>(size));
}

}  // namespace

std::string encode_png(const Image& img) {
  std::string out;
  if (img.width <= 0 || img.height <= 0) throw Error("encode_png: empty image");
  if (!stbi_write_png_to_func(append_bytes, &out, img.width, img.height, 4, img.rgba.data(),
                              img.width * 4))
    throw Error("encode_png: stb_image_write failed");
  return out;
}

void write_png(const std::string& path, const Image& img) { write_file_atomic(path, encode_png(img)); }

Image read_png(const std::string& path) {
  const std::string bytes = read_file(path);
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<int>(bytes.size()), &w, &h, &n, 4);
  if (!data) throw Error(path + ": not a readable PNG (" + stbi_failure_reason() + ")");
  Image img(w, h);
  std::copy(data, data + static_cast<size_t>(w) * h * 4, img.rgba.begin());
  stbi_image_free(data);
  return img;
}

Image decode_image(std::string_view bytes, const std::string& name) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<int>(bytes.size()), &w, &h, &n, 4);
  if (!data) throw Error(name + ": not a readable PNG or JPEG image (" + stbi_failure_reason() + ")");
  Image img(w, h);
  std::copy(data, data + static_cast<size_t>(w) * h * 4, img.rgba.begin());
  stbi_image_free(data);
  return img;
}

ImageDiff compare_images(const Image& a, const Image& b, int channel_tolerance) {
  ImageDiff d;
  d.same_size = a.width == b.width && a.height == b.height;
  if (!d.same_size) {
    d.max_channel_diff = 255;
    d.differing_pixels = std::max(static_cast<long>(a.width) * a.height,
                                  static_cast<long>(b.width) * b.height);
    return d;
  }
  d.diff = Image(a.width, a.height);
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const std::uint8_t* pa = a.pixel(x, y);
      const std::uint8_t* pb = b.pixel(x, y);
      int m = 0;
      for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(int(pa[c]) - int(pb[c])));
      d.max_channel_diff = std::max(d.max_channel_diff, m);
      std::uint8_t* out = d.diff.pixel(x, y);
      if (m > channel_tolerance) {
        ++d.differing_pixels;
        out[0] = 255, out[1] = 0, out[2] = 0;
      } else {
        // A dim grey copy of the expected image, so the red stands out in context.
        const int grey = (pb[0] + pb[1] + pb[2]) / 6;
        out[0] = out[1] = out[2] = static_cast<std::uint8_t>(grey);
      }
      out[3] = 255;
    }
  }
  return d;
}

Image tile_images(const std::vector<Image>& tiles, int columns, std::uint32_t background_rgba) {
  if (tiles.empty() || columns <= 0) throw Error("tile_images: no tiles");
  const int tw = tiles[0].width, th = tiles[0].height;
  const int n = static_cast<int>(tiles.size());
  columns = std::min(columns, n);
  const int rows = (n + columns - 1) / columns;
  Image out(tw * columns, th * rows);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 4; ++c)
        out.pixel(x, y)[c] = static_cast<std::uint8_t>(background_rgba >> (24 - 8 * c));
  for (int i = 0; i < n; ++i) {
    const Image& t = tiles[i];
    if (t.width != tw || t.height != th) throw Error("tile_images: tiles differ in size");
    const int ox = (i % columns) * tw, oy = (i / columns) * th;
    for (int y = 0; y < th; ++y)
      std::copy(t.pixel(0, y), t.pixel(0, y) + tw * 4, out.pixel(ox, oy + y));
  }
  return out;
}

namespace {

// 5x7 glyphs, one byte per row, bit 4 = leftmost column.
const std::array<std::uint8_t, 7>& glyph(char ch) {
  struct Entry {
    char c;
    std::array<std::uint8_t, 7> rows;
  };
  static constexpr std::array<Entry, 56> font{{
      {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
      {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
      {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
      {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
      {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
      {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
      {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
      {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
      {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
      {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
      {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
      {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
      {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
      {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
      {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
      {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
      {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
      {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
      {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
      {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
      {'/', {0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10}}, {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
      {'#', {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}}, {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
      {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
      {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
      {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'\'', {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}},
      {'!', {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}}, {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
      {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}}, {'*', {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}},
      {';', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}}, {'?', {0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F}},
  }};
  const char up = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  for (const Entry& e : font)
    if (e.c == up) return e.rows;
  return font.back().rows;
}

void put(Image& img, int x, int y, std::uint32_t rgba) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  std::uint8_t* p = img.pixel(x, y);
  for (int c = 0; c < 4; ++c) p[c] = static_cast<std::uint8_t>(rgba >> (24 - 8 * c));
}

}  // namespace

void draw_caption(Image& img, const std::vector<std::string>& lines, const std::vector<std::uint32_t>& colours) {
  if (lines.empty() || img.width < 16 || img.height < 16) return;
  const int room = img.width - 12;
  // Greedy word wrap of every line into pieces of at most `fit` characters.
  auto wrap = [&](std::size_t fit, std::vector<std::string>& out, std::vector<std::uint32_t>& ink) {
    out.clear();
    ink.clear();
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::uint32_t c = i < colours.size() ? colours[i] : 0xF2F2F2FFu;
      std::string rest = lines[i];
      do {
        std::size_t cut = rest.size();
        if (cut > fit) {
          cut = rest.rfind(' ', fit);
          if (cut == std::string::npos || cut == 0) cut = fit;
        }
        out.push_back(rest.substr(0, cut));
        ink.push_back(c);
        rest = cut < rest.size() ? rest.substr(rest[cut] == ' ' ? cut + 1 : cut) : std::string();
      } while (!rest.empty());
    }
  };
  // Twice the font's size where the image is tall enough and the text wraps
  // into at most three rows more than it has lines; else the plain size, cut.
  std::vector<std::string> rows;
  std::vector<std::uint32_t> ink;
  int scale = 1;
  if (img.height >= 180) {
    wrap(static_cast<std::size_t>(std::max(1, (room + 2) / 12)), rows, ink);
    if (rows.size() <= lines.size() + 2) scale = 2;
  }
  const std::size_t fit = static_cast<std::size_t>(std::max(1, (room + scale) / (6 * scale)));
  if (scale == 1) {
    rows = lines;
    ink.assign(lines.size(), 0xF2F2F2FFu);
    for (std::size_t i = 0; i < lines.size() && i < colours.size(); ++i) ink[i] = colours[i];
    for (std::string& r : rows)
      if (r.size() > fit) r = r.substr(0, fit > 2 ? fit - 2 : fit) + (fit > 2 ? ".." : "");
  }
  const int line_h = 10 * scale;
  const int band = static_cast<int>(rows.size()) * line_h + 4 * scale;
  const int top = std::max(0, img.height - band);
  // The band darkens what is under it, so light text reads on the sky.
  for (int y = top; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] = static_cast<std::uint8_t>(img.pixel(x, y)[c] * 0.35);
  for (std::size_t i = 0; i < rows.size(); ++i)
    draw_label(img, 6, top + 2 * scale + static_cast<int>(i) * line_h + scale, rows[i], scale, ink[i]);
}

int label_width(std::string_view text, int scale) {
  return static_cast<int>(text.size()) * 6 * scale - scale;
}

void draw_label(Image& img, int x, int y, std::string_view text, int scale, std::uint32_t rgba) {
  // Two passes: the outline (every lit pixel grown by one), then the glyphs.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < text.size(); ++i) {
      const auto& rows = glyph(text[i]);
      const int gx = x + static_cast<int>(i) * 6 * scale;
      for (int r = 0; r < 7; ++r)
        for (int c = 0; c < 5; ++c) {
          if (!(rows[r] & (0x10 >> c))) continue;
          for (int sy = 0; sy < scale; ++sy)
            for (int sx = 0; sx < scale; ++sx) {
              const int px = gx + c * scale + sx, py = y + r * scale + sy;
              if (pass == 0) {
                for (int oy = -1; oy <= 1; ++oy)
                  for (int ox = -1; ox <= 1; ++ox) put(img, px + ox, py + oy, 0x202020FFu);
              } else {
                put(img, px, py, rgba);
              }
            }
        }
    }
  }
}

}  // namespace saae
