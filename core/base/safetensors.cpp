#include "core/base/safetensors.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "core/base/atomic_file.h"
#include "core/base/error.h"

namespace saae {

// The byte layout is little-endian; this code copies floats as they lie in
// memory, which is only right on a little-endian machine (every target the
// studio supports). A big-endian port would byte-swap here.
static_assert(std::endian::native == std::endian::little, "safetensors I/O assumes little-endian");

namespace {

// The Hugging Face reader refuses headers above 100 MB; a larger length is
// damage, not a model, and must not make us allocate.
constexpr std::uint64_t kMaxHeaderBytes = 100u * 1024u * 1024u;

std::string hex16(std::uint64_t v) {
  char buf[17];
  for (int i = 15; i >= 0; --i) {
    buf[i] = "0123456789abcdef"[v & 15u];
    v >>= 4;
  }
  buf[16] = '\0';
  return buf;
}


bool is_known_dtype(const std::string& d) {
  static constexpr std::string_view known[] = {"BOOL", "U8",  "I8",  "F8_E5M2", "F8_E4M3",
                                               "I16",  "U16", "F16", "BF16",    "I32",
                                               "U32",  "F32", "F64", "I64",     "U64"};
  return std::find(std::begin(known), std::end(known), d) != std::end(known);
}

struct Entry {
  std::string name;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;
};

// The checksum covers everything a reader takes from the file: a canonical
// text of each tensor's name, dtype, shape and offsets and of each metadata
// entry (in name order, the checksum itself left out), then the data bytes.
// A flipped bit in the header that still parses as JSON therefore changes the
// checksum as surely as one in the tensor data.
std::string checksum_text(const std::vector<Entry>& entries,
                          const std::map<std::string, std::string>& metadata,
                          std::string_view body) {
  std::vector<SafetensorsEntry> header;
  header.reserve(entries.size());
  for (const Entry& e : entries) header.push_back({e.name, "F32", e.shape, e.begin, e.end});
  return "fnv1a64:" + hex16(fnv1a64(body, fnv1a64(safetensors_checksum_header(std::move(header), metadata))));
}

}  // namespace

std::string safetensors_checksum_header(std::vector<SafetensorsEntry> entries,
                                        const std::map<std::string, std::string>& metadata) {
  std::sort(entries.begin(), entries.end(),
            [](const SafetensorsEntry& x, const SafetensorsEntry& y) { return x.name < y.name; });
  std::string canon;
  for (const SafetensorsEntry& e : entries) {
    canon += e.name;
    canon += '\0';
    canon += e.dtype;
    for (auto d : e.shape) canon += "," + std::to_string(d);
    canon += ";" + std::to_string(e.begin) + "," + std::to_string(e.end) + "\n";
  }
  for (const auto& [k, v] : metadata) {
    if (k == kSafetensorsChecksumKey) continue;
    canon += k;
    canon += '\0';
    canon += v;
    canon += '\n';
  }
  return canon + "--\n";
}

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string safetensors_to_bytes(const SafetensorsData& data) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  std::string body;
  std::vector<Entry> entries;
  std::size_t total = 0;
  for (const auto& [name, t] : data.tensors) total += t.data.size() * sizeof(float);
  body.reserve(total);
  for (const auto& [name, t] : data.tensors) {
    if (name == "__metadata__") throw Error("safetensors: a tensor cannot be named __metadata__");
    std::int64_t n = 1;
    for (auto d : t.shape) {
      if (d < 0) throw Error("safetensors: tensor " + name + " has a negative dimension");
      n *= d;
    }
    if (static_cast<std::size_t>(n) != t.data.size())
      throw Error("safetensors: tensor " + name + " has " + std::to_string(t.data.size()) +
                  " values but its shape holds " + std::to_string(n));
    const std::size_t begin = body.size();
    body.append(reinterpret_cast<const char*>(t.data.data()), t.data.size() * sizeof(float));
    entries.push_back({name, t.shape, begin, body.size()});
    header[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {begin, body.size()}}};
  }
  nlohmann::ordered_json meta = nlohmann::ordered_json::object();
  for (const auto& [k, v] : data.metadata)
    if (k != kSafetensorsChecksumKey) meta[k] = v;
  meta[kSafetensorsChecksumKey] = checksum_text(entries, data.metadata, body);
  // The Hugging Face writer puts __metadata__ first; readers accept any order.
  nlohmann::ordered_json full = nlohmann::ordered_json::object();
  full["__metadata__"] = meta;
  for (auto& [k, v] : header.items()) full[k] = v;
  std::string text = full.dump();
  // Pad with spaces so that the tensor data starts 8-byte aligned.
  while ((8 + text.size()) % 8 != 0) text.push_back(' ');

  std::string out;
  out.reserve(8 + text.size() + body.size());
  const std::uint64_t n = text.size();
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xffu));
  out += text;
  out += body;
  return out;
}

void save_safetensors(const std::string& path, const SafetensorsData& data) {
  write_file_atomic(path, safetensors_to_bytes(data));
}

SafetensorsData parse_safetensors(std::string_view bytes, const std::string& name,
                                  bool require_checksum) {
  auto fail = [&](const std::string& what) -> Error {
    return Error(name + ": not a valid safetensors file: " + what);
  };
  if (bytes.size() < 8)
    throw fail("the file is " + std::to_string(bytes.size()) +
               " bytes long, shorter than the 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8)
    throw fail("the header length " + std::to_string(n) + " exceeds the file size (" +
               std::to_string(bytes.size()) + " bytes); the file is truncated or not safetensors");
  if (n > kMaxHeaderBytes) throw fail("the header length " + std::to_string(n) + " is absurd");
  if (n < 2) throw fail("the header is empty");
  const std::string_view header_text = bytes.substr(8, n);
  if (header_text[0] != '{') throw fail("the header does not start with a JSON object");
  // Only spaces may pad the JSON (the JSON parser would stop quietly at a NUL).
  const std::size_t last = header_text.find_last_not_of(' ');
  if (header_text[last] != '}' || header_text.find('\0') != std::string_view::npos)
    throw fail("the header has bytes after its JSON object");

  // nlohmann keeps the last of duplicate keys silently; a callback sees each
  // top-level key as it is parsed so that a duplicate tensor name is refused.
  std::set<std::string> seen;
  std::string duplicate;
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(
        header_text.begin(), header_text.end(),
        [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
          if (depth == 1 && event == nlohmann::json::parse_event_t::key && parsed.is_string()) {
            if (!seen.insert(parsed.get<std::string>()).second && duplicate.empty())
              duplicate = parsed.get<std::string>();
          }
          return true;
        });
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("the header is not valid JSON (") + e.what() + ")");
  }
  if (!duplicate.empty()) throw fail("the name '" + duplicate + "' appears twice in the header");
  if (!header.is_object()) throw fail("the header is not a JSON object");

  const std::string_view body = bytes.substr(8 + n);
  SafetensorsData out;
  std::vector<Entry> entries;
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& key = it.key();
    const nlohmann::json& v = it.value();
    if (key == "__metadata__") {
      if (!v.is_object()) throw fail("__metadata__ is not an object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string())
          throw fail("__metadata__ value '" + m.key() + "' is not a string");
        out.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor '" + key + "'";
    if (!v.is_object()) throw fail(where + " is not described by an object");
    if (!v.contains("dtype")) throw fail(where + " has no dtype");
    if (!v["dtype"].is_string()) throw fail(where + ": dtype is not a string");
    const std::string dtype = v["dtype"].get<std::string>();
    if (!is_known_dtype(dtype)) throw fail(where + " has an unknown dtype '" + dtype + "'");
    if (dtype != "F32")
      throw fail(where + " has dtype " + dtype + "; only F32 tensors are supported");
    if (!v.contains("shape") || !v["shape"].is_array()) throw fail(where + " has no shape array");
    if (!v.contains("data_offsets") || !v["data_offsets"].is_array() ||
        v["data_offsets"].size() != 2)
      throw fail(where + " has no data_offsets pair");
    Entry e;
    e.name = key;
    // The element count is bounded by the data size before any allocation;
    // the product is checked for overflow as it grows.
    std::uint64_t count = 1;
    bool overflow = false, has_zero = false;
    for (const auto& d : v["shape"]) {
      if (!d.is_number_unsigned()) throw fail(where + ": a shape entry is not a non-negative integer");
      const std::uint64_t dim = d.get<std::uint64_t>();
      if (dim == 0) has_zero = true;
      if (__builtin_mul_overflow(count, dim, &count) || dim > (std::uint64_t{1} << 62))
        overflow = true;
      e.shape.push_back(static_cast<std::int64_t>(dim));
    }
    if (has_zero) count = 0, overflow = false;
    const auto& off = v["data_offsets"];
    if (!off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      throw fail(where + ": data_offsets are not non-negative integers");
    e.begin = off[0].get<std::uint64_t>();
    e.end = off[1].get<std::uint64_t>();
    if (e.begin > e.end) throw fail(where + ": data_offsets begin after they end");
    if (e.end > body.size())
      throw fail(where + ": data_offsets [" + std::to_string(e.begin) + ", " +
                 std::to_string(e.end) + "] run past the end of the data (" +
                 std::to_string(body.size()) + " bytes); the file is truncated");
    if (overflow || count > body.size() / 4 || count * 4 != e.end - e.begin)
      throw fail(where + ": its shape holds " + (overflow ? std::string("too many") : std::to_string(count)) + " floats but its data has " +
                 std::to_string(e.end - e.begin) + " bytes");
    entries.push_back(std::move(e));
  }

  // The tensors must tile the data section exactly: no overlap, no gap, and
  // nothing after the last one.
  std::vector<const Entry*> order;
  for (const auto& e : entries) order.push_back(&e);
  std::sort(order.begin(), order.end(), [](const Entry* a, const Entry* b) {
    return a->begin != b->begin ? a->begin < b->begin : a->end < b->end;
  });
  std::uint64_t pos = 0;
  for (const Entry* e : order) {
    if (e->begin < pos) throw fail("tensor '" + e->name + "' overlaps the tensor before it");
    if (e->begin > pos)
      throw fail("there are " + std::to_string(e->begin - pos) + " unused bytes before tensor '" +
                 e->name + "'");
    pos = e->end;
  }
  if (pos != body.size())
    throw fail("the tensors cover " + std::to_string(pos) + " of the " +
               std::to_string(body.size()) + " data bytes");

  const auto sum = out.metadata.find(kSafetensorsChecksumKey);
  if (sum == out.metadata.end()) {
    if (require_checksum) throw Error(name + ": no checksum in the metadata (" +
                                      std::string(kSafetensorsChecksumKey) + ")");
  } else if (sum->second != checksum_text(entries, out.metadata, body)) {
    throw Error(name + ": checksum mismatch: the file is damaged");
  }

  for (const auto& e : entries) {
    FloatTensor t;
    t.shape = e.shape;
    t.data.resize((e.end - e.begin) / 4);
    if (!t.data.empty()) std::memcpy(t.data.data(), body.data() + e.begin, e.end - e.begin);
    out.tensors.emplace(e.name, std::move(t));
  }
  return out;
}

SafetensorsData load_safetensors(const std::string& path, bool require_checksum) {
  return parse_safetensors(read_file(path), path, require_checksum);
}

}  // namespace saae
