// RAII owners of the GL backend's OpenGL objects, and the checks every GL step goes through.
//
// Each wrapper owns one object name and deletes it on destruction; they are move-only. GL
// objects belong to a context, so they must be created and destroyed with that context
// current: the renderer keeps them in one Resources struct that it builds and destroys under a
// ScopedCurrent (gl_renderer.cpp).
#pragma once

#include <initializer_list>
#include <string>
#include <utility>

#include "render/gl/gl_api.hpp"

namespace handtrack::gl {

enum class Kind { kBuffer, kTexture, kFramebuffer, kVertexArray, kShader, kProgram };

class Object {
 public:
  Object() = default;
  /// Creates a new object of `kind` (shaders: GL_*_SHADER in `shader_type`).
  explicit Object(Kind kind, GLenum shader_type = 0);
  ~Object() { reset(); }
  Object(Object&& other) noexcept : kind_(other.kind_), id_(std::exchange(other.id_, 0U)) {}
  Object& operator=(Object&& other) noexcept {
    if (this != &other) {
      reset();
      kind_ = other.kind_;
      id_ = std::exchange(other.id_, 0U);
    }
    return *this;
  }
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;

  GLuint id() const { return id_; }
  void reset();

 private:
  Kind kind_ = Kind::kBuffer;
  GLuint id_ = 0;
};

/// Throws RuntimeError "GL renderer: <what> failed: <GL error names>[; debug output]" if
/// glGetError reports anything.
void checkErrors(const char* what);

/// Compiles and links a program from (stage, source, file name) triples; throws RuntimeError
/// with the compiler's or linker's log.
struct ShaderStage {
  GLenum type;
  const char* source;
  const char* name;
};
Object buildProgram(std::initializer_list<ShaderStage> stages, const char* program_name);

/// Location of a uniform that must exist; throws RuntimeError otherwise.
GLint uniformLocation(const Object& program, const char* name);

/// A 2D texture with immutable storage, nearest filtering and clamping.
Object makeTexture(GLenum internal_format, int width, int height);

/// A framebuffer with `color` (R32F) and `depth` (DEPTH_COMPONENT32F) attached; throws
/// RuntimeError naming the status unless it is complete.
Object makeFramebuffer(const Object& color, const Object& depth, const char* what);

/// Installs the KHR_debug callback on the current context (debug builds): errors and messages
/// of high severity are kept and appended to the message of the next GL error checkErrors()
/// reports.
void installDebugOutput();

}  // namespace handtrack::gl
