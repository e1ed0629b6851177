// render/gl/gl_api.h: the OpenGL 3.3 core functions the renderer calls, as a
// table of function pointers filled from the context's get-proc-address.
//
// Why not GLEW or glad: OSMesa and GLX hand out different function pointers
// for the same names, and a loader with process-wide pointers would mix them.
// A table owned by each context is loaded from that context's own
// OSMesaGetProcAddress or glfwGetProcAddress and can never point elsewhere.
// Only GLAD-style types and enums come from <GL/glcorearb.h>.
#pragma once

#include <GL/glcorearb.h>

namespace saae {

// X(type-suffix, Name): the PFNGL<SUFFIX>PROC typedef and the gl<Name> entry.
#define SAAE_GL_FUNCTIONS(X)                                    \
  X(ACTIVETEXTURE, ActiveTexture)                               \
  X(ATTACHSHADER, AttachShader)                                 \
  X(BINDBUFFER, BindBuffer)                                     \
  X(BINDFRAMEBUFFER, BindFramebuffer)                           \
  X(BINDRENDERBUFFER, BindRenderbuffer)                         \
  X(BINDTEXTURE, BindTexture)                                   \
  X(BINDVERTEXARRAY, BindVertexArray)                           \
  X(BLENDEQUATION, BlendEquation)                               \
  X(BLENDFUNC, BlendFunc)                                       \
  X(BLENDFUNCSEPARATE, BlendFuncSeparate)                       \
  X(BLITFRAMEBUFFER, BlitFramebuffer)                           \
  X(BUFFERDATA, BufferData)                                     \
  X(CHECKFRAMEBUFFERSTATUS, CheckFramebufferStatus)             \
  X(CLEAR, Clear)                                               \
  X(CLEARCOLOR, ClearColor)                                     \
  X(CLEARDEPTH, ClearDepth)                                     \
  X(COLORMASK, ColorMask)                                       \
  X(COMPILESHADER, CompileShader)                               \
  X(CREATEPROGRAM, CreateProgram)                               \
  X(CREATESHADER, CreateShader)                                 \
  X(CULLFACE, CullFace)                                         \
  X(DELETEBUFFERS, DeleteBuffers)                               \
  X(DELETEFRAMEBUFFERS, DeleteFramebuffers)                     \
  X(DELETEPROGRAM, DeleteProgram)                               \
  X(DELETERENDERBUFFERS, DeleteRenderbuffers)                   \
  X(DELETESHADER, DeleteShader)                                 \
  X(DELETETEXTURES, DeleteTextures)                             \
  X(DELETEVERTEXARRAYS, DeleteVertexArrays)                     \
  X(DEPTHFUNC, DepthFunc)                                       \
  X(DEPTHMASK, DepthMask)                                       \
  X(DEPTHRANGE, DepthRange)                                     \
  X(DISABLE, Disable)                                           \
  X(DRAWARRAYS, DrawArrays)                                     \
  X(DRAWARRAYSINSTANCED, DrawArraysInstanced)                   \
  X(DRAWBUFFER, DrawBuffer)                                     \
  X(DRAWELEMENTS, DrawElements)                                 \
  X(DRAWELEMENTSINSTANCED, DrawElementsInstanced)               \
  X(ENABLE, Enable)                                             \
  X(ENABLEVERTEXATTRIBARRAY, EnableVertexAttribArray)           \
  X(FINISH, Finish)                                             \
  X(FRAMEBUFFERRENDERBUFFER, FramebufferRenderbuffer)           \
  X(FRAMEBUFFERTEXTURE2D, FramebufferTexture2D)                 \
  X(GENBUFFERS, GenBuffers)                                     \
  X(GENERATEMIPMAP, GenerateMipmap)                             \
  X(GENFRAMEBUFFERS, GenFramebuffers)                           \
  X(GENRENDERBUFFERS, GenRenderbuffers)                         \
  X(GENTEXTURES, GenTextures)                                   \
  X(GENVERTEXARRAYS, GenVertexArrays)                           \
  X(GETERROR, GetError)                                         \
  X(GETINTEGERV, GetIntegerv)                                   \
  X(GETPROGRAMINFOLOG, GetProgramInfoLog)                       \
  X(GETPROGRAMIV, GetProgramiv)                                 \
  X(GETSHADERINFOLOG, GetShaderInfoLog)                         \
  X(GETSHADERIV, GetShaderiv)                                   \
  X(GETSTRING, GetString)                                       \
  X(GETUNIFORMLOCATION, GetUniformLocation)                     \
  X(LINKPROGRAM, LinkProgram)                                   \
  X(PIXELSTOREI, PixelStorei)                                   \
  X(POLYGONOFFSET, PolygonOffset)                               \
  X(READBUFFER, ReadBuffer)                                     \
  X(READPIXELS, ReadPixels)                                     \
  X(RENDERBUFFERSTORAGEMULTISAMPLE, RenderbufferStorageMultisample) \
  X(SCISSOR, Scissor)                                           \
  X(SHADERSOURCE, ShaderSource)                                 \
  X(TEXIMAGE2D, TexImage2D)                                     \
  X(TEXPARAMETERFV, TexParameterfv)                             \
  X(TEXPARAMETERI, TexParameteri)                               \
  X(TEXSUBIMAGE2D, TexSubImage2D)                               \
  X(UNIFORM1F, Uniform1f)                                       \
  X(UNIFORM1I, Uniform1i)                                       \
  X(UNIFORM2F, Uniform2f)                                       \
  X(UNIFORM3F, Uniform3f)                                       \
  X(UNIFORM3FV, Uniform3fv)                                     \
  X(UNIFORM4FV, Uniform4fv)                                     \
  X(UNIFORMMATRIX4FV, UniformMatrix4fv)                         \
  X(USEPROGRAM, UseProgram)                                     \
  X(VERTEXATTRIBDIVISOR, VertexAttribDivisor)                   \
  X(VERTEXATTRIBPOINTER, VertexAttribPointer)                   \
  X(VIEWPORT, Viewport)

struct GlApi {
#define SAAE_GL_MEMBER(suffix, name) PFNGL##suffix##PROC name = nullptr;
  SAAE_GL_FUNCTIONS(SAAE_GL_MEMBER)
#undef SAAE_GL_MEMBER
};

// A context's get-proc-address, adapted to one signature.
using GlProcLoader = void (*(*)(const char* name, void* user))();

// Fills every entry through `load`; throws saae::Error naming the first
// function the driver does not provide (with the backend's name).
GlApi load_gl_api(GlProcLoader load, void* user, const char* backend);

// Throws saae::Error "what: GL error 0x0502" if glGetError reports one.
void check_gl(const GlApi& gl, const char* what);

}  // namespace saae
