// RAII GL objects, error checks, shader compilation and framebuffer validation for the GL
// backend (see gl_objects.hpp).
#include "render/gl/gl_objects.hpp"

#include <handtrack/errors.hpp>

#include <sstream>
#include <vector>

namespace handtrack::gl {

namespace {

// KHR_debug errors of the current thread's context since the last checkErrors(), the detail
// added to the next GL error's message. The
// callback runs on the thread that issued the command (debug contexts are synchronous once
// GL_DEBUG_OUTPUT_SYNCHRONOUS is enabled), so a thread_local buffer is enough.
thread_local std::string debug_log;

void APIENTRY onDebugMessage(GLenum, GLenum type, GLuint, GLenum severity, GLsizei length,
                             const GLchar* message, const void*) {
  if (severity != GL_DEBUG_SEVERITY_HIGH && type != GL_DEBUG_TYPE_ERROR) return;
  if (debug_log.size() > 4096) return;  // enough to say what went wrong
  if (!debug_log.empty()) debug_log += " | ";
  debug_log.append(message, length >= 0 ? static_cast<std::size_t>(length) : 0U);
}

std::string errorName(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    default: {
      std::ostringstream s;
      s << "GL error 0x" << std::hex << e;
      return s.str();
    }
  }
}

std::string framebufferStatusName(GLenum s) {
  switch (s) {
    case GL_FRAMEBUFFER_UNDEFINED:
      return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
      return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    default: {
      std::ostringstream str;
      str << "status 0x" << std::hex << s;
      return str.str();
    }
  }
}

}  // namespace

Object::Object(Kind kind, GLenum shader_type) : kind_(kind) {
  const Api& gl = api();
  switch (kind) {
    case Kind::kBuffer:
      gl.GenBuffers(1, &id_);
      break;
    case Kind::kTexture:
      gl.GenTextures(1, &id_);
      break;
    case Kind::kFramebuffer:
      gl.GenFramebuffers(1, &id_);
      break;
    case Kind::kVertexArray:
      gl.GenVertexArrays(1, &id_);
      break;
    case Kind::kShader:
      id_ = gl.CreateShader(shader_type);
      break;
    case Kind::kProgram:
      id_ = gl.CreateProgram();
      break;
  }
  if (id_ == 0U) checkErrors("creating a GL object");
  if (id_ == 0U) throw RuntimeError("GL renderer: the driver returned no name for a new GL object");
}

void Object::reset() {
  if (id_ == 0U) return;
  const Api& gl = api();
  switch (kind_) {
    case Kind::kBuffer:
      gl.DeleteBuffers(1, &id_);
      break;
    case Kind::kTexture:
      gl.DeleteTextures(1, &id_);
      break;
    case Kind::kFramebuffer:
      gl.DeleteFramebuffers(1, &id_);
      break;
    case Kind::kVertexArray:
      gl.DeleteVertexArrays(1, &id_);
      break;
    case Kind::kShader:
      gl.DeleteShader(id_);
      break;
    case Kind::kProgram:
      gl.DeleteProgram(id_);
      break;
  }
  id_ = 0;
}

void checkErrors(const char* what) {
  const Api& gl = api();
  std::string errors;
  for (int i = 0; i < 16; ++i) {  // a lost context can report errors forever
    const GLenum e = gl.GetError();
    if (e == GL_NO_ERROR) break;
    errors += (errors.empty() ? "" : ", ") + errorName(e);
  }
  if (errors.empty()) {
    debug_log.clear();
    return;
  }
  std::string message = "GL renderer: " + std::string(what) + " failed";
  if (!errors.empty()) message += ": " + errors;
  if (!debug_log.empty()) message += " (debug output: " + debug_log + ")";
  debug_log.clear();
  throw RuntimeError(message);
}

Object buildProgram(std::initializer_list<ShaderStage> stages, const char* program_name) {
  const Api& gl = api();
  Object program(Kind::kProgram);
  std::vector<Object> shaders;
  for (const ShaderStage& stage : stages) {
    Object shader(Kind::kShader, stage.type);
    gl.ShaderSource(shader.id(), 1, &stage.source, nullptr);
    gl.CompileShader(shader.id());
    GLint ok = GL_FALSE;
    gl.GetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
      GLint length = 0;
      gl.GetShaderiv(shader.id(), GL_INFO_LOG_LENGTH, &length);
      std::string log(static_cast<std::size_t>(length > 1 ? length : 1), '\0');
      gl.GetShaderInfoLog(shader.id(), length, nullptr, log.data());
      throw RuntimeError("GL renderer: compiling shaders/" + std::string(stage.name) +
                         " (embedded) failed:\n" + log.c_str());
    }
    gl.AttachShader(program.id(), shader.id());
    shaders.push_back(std::move(shader));
  }
  gl.LinkProgram(program.id());
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    gl.GetProgramiv(program.id(), GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(length > 1 ? length : 1), '\0');
    gl.GetProgramInfoLog(program.id(), length, nullptr, log.data());
    throw RuntimeError("GL renderer: linking the " + std::string(program_name) +
                       " program failed:\n" + log.c_str());
  }
  checkErrors("building the shader programs");
  return program;  // the shaders are deleted here; the program keeps them while linked
}

GLint uniformLocation(const Object& program, const char* name) {
  const GLint location = api().GetUniformLocation(program.id(), name);
  if (location < 0) {
    throw RuntimeError("GL renderer: the embedded shaders have no active uniform '" +
                       std::string(name) +
                       "' (the driver optimised it away or the build is stale)");
  }
  return location;
}

Object makeTexture(GLenum internal_format, int width, int height) {
  const Api& gl = api();
  Object texture(Kind::kTexture);
  gl.BindTexture(GL_TEXTURE_2D, texture.id());
  gl.TexStorage2D(GL_TEXTURE_2D, 1, internal_format, width, height);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  checkErrors("allocating a texture");
  return texture;
}

Object makeFramebuffer(const Object& color, const Object& depth, const char* what) {
  const Api& gl = api();
  Object fbo(Kind::kFramebuffer);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo.id());
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color.id(), 0);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth.id(), 0);
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0};
  gl.DrawBuffers(1, buffers);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    throw RuntimeError("GL renderer: the " + std::string(what) +
                       " framebuffer (R32F colour + DEPTH_COMPONENT32F depth) is incomplete: " +
                       framebufferStatusName(status));
  }
  checkErrors("creating a framebuffer");
  return fbo;
}

void installDebugOutput() {
  const Api& gl = api();
  GLint flags = 0;
  gl.GetIntegerv(GL_CONTEXT_FLAGS, &flags);
  if ((flags & GL_CONTEXT_FLAG_DEBUG_BIT) == 0) return;  // not a debug context
  gl.Enable(GL_DEBUG_OUTPUT);
  gl.Enable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  gl.DebugMessageCallback(onDebugMessage, nullptr);
  gl.DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

}  // namespace handtrack::gl
