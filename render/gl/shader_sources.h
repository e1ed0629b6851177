// render/gl/shader_sources.h: the GLSL files of shaders/, embedded into the
// binary at build time (cmake/SaaeEmbedShaders.cmake writes the table), so
// the renderer reads no files at run time and cannot find a stale copy.
#pragma once

#include <span>
#include <string_view>

namespace saae {

struct EmbeddedShader {
  std::string_view name;  // file name in shaders/, e.g. "capsule.vert.glsl"
  std::string_view text;  // its contents, without the #version line
};

// Every embedded shader, sorted by name.
std::span<const EmbeddedShader> embedded_shaders();

// The text of one embedded shader; throws saae::Error naming it if absent.
std::string_view shader_source(std::string_view name);

}  // namespace saae
