// core/formats/gltf_buffer.h: appending arrays to a glTF model's first
// buffer, each in a bufferView of its own with an accessor, as the motion
// exporter (core/formats/gltf_export.cpp) and the character exporter
// (core/character/character_export.cpp) both write them.
//
// Include only from core's own .cpp files: it brings in tinygltf.
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

#include "core/formats/tinygltf_config.h"

namespace saae {

// Appends typed arrays to the one buffer of the model, each in its own
// bufferView aligned to 4 bytes (what every accessor type here needs).
struct BufferWriter {
  tinygltf::Model& model;

  int view(const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& buf = model.buffers[0].data;
    buf.resize((buf.size() + 3) & ~size_t{3}, 0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = buf.size();
    bv.byteLength = bytes;
    bv.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model.bufferViews.push_back(bv);
    return static_cast<int>(model.bufferViews.size()) - 1;
  }

  int accessor(int view_index, int component_type, int type, size_t count,
               std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view_index;
    a.byteOffset = 0;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }

  // Floats with `components` per element; min/max are written when asked, as
  // the spec requires for POSITION and animation inputs.
  int floats(const std::vector<float>& v, int type, int components, bool bounds, int target = 0) {
    const size_t count = v.size() / components;
    std::vector<double> lo, hi;
    if (bounds) {
      lo.assign(components, std::numeric_limits<double>::max());
      hi.assign(components, std::numeric_limits<double>::lowest());
      for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < components; ++c) {
          lo[c] = std::min(lo[c], static_cast<double>(v[i * components + c]));
          hi[c] = std::max(hi[c], static_cast<double>(v[i * components + c]));
        }
    }
    const int bv = view(v.data(), v.size() * sizeof(float), target);
    return accessor(bv, TINYGLTF_COMPONENT_TYPE_FLOAT, type, count, std::move(lo), std::move(hi));
  }
};

}  // namespace saae
