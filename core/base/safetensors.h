// core/base/safetensors.h: read and write Hugging Face safetensors files (F32).
//
// The format: an 8-byte little-endian header length N, N bytes of JSON
//   {"name": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]}, ...,
//    "__metadata__": {"key": "value", ...}}
// padded with spaces to a multiple of 8, then the raw little-endian tensor
// bytes, offsets counted from the end of the header. PyTorch users load such a
// file with `safetensors.torch.load_file`, or with json + numpy.frombuffer.
//
// The writer adds a checksum to the metadata (key `saae.checksum`: "fnv1a64:"
// and 16 hex digits of FNV-1a 64 over a canonical text of the header, i.e.
// each tensor's name, dtype, shape and offsets and each other metadata entry
// in name order, followed by the whole data section; see
// safetensors_checksum_header) so that a flipped bit anywhere in the file is found;
// the reader verifies it when present and validates everything else it reads
// (sizes, JSON, dtypes, shapes, offsets, duplicates) before it allocates, so a
// damaged or hostile file is refused with a message naming it and never makes
// the reader allocate more than the file's size.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace saae {

struct FloatTensor {
  std::vector<std::int64_t> shape;  // row-major; an empty shape is a scalar
  std::vector<float> data;          // product(shape) values
};

struct SafetensorsData {
  std::map<std::string, FloatTensor> tensors;
  std::map<std::string, std::string> metadata;  // "__metadata__", strings only
};

// The metadata key under which the writer stores the checksum.
inline constexpr const char* kSafetensorsChecksumKey = "saae.checksum";

// A tensor's header entry as the checksum sees it: offsets are counted from
// the start of the data section.
struct SafetensorsEntry {
  std::string name;
  std::string dtype;  // "F32", "I32", "I64", ...
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;
};
// The canonical header text that the checksum hashes before the data bytes:
// each entry's name, dtype, shape and offsets in name order, then each
// metadata entry but the checksum itself. Writers that stream their data
// (core/model/window_export.h) hash this, then the data, to sign their files
// exactly as save_safetensors does.
std::string safetensors_checksum_header(std::vector<SafetensorsEntry> entries,
                                        const std::map<std::string, std::string>& metadata);

// FNV-1a 64 of a byte string (the checksum used above); `h` continues a hash.
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ull);

// Serialise (tensors in name order). Adds the checksum to the metadata; a
// caller's own `saae.checksum` entry is replaced. Throws saae::Error if a
// tensor's shape does not match its data.
std::string safetensors_to_bytes(const SafetensorsData& data);
// safetensors_to_bytes, written with write_file_atomic.
void save_safetensors(const std::string& path, const SafetensorsData& data);

// Parse and validate; `name` (usually the path) is used in messages. Throws
// saae::Error on any defect. Files without a checksum (written by other
// tools) are accepted when `require_checksum` is false.
SafetensorsData parse_safetensors(std::string_view bytes, const std::string& name,
                                  bool require_checksum = false);
SafetensorsData load_safetensors(const std::string& path, bool require_checksum = false);

}  // namespace saae
