#include "core/data/dataset_id.h"

#include <cstdint>
#include <cstdio>

namespace saae {

std::string dataset_fingerprint(const Dataset& dataset) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const std::string& s) {
    for (unsigned char ch : s) {
      h ^= ch;
      h *= 1099511628211ull;
    }
    h ^= 0xff;  // separator, so that ("ab","c") and ("a","bc") differ
    h *= 1099511628211ull;
  };
  for (const Clip& c : dataset.clips) {
    mix(c.name);
    mix(std::to_string(c.frames));
    mix(dataset.activities.at(c.activity));
    mix(dataset.emotions.at(c.emotion));
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace saae
