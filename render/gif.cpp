#include "render/gif.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/base/error.h"

namespace saae {

namespace {

constexpr int kLevelsR = 6, kLevelsG = 7, kLevelsB = 6;

// 4x4 Bayer thresholds, 0..15.
constexpr std::array<int, 16> kBayer = {0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5};

int quantise(int v, int levels, int threshold) {
  // The dither moves the rounding point by up to half a step either way.
  const double step = 255.0 / (levels - 1);
  const double q = v / step + (threshold + 0.5) / 16.0 - 0.5;
  return std::clamp(static_cast<int>(std::lround(q)), 0, levels - 1);
}

void put16(std::string& out, int v) {
  out.push_back(static_cast<char>(v & 0xFF));
  out.push_back(static_cast<char>((v >> 8) & 0xFF));
}

// Bits out, least significant first, as GIF's LZW stream wants them.
struct BitWriter {
  std::string bytes;
  std::uint32_t acc = 0;
  int nbits = 0;
  void put(int code, int width) {
    acc |= static_cast<std::uint32_t>(code) << nbits;
    nbits += width;
    while (nbits >= 8) {
      bytes.push_back(static_cast<char>(acc & 0xFF));
      acc >>= 8;
      nbits -= 8;
    }
  }
  void flush() {
    if (nbits > 0) bytes.push_back(static_cast<char>(acc & 0xFF));
    acc = 0;
    nbits = 0;
  }
};

}  // namespace

std::vector<std::uint8_t> gif_palette() {
  std::vector<std::uint8_t> p(256 * 3, 0);
  for (int r = 0; r < kLevelsR; ++r)
    for (int g = 0; g < kLevelsG; ++g)
      for (int b = 0; b < kLevelsB; ++b) {
        const int i = (r * kLevelsG + g) * kLevelsB + b;
        p[i * 3 + 0] = static_cast<std::uint8_t>(std::lround(r * 255.0 / (kLevelsR - 1)));
        p[i * 3 + 1] = static_cast<std::uint8_t>(std::lround(g * 255.0 / (kLevelsG - 1)));
        p[i * 3 + 2] = static_cast<std::uint8_t>(std::lround(b * 255.0 / (kLevelsB - 1)));
      }
  return p;
}

std::uint8_t gif_palette_index(std::uint8_t r, std::uint8_t g, std::uint8_t b, int x, int y) {
  const int t = kBayer[(y & 3) * 4 + (x & 3)];
  const int qr = quantise(r, kLevelsR, t), qg = quantise(g, kLevelsG, t),
            qb = quantise(b, kLevelsB, t);
  return static_cast<std::uint8_t>((qr * kLevelsG + qg) * kLevelsB + qb);
}

std::string gif_lzw(const std::vector<std::uint8_t>& indices) {
  constexpr int kClear = 256, kEnd = 257, kMaxCodes = 4096;
  // The string table as a hash of (prefix code, next index) -> code, open
  // addressing; cleared with the table, which is cheap at this size.
  constexpr int kSlots = 8192;
  std::vector<std::int32_t> keys(kSlots, -1);
  std::vector<std::int16_t> codes(kSlots, 0);
  BitWriter w;
  int width = 9, next = 258;
  auto reset = [&] {
    std::fill(keys.begin(), keys.end(), -1);
    width = 9;
    next = 258;
  };
  w.put(kClear, width);
  if (indices.empty()) {
    w.put(kEnd, width);
    w.flush();
    return w.bytes;
  }
  int prefix = indices[0];
  for (std::size_t i = 1; i < indices.size(); ++i) {
    const int c = indices[i];
    const std::int32_t key = (prefix << 8) | c;
    std::size_t slot = (static_cast<std::uint32_t>(key) * 2654435761u) >> 19;  // 13 bits
    while (keys[slot] != -1 && keys[slot] != key) slot = (slot + 1) & (kSlots - 1);
    if (keys[slot] == key) {
      prefix = codes[slot];
      continue;
    }
    w.put(prefix, width);
    if (next < kMaxCodes) {
      keys[slot] = key;
      codes[slot] = static_cast<std::int16_t>(next++);
      // The decoder adds its entry one code later than we do, so it widens
      // its codes after reading the next one: widen once `next` passes the
      // current width's range, not when it reaches it.
      if (next > (1 << width) && width < 12) ++width;
    }
    if (next == kMaxCodes) {
      // The table is full: start a new one (the decoder resets on the clear).
      w.put(kClear, width);
      reset();
    }
    prefix = c;
  }
  w.put(prefix, width);
  w.put(kEnd, width);
  w.flush();
  return w.bytes;
}

GifEncoder::GifEncoder(int w, int h, double rate) : width(w), height(h), fps(rate) {
  if (w < 1 || h < 1 || w > 65535 || h > 65535)
    throw Error("GIF: the image size " + std::to_string(w) + "x" + std::to_string(h) +
                " is outside 1..65535");
  if (!(rate > 0)) throw Error("GIF: the frame rate must be positive");
  bytes = "GIF89a";
  put16(bytes, w);
  put16(bytes, h);
  bytes.push_back(
      static_cast<char>(0xF7));  // a global colour table of 256 entries, 8 bits a channel
  bytes.push_back(0);            // background colour index
  bytes.push_back(0);            // square pixels
  const std::vector<std::uint8_t> p = gif_palette();
  bytes.append(reinterpret_cast<const char*>(p.data()), p.size());
  // NETSCAPE2.0: loop forever.
  bytes += std::string(
      "\x21\xFF\x0B"
      "NETSCAPE2.0"
      "\x03\x01\x00\x00\x00",
      19);
}

void GifEncoder::add_frame(const Image& frame) {
  if (frame.width != width || frame.height != height)
    throw Error("GIF: a frame of " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + " in a file of " + std::to_string(width) + "x" +
                std::to_string(height));
  ++frames;
  // The delay that keeps the running sum on the frame rate's clock.
  const long long until = std::llround(frames * 100.0 / fps);
  const int delay = static_cast<int>(std::clamp<long long>(until - centiseconds, 1, 65535));
  centiseconds += delay;
  bytes += std::string("\x21\xF9\x04\x04",
                       4);  // graphic control: keep the frame (disposal 1), no transparency
  put16(bytes, delay);
  bytes.push_back(0);
  bytes.push_back(0);
  bytes.push_back(0x2C);  // image descriptor: the whole screen, no local table
  put16(bytes, 0);
  put16(bytes, 0);
  put16(bytes, width);
  put16(bytes, height);
  bytes.push_back(0);
  std::vector<std::uint8_t> idx(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* px = frame.pixel(x, y);
      idx[static_cast<std::size_t>(y) * width + x] = gif_palette_index(px[0], px[1], px[2], x, y);
    }
  const std::string data = gif_lzw(idx);
  bytes.push_back(8);  // LZW minimum code size
  for (std::size_t i = 0; i < data.size(); i += 255) {
    const std::size_t n = std::min<std::size_t>(255, data.size() - i);
    bytes.push_back(static_cast<char>(n));
    bytes.append(data, i, n);
  }
  bytes.push_back(0);
}

std::string GifEncoder::finish() {
  bytes.push_back(0x3B);
  return std::move(bytes);
}

}  // namespace saae
