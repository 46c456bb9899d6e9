// Headless EGL for the GL backend: choosing a display, creating a desktop OpenGL 4.3+ core
// context without any window system, and making it current for the duration of one call.
//
// Display choice, in order (each failure is remembered for the error message):
//  1. EGL devices (EGL_EXT_device_enumeration + EGL_EXT_platform_device) that are not software
//     rasterizers, e.g. NVIDIA GPUs on headless servers;
//  2. the Mesa surfaceless platform (EGL_MESA_platform_surfaceless): Mesa's GPU driver when a
//     render node is usable, llvmpipe otherwise;
//  3. software EGL devices (EGL_MESA_device_software, i.e. llvmpipe).
// Contexts are configless (EGL_KHR_no_config_context; otherwise any OpenGL-renderable config)
// and surfaceless (EGL_KHR_surfaceless_context): the renderer draws into its own framebuffers.
//
// EGL displays are process-wide and eglTerminate would end every context on them. A display,
// once initialised here, stays initialised until the process exits: eglTerminate makes Mesa
// unload its driver, which loses what the driver's one-time initialisation allocated (128 bytes
// per initialise / terminate cycle under LeakSanitizer with llvmpipe, Mesa 22.3) and makes the
// next renderer load the driver again (8.5-37 ms on the 2-core development machine). Several
// contexts (renderers) can live in one process; a context is current on at most one thread at a
// time.
//
// HANDTRACK_DISABLE_EGL (any value but empty or "0") makes this file behave as if there were no
// EGL at all, so tests can exercise the no-GPU paths on any machine.
#pragma once

#include <string>

#include "render/gl/gl_api.hpp"

namespace handtrack::gl {

/// True when HANDTRACK_DISABLE_EGL asks to treat EGL as absent.
bool eglDisabledByEnvironment();

/// Whether an EGL device that is not a software rasterizer is present, without creating a
/// context; `reason` says what was found (or why nothing could be asked).
struct HardwareProbe {
  bool hardware_device = false;
  std::string reason;
};
HardwareProbe probeHardwareDevice();

class Context {
 public:
  /// Creates the context on the first display that works (see above); throws RuntimeError
  /// listing every attempt when none does.
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  EGLDisplay display() const { return display_; }
  EGLContext context() const { return context_; }
  /// Which display was used, e.g. "EGL device 0 of 2 (/dev/dri/card1)" or "Mesa surfaceless
  /// platform".
  const std::string& source() const { return source_; }
  /// The display came from an EGL device marked EGL_MESA_device_software.
  bool softwareDevice() const { return software_device_; }

 private:
  bool tryDisplay(EGLDisplay display, const std::string& label, std::string* failure);

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string source_;
  bool software_device_ = false;
};

/// Makes `context` current on the calling thread (OpenGL API) for the scope's lifetime and then
/// restores whatever was current before (usually nothing). Throws RuntimeError if EGL refuses.
class ScopedCurrent {
 public:
  explicit ScopedCurrent(const Context& context);
  ~ScopedCurrent();
  ScopedCurrent(const ScopedCurrent&) = delete;
  ScopedCurrent& operator=(const ScopedCurrent&) = delete;

 private:
  EGLenum previous_api_;
  EGLDisplay previous_display_;
  EGLContext previous_context_;
  EGLSurface previous_draw_, previous_read_;
  bool switched_ = false;
};

/// The name of an EGL error code ("EGL_BAD_ALLOC", ...).
std::string eglErrorName(EGLint error);

}  // namespace handtrack::gl
