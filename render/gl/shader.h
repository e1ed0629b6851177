// render/gl/shader.h: GL programs built from the embedded GLSL files.
//
// Each stage's source is "#version 330 core", the shared constants below,
// shaders/common.glsl and then the file itself (with #line 1, so the driver's
// line numbers are the file's). Compile and link failures throw saae::Error
// naming the shader files and quoting the driver's log.
#pragma once

#include <string>
#include <string_view>

#include "render/gl/gl_api.h"

namespace saae {

// Constants shared by C++ and GLSL.
inline constexpr int kMaxContactSpheres = 12;
inline constexpr float kShadowSoftness = 1.5f;  // PCF tap spacing in shadow-map texels

// The text prepended to every stage.
std::string shader_prelude();

// Compiles one stage from source text; `name` is used in error messages.
GLuint compile_shader(const GlApi& gl, GLenum stage, std::string_view name, std::string_view body);

// Builds a program from two embedded files, e.g. ("capsule.vert.glsl", "capsule.frag.glsl").
GLuint build_program(const GlApi& gl, std::string_view vertex_name, std::string_view fragment_name);

}  // namespace saae
