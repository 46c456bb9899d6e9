// Loads the GL function table of gl_api.hpp once per process through eglGetProcAddress.
#include "render/gl/gl_api.hpp"

#include <handtrack/errors.hpp>

#include <mutex>
#include <string>

namespace handtrack::gl {

namespace {

Api load() {
  Api a;
#define HANDTRACK_GL_LOAD(name, type, symbol)                                                \
  a.name = reinterpret_cast<type>(eglGetProcAddress(#symbol));                               \
  if (a.name == nullptr) {                                                                   \
    throw RuntimeError("GL renderer: eglGetProcAddress(\"" #symbol                           \
                       "\") returned null; the EGL implementation lacks desktop OpenGL 4.3 " \
                       "(install a GL driver with EGL support, e.g. libegl-mesa0)");         \
  }
  HANDTRACK_GL_FUNCTIONS(HANDTRACK_GL_LOAD)
#undef HANDTRACK_GL_LOAD
  return a;
}

}  // namespace

const Api& api() {
  static std::once_flag once;
  static Api table;
  std::call_once(once, [] { table = load(); });
  return table;
}

}  // namespace handtrack::gl
