// fuzz/fuzz_labels_csv.cpp: libFuzzer target for the labels.csv reader
// (parse_labels_csv in core/data/dataset.h). Any input must parse or throw
// saae::Error, and a parsed row always has its three fields filled.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/data/dataset.h"
#include "core/base/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    for (const saae::LabelsCsvRow& row : saae::parse_labels_csv(text, "fuzz/labels.csv"))
      if (row.file.empty() || row.activity.empty() || row.emotion.empty() || row.line < 2) std::abort();
  } catch (const saae::Error&) {
  }
  return 0;
}
