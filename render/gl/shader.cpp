#include "render/gl/shader.h"

#include <cstdio>
#include <vector>

#include "core/base/error.h"
#include "render/gl/shader_sources.h"

namespace saae {

std::string_view shader_source(std::string_view name) {
  for (const EmbeddedShader& s : embedded_shaders())
    if (s.name == name) return s.text;
  throw Error("shader '" + std::string(name) + "' is not embedded (is it in shaders/?)");
}

std::string shader_prelude() {
  char constants[160];
  std::snprintf(constants, sizeof constants,
                "#define MAX_CONTACTS %d\n#define SHADOW_SOFTNESS %.4f\n", kMaxContactSpheres,
                static_cast<double>(kShadowSoftness));
  return std::string("#version 330 core\n") + constants + "#line 1\n" +
         std::string(shader_source("common.glsl")) + "\n";
}

GLuint compile_shader(const GlApi& gl, GLenum stage, std::string_view name, std::string_view body) {
  const std::string text = shader_prelude() + "#line 1\n" + std::string(body);
  const GLuint s = gl.CreateShader(stage);
  const char* src = text.c_str();
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    gl.GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len > 1 ? len : 1), '\0');
    gl.GetShaderInfoLog(s, static_cast<GLsizei>(log.size()), nullptr, log.data());
    gl.DeleteShader(s);
    // common.glsl and the file both start at line 1; the driver's log says
    // which line, the message says which file was being compiled.
    throw Error("shader " + std::string(name) + " (with common.glsl) failed to compile:\n" +
                std::string(log.data()));
  }
  return s;
}

GLuint build_program(const GlApi& gl, std::string_view vertex_name, std::string_view fragment_name) {
  const GLuint vs = compile_shader(gl, GL_VERTEX_SHADER, vertex_name, shader_source(vertex_name));
  GLuint fs = 0;
  try {
    fs = compile_shader(gl, GL_FRAGMENT_SHADER, fragment_name, shader_source(fragment_name));
  } catch (...) {
    gl.DeleteShader(vs);
    throw;
  }
  const GLuint prog = gl.CreateProgram();
  gl.AttachShader(prog, vs);
  gl.AttachShader(prog, fs);
  gl.LinkProgram(prog);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    gl.GetProgramiv(prog, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len > 1 ? len : 1), '\0');
    gl.GetProgramInfoLog(prog, static_cast<GLsizei>(log.size()), nullptr, log.data());
    gl.DeleteProgram(prog);
    throw Error("shader program " + std::string(vertex_name) + " + " + std::string(fragment_name) +
                " failed to link:\n" + std::string(log.data()));
  }
  return prog;
}

}  // namespace saae
