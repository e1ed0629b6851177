// tests/render/gif_decoder.h: a small, independent GIF reader for the tests
// of render/gif.h: the screen size, the global palette, and every frame's
// delay and decoded palette indices (LZW decoded as the GIF specification
// describes it, written apart from the encoder so it cannot share its bugs).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace saae::test {

struct GifFrame {
  int delay_cs = 0;
  int x = 0, y = 0, w = 0, h = 0;
  std::vector<std::uint8_t> indices;
};

struct DecodedGif {
  int width = 0, height = 0;
  std::vector<std::uint8_t> palette;  // RGB triples
  bool loops = false;                 // NETSCAPE2.0 present
  std::vector<GifFrame> frames;
};

inline std::vector<std::uint8_t> lzw_decode(const std::string& data, int min_code,
                                            std::size_t expect) {
  const int clear = 1 << min_code, end = clear + 1;
  std::vector<std::vector<std::uint8_t>> table;
  auto reset = [&] {
    table.assign(static_cast<std::size_t>(clear + 2), {});
    for (int i = 0; i < clear; ++i)
      table[static_cast<std::size_t>(i)] = {static_cast<std::uint8_t>(i)};
  };
  reset();
  int width = min_code + 1;
  std::size_t bitpos = 0;
  auto read = [&]() {
    int code = 0;
    for (int b = 0; b < width; ++b, ++bitpos) {
      if (bitpos / 8 >= data.size()) throw std::runtime_error("LZW data ends early");
      if (static_cast<unsigned char>(data[bitpos / 8]) & (1u << (bitpos % 8))) code |= 1 << b;
    }
    return code;
  };
  std::vector<std::uint8_t> out;
  int prev = -1;
  for (;;) {
    const int code = read();
    if (code == clear) {
      reset();
      width = min_code + 1;
      prev = -1;
      continue;
    }
    if (code == end) break;
    std::vector<std::uint8_t> entry;
    if (code < static_cast<int>(table.size())) {
      entry = table[static_cast<std::size_t>(code)];
      if (prev >= 0 && table.size() < 4096) {
        std::vector<std::uint8_t> add = table[static_cast<std::size_t>(prev)];
        add.push_back(entry[0]);
        table.push_back(std::move(add));
      }
    } else if (code == static_cast<int>(table.size()) && prev >= 0) {
      entry = table[static_cast<std::size_t>(prev)];
      entry.push_back(entry[0]);
      table.push_back(entry);
    } else {
      throw std::runtime_error("LZW code " + std::to_string(code) + " out of the table");
    }
    out.insert(out.end(), entry.begin(), entry.end());
    prev = code;
    if (static_cast<int>(table.size()) == (1 << width) && width < 12) ++width;
  }
  if (out.size() != expect)
    throw std::runtime_error("LZW gave " + std::to_string(out.size()) + " pixels");
  return out;
}

inline DecodedGif decode_gif(const std::string& s) {
  DecodedGif g;
  std::size_t p = 0;
  auto need = [&](std::size_t n) {
    if (p + n > s.size()) throw std::runtime_error("GIF ends early at byte " + std::to_string(p));
  };
  auto u8 = [&]() {
    need(1);
    return static_cast<int>(static_cast<unsigned char>(s[p++]));
  };
  auto u16 = [&]() {
    const int lo = u8();
    return lo | (u8() << 8);
  };
  auto blocks = [&]() {
    std::string data;
    for (int n = u8(); n != 0; n = u8()) {
      need(static_cast<std::size_t>(n));
      data.append(s, p, static_cast<std::size_t>(n));
      p += static_cast<std::size_t>(n);
    }
    return data;
  };
  need(6);
  if (s.compare(0, 6, "GIF89a") != 0) throw std::runtime_error("not a GIF89a");
  p = 6;
  g.width = u16();
  g.height = u16();
  const int flags = u8();
  u8();
  u8();
  if (flags & 0x80) {
    const std::size_t n = std::size_t{3} << ((flags & 7) + 1);
    need(n);
    g.palette.assign(s.begin() + static_cast<long>(p), s.begin() + static_cast<long>(p + n));
    p += n;
  }
  int delay = 0;
  for (;;) {
    const int b = u8();
    if (b == 0x3B) break;
    if (b == 0x21) {
      const int label = u8();
      const std::string data = blocks();
      if (label == 0xF9 && data.size() >= 4)
        delay = static_cast<unsigned char>(data[1]) | (static_cast<unsigned char>(data[2]) << 8);
      if (label == 0xFF && data.rfind("NETSCAPE2.0", 0) == 0) g.loops = true;
      continue;
    }
    if (b != 0x2C) throw std::runtime_error("unexpected block " + std::to_string(b));
    GifFrame f;
    f.delay_cs = delay;
    f.x = u16();
    f.y = u16();
    f.w = u16();
    f.h = u16();
    if (u8() & 0x80) throw std::runtime_error("local colour tables are not expected");
    const int min_code = u8();
    f.indices = lzw_decode(blocks(), min_code, static_cast<std::size_t>(f.w) * f.h);
    g.frames.push_back(std::move(f));
  }
  return g;
}

}  // namespace saae::test
