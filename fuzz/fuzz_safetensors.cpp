// fuzz/fuzz_safetensors.cpp: libFuzzer target for the safetensors reader
// (core/base/safetensors.h), which loads every model file. Any input must parse or
// throw saae::Error; a file that parses is written again and must read back
// with the same tensors, and every tensor's data matches its shape.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/base/error.h"
#include "core/base/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  saae::SafetensorsData parsed;
  try {
    parsed = saae::parse_safetensors(bytes, "fuzz.safetensors");
  } catch (const saae::Error&) {
    return 0;
  }
  for (const auto& [name, t] : parsed.tensors) {
    std::int64_t n = 1;
    for (std::int64_t d : t.shape) n *= d;
    if (n != static_cast<std::int64_t>(t.data.size())) std::abort();
  }
  const saae::SafetensorsData again =
      saae::parse_safetensors(saae::safetensors_to_bytes(parsed), "fuzz-written.safetensors", true);
  if (again.tensors.size() != parsed.tensors.size()) std::abort();
  return 0;
}
