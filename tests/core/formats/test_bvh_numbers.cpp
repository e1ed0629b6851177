// The BVH reader's numbers: every value of a frame must be the float that
// std::from_chars gives for its text (correctly rounded), whichever of the
// reader's paths parses it (its in-place fast path or fast_float).
#include <catch2/catch.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/formats/bvh.h"

namespace {

// Decimal texts of every form a writer produces: fixed with 0-9 decimals,
// %g and %e of 1-9 digits, long digit strings, values halfway between two
// floats (where rounding a double to float twice would be wrong), tiny and
// huge exponents, signs, and leading zeros.
std::vector<std::string> number_texts(std::size_t n) {
  std::mt19937_64 rng(11);
  std::vector<std::string> out;
  char buf[96];
  while (out.size() < n) {
    const double mag =
        std::ldexp(static_cast<double>(rng() % 100000000) / 1e8, static_cast<int>(rng() % 90) - 45);
    const double v = (rng() & 1) ? mag : -mag;
    const float f = static_cast<float>(v);
    switch (rng() % 7) {
      case 0:
        std::snprintf(buf, sizeof buf, "%.*f", static_cast<int>(rng() % 10), v);
        break;
      case 1:
        std::snprintf(buf, sizeof buf, "%.*g", static_cast<int>(1 + rng() % 9), v);
        break;
      case 2:
        std::snprintf(buf, sizeof buf, "%.*e", static_cast<int>(rng() % 9), v);
        break;
      case 3:
        std::snprintf(buf, sizeof buf, "%.17g",
                      0.5 * (double(f) + double(std::nextafter(f, 2 * f))));
        break;
      case 4:
        std::snprintf(buf, sizeof buf, "%.20f", v);
        break;
      case 5:
        std::snprintf(buf, sizeof buf, "%+.3f", v);
        break;
      default:
        std::snprintf(buf, sizeof buf, "00%.*f", static_cast<int>(rng() % 6), mag);
        break;
    }
    out.emplace_back(buf);
  }
  return out;
}

}  // namespace

TEST_CASE("BVH frame values are the correctly rounded floats of their text", "[bvh]") {
  const std::vector<std::string> texts = number_texts(30000);
  std::string file =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition "
      "Zposition\n}\nMOTION\n"
      "Frames: 10000\nFrame Time: 0.0333333\n";
  for (std::size_t i = 0; i < texts.size(); i += 3)
    file += texts[i] + " " + texts[i + 1] + "\t" + texts[i + 2] + "\n";
  const saae::Motion m = saae::parse_bvh(file, "numbers.bvh").motion;
  REQUIRE(m.frames == 10000);
  int wrong = 0;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const std::string& t = texts[i];
    const char* b = t.data() + (t[0] == '+' ? 1 : 0);
    float want = 0;
    REQUIRE(std::from_chars(b, t.data() + t.size(), want).ec == std::errc());
    const float got = m.translations[i / 3 * m.joint_count()][static_cast<int>(i % 3)];
    if (std::memcmp(&want, &got, sizeof want) != 0) {
      if (++wrong <= 5) FAIL_CHECK(t << " read as " << got << ", correctly rounded " << want);
    }
  }
  CHECK(wrong == 0);
}
