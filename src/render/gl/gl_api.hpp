// The OpenGL entry points of the GL backend, loaded through eglGetProcAddress.
//
// The backend links only libEGL: every GL function it calls is listed once below and fetched
// with eglGetProcAddress, which EGL 1.5 (and EGL_KHR_get_all_proc_addresses) defines for core
// functions too and whose pointers are independent of the context, so one process-wide table
// serves every renderer. Nothing outside src/render/gl includes this header (no EGL or GL
// header ever reaches a public header).
#pragma once

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

namespace handtrack::gl {

// X(member name, function pointer type, GL symbol)
#define HANDTRACK_GL_FUNCTIONS(X)                                                      \
  X(GetString, PFNGLGETSTRINGPROC, glGetString)                                        \
  X(GetIntegerv, PFNGLGETINTEGERVPROC, glGetIntegerv)                                  \
  X(GetError, PFNGLGETERRORPROC, glGetError)                                           \
  X(Enable, PFNGLENABLEPROC, glEnable)                                                 \
  X(Disable, PFNGLDISABLEPROC, glDisable)                                              \
  X(DepthFunc, PFNGLDEPTHFUNCPROC, glDepthFunc)                                        \
  X(Viewport, PFNGLVIEWPORTPROC, glViewport)                                           \
  X(ClearBufferfv, PFNGLCLEARBUFFERFVPROC, glClearBufferfv)                            \
  X(ReadPixels, PFNGLREADPIXELSPROC, glReadPixels)                                     \
  X(PixelStorei, PFNGLPIXELSTOREIPROC, glPixelStorei)                                  \
  X(GenBuffers, PFNGLGENBUFFERSPROC, glGenBuffers)                                     \
  X(DeleteBuffers, PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                            \
  X(BindBuffer, PFNGLBINDBUFFERPROC, glBindBuffer)                                     \
  X(BindBufferBase, PFNGLBINDBUFFERBASEPROC, glBindBufferBase)                         \
  X(BufferData, PFNGLBUFFERDATAPROC, glBufferData)                                     \
  X(BufferSubData, PFNGLBUFFERSUBDATAPROC, glBufferSubData)                            \
  X(GetBufferSubData, PFNGLGETBUFFERSUBDATAPROC, glGetBufferSubData)                   \
  X(GenTextures, PFNGLGENTEXTURESPROC, glGenTextures)                                  \
  X(DeleteTextures, PFNGLDELETETEXTURESPROC, glDeleteTextures)                         \
  X(BindTexture, PFNGLBINDTEXTUREPROC, glBindTexture)                                  \
  X(ActiveTexture, PFNGLACTIVETEXTUREPROC, glActiveTexture)                            \
  X(TexStorage2D, PFNGLTEXSTORAGE2DPROC, glTexStorage2D)                               \
  X(TexSubImage2D, PFNGLTEXSUBIMAGE2DPROC, glTexSubImage2D)                            \
  X(TexParameteri, PFNGLTEXPARAMETERIPROC, glTexParameteri)                            \
  X(GenFramebuffers, PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers)                      \
  X(DeleteFramebuffers, PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers)             \
  X(BindFramebuffer, PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer)                      \
  X(FramebufferTexture2D, PFNGLFRAMEBUFFERTEXTURE2DPROC, glFramebufferTexture2D)       \
  X(CheckFramebufferStatus, PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus) \
  X(DrawBuffers, PFNGLDRAWBUFFERSPROC, glDrawBuffers)                                  \
  X(ReadBuffer, PFNGLREADBUFFERPROC, glReadBuffer)                                     \
  X(GenVertexArrays, PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                      \
  X(DeleteVertexArrays, PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)             \
  X(BindVertexArray, PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                      \
  X(CreateShader, PFNGLCREATESHADERPROC, glCreateShader)                               \
  X(ShaderSource, PFNGLSHADERSOURCEPROC, glShaderSource)                               \
  X(CompileShader, PFNGLCOMPILESHADERPROC, glCompileShader)                            \
  X(GetShaderiv, PFNGLGETSHADERIVPROC, glGetShaderiv)                                  \
  X(GetShaderInfoLog, PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                   \
  X(DeleteShader, PFNGLDELETESHADERPROC, glDeleteShader)                               \
  X(CreateProgram, PFNGLCREATEPROGRAMPROC, glCreateProgram)                            \
  X(AttachShader, PFNGLATTACHSHADERPROC, glAttachShader)                               \
  X(LinkProgram, PFNGLLINKPROGRAMPROC, glLinkProgram)                                  \
  X(GetProgramiv, PFNGLGETPROGRAMIVPROC, glGetProgramiv)                               \
  X(GetProgramInfoLog, PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                \
  X(DeleteProgram, PFNGLDELETEPROGRAMPROC, glDeleteProgram)                            \
  X(UseProgram, PFNGLUSEPROGRAMPROC, glUseProgram)                                     \
  X(GetUniformLocation, PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)             \
  X(Uniform1i, PFNGLUNIFORM1IPROC, glUniform1i)                                        \
  X(Uniform2i, PFNGLUNIFORM2IPROC, glUniform2i)                                        \
  X(Uniform1f, PFNGLUNIFORM1FPROC, glUniform1f)                                        \
  X(Uniform2f, PFNGLUNIFORM2FPROC, glUniform2f)                                        \
  X(Uniform4f, PFNGLUNIFORM4FPROC, glUniform4f)                                        \
  X(Uniform4dv, PFNGLUNIFORM4DVPROC, glUniform4dv)                                     \
  X(DrawArraysInstanced, PFNGLDRAWARRAYSINSTANCEDPROC, glDrawArraysInstanced)          \
  X(DrawElementsInstanced, PFNGLDRAWELEMENTSINSTANCEDPROC, glDrawElementsInstanced)    \
  X(DispatchCompute, PFNGLDISPATCHCOMPUTEPROC, glDispatchCompute)                      \
  X(MemoryBarrier, PFNGLMEMORYBARRIERPROC, glMemoryBarrier)                            \
  X(DebugMessageCallback, PFNGLDEBUGMESSAGECALLBACKPROC, glDebugMessageCallback)       \
  X(DebugMessageControl, PFNGLDEBUGMESSAGECONTROLPROC, glDebugMessageControl)

struct Api {
#define HANDTRACK_GL_MEMBER(name, type, symbol) type name = nullptr;
  HANDTRACK_GL_FUNCTIONS(HANDTRACK_GL_MEMBER)
#undef HANDTRACK_GL_MEMBER
};

/// The process-wide function table, loaded on first use. Throws RuntimeError naming the first
/// function eglGetProcAddress does not know.
const Api& api();

}  // namespace handtrack::gl
