// Headless EGL display selection, context creation and scoped binding (see egl_context.hpp).
#include "render/gl/egl_context.hpp"

#include <handtrack/errors.hpp>

#include <cstdlib>
#include <mutex>
#include <set>
#include <sstream>
#include <vector>

namespace handtrack::gl {

namespace {

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::string all = std::string(" ") + list + " ";
  return all.find(std::string(" ") + name + " ") != std::string::npos;
}

// The displays this process has initialised (eglGetPlatformDisplay returns the same handle for
// the same device or platform, so the handle is the key). None is terminated: see
// egl_context.hpp. Never destroyed: renderers held in static storage are destroyed at exit,
// possibly after any ordinary static here would be.
std::mutex& displayMutex() {
  static auto* m = new std::mutex;
  return *m;
}
std::set<EGLDisplay>& initialisedDisplays() {
  static auto* displays = new std::set<EGLDisplay>;
  return *displays;
}

bool initialiseDisplay(EGLDisplay display, std::string* failure) {
  const std::lock_guard<std::mutex> lock(displayMutex());
  if (initialisedDisplays().count(display) != 0) return true;
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    *failure = "eglInitialize failed (" + eglErrorName(eglGetError()) + ")";
    return false;
  }
  initialisedDisplays().insert(display);
  return true;
}

struct Device {
  EGLDeviceEXT handle;
  bool software;
  std::string label;
};

// The EGL devices, or an empty list with `why` set when enumeration is not available.
std::vector<Device> enumerateDevices(const char* client_extensions, std::string* why) {
  if (!hasExtension(client_extensions, "EGL_EXT_device_enumeration") ||
      !hasExtension(client_extensions, "EGL_EXT_platform_device")) {
    *why = "EGL_EXT_device_enumeration / EGL_EXT_platform_device not supported";
    return {};
  }
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (query_devices == nullptr || query_string == nullptr) {
    *why = "eglQueryDevicesEXT / eglQueryDeviceStringEXT not found";
    return {};
  }
  EGLint n = 0;
  if (query_devices(0, nullptr, &n) != EGL_TRUE || n <= 0) {
    *why = "eglQueryDevicesEXT found no device";
    return {};
  }
  std::vector<EGLDeviceEXT> handles(static_cast<std::size_t>(n));
  query_devices(n, handles.data(), &n);
  std::vector<Device> out;
  for (EGLint i = 0; i < n; ++i) {
    EGLDeviceEXT d = handles[static_cast<std::size_t>(i)];
    const char* ext = query_string(d, EGL_EXTENSIONS);
    Device dev{d, hasExtension(ext, "EGL_MESA_device_software"), ""};
    std::ostringstream label;
    label << "EGL device " << i << " of " << n;
    if (hasExtension(ext, "EGL_EXT_device_drm")) {
      const char* file = query_string(d, EGL_DRM_DEVICE_FILE_EXT);
      if (file != nullptr) label << " (" << file << ")";
    }
    if (dev.software) label << " (software: EGL_MESA_device_software)";
    dev.label = label.str();
    out.push_back(dev);
  }
  return out;
}

}  // namespace

std::string eglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default: {
      std::ostringstream s;
      s << "EGL error 0x" << std::hex << error;
      return s.str();
    }
  }
}

bool eglDisabledByEnvironment() {
  const char* v = std::getenv("HANDTRACK_DISABLE_EGL");
  return v != nullptr && *v != '\0' && std::string(v) != "0";
}

HardwareProbe probeHardwareDevice() {
  if (eglDisabledByEnvironment()) {
    return {false, "EGL is disabled by the environment (HANDTRACK_DISABLE_EGL is set)"};
  }
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client == nullptr) {
    return {false, "EGL client extensions are not available (no EGL 1.5 implementation)"};
  }
  std::string why;
  const std::vector<Device> devices = enumerateDevices(client, &why);
  if (devices.empty()) {
    // Without enumeration only a context can tell; let the caller try one.
    return {true, "EGL devices cannot be listed (" + why + ")"};
  }
  int software = 0;
  for (const Device& d : devices) {
    if (!d.software) return {true, d.label + " is a hardware device"};
    ++software;
  }
  return {false, "no hardware GPU: EGL lists only " + std::to_string(software) +
                     " software device(s) (llvmpipe)"};
}

Context::Context() {
  if (eglDisabledByEnvironment()) {
    throw RuntimeError(
        "GL renderer: the 'gl' backend is unavailable because EGL is disabled by the "
        "environment (HANDTRACK_DISABLE_EGL is set), so no EGL display was tried; unset "
        "HANDTRACK_DISABLE_EGL or use backend = cpu or auto");
  }
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client == nullptr) {
    throw RuntimeError(
        "GL renderer: eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS) failed: this EGL has no "
        "client extensions (EGL 1.5 or EGL_EXT_client_extensions is required for headless "
        "rendering); install a current EGL driver (e.g. libegl-mesa0 or the NVIDIA driver) or use "
        "backend = cpu");
  }
  std::vector<std::string> attempts;
  std::string why;
  const std::vector<Device> devices = enumerateDevices(client, &why);
  if (devices.empty()) attempts.push_back("device enumeration: " + why);
  auto attempt = [&](EGLDisplay display, const std::string& label, bool software) {
    std::string failure;
    if (display == EGL_NO_DISPLAY) {
      attempts.push_back(label + ": eglGetPlatformDisplay failed (" + eglErrorName(eglGetError()) +
                         ")");
      return false;
    }
    if (!tryDisplay(display, label, &failure)) {
      attempts.push_back(label + ": " + failure);
      return false;
    }
    software_device_ = software;
    return true;
  };
  for (const Device& d : devices) {
    if (d.software) continue;
    if (attempt(eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, d.handle, nullptr), d.label, false))
      return;
  }
  if (hasExtension(client, "EGL_MESA_platform_surfaceless")) {
    if (attempt(eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                "Mesa surfaceless platform", false))
      return;
  } else {
    attempts.emplace_back("Mesa surfaceless platform: EGL_MESA_platform_surfaceless not supported");
  }
  for (const Device& d : devices) {
    if (!d.software) continue;
    if (attempt(eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, d.handle, nullptr), d.label, true))
      return;
  }
  std::ostringstream msg;
  msg << "GL renderer: no EGL display gave a desktop OpenGL 4.3 core context. Tried:";
  for (const std::string& a : attempts) msg << "\n  - " << a;
  msg << "\nInstall an EGL driver (NVIDIA's, or Mesa: libegl-mesa0 libgl1-mesa-dri), or use "
         "backend = cpu";
  throw RuntimeError(msg.str());
}

bool Context::tryDisplay(EGLDisplay display, const std::string& label, std::string* failure) {
  if (!initialiseDisplay(display, failure)) return false;
  const char* ext = eglQueryString(display, EGL_EXTENSIONS);
  if (!hasExtension(ext, "EGL_KHR_surfaceless_context")) {
    *failure = "EGL_KHR_surfaceless_context not supported";
    return false;
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    *failure = "eglBindAPI(EGL_OPENGL_API) failed (" + eglErrorName(eglGetError()) +
               "): no desktop OpenGL on this display";
    return false;
  }
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!hasExtension(ext, "EGL_KHR_no_config_context") &&
      !hasExtension(ext, "EGL_MESA_configless_context")) {
    const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (eglChooseConfig(display, wanted, &config, 1, &n) != EGL_TRUE || n < 1) {
      *failure = "no configless contexts and no OpenGL-renderable EGLConfig";
      return false;
    }
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
#ifndef NDEBUG
                               EGL_CONTEXT_OPENGL_DEBUG,
                               EGL_TRUE,
#endif
                               EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) {
    *failure = "eglCreateContext(OpenGL 4.3 core) failed (" + eglErrorName(eglGetError()) + ")";
    return false;
  }
  display_ = display;
  context_ = context;
  source_ = label;
  return true;
}

Context::~Context() {
  if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
}

ScopedCurrent::ScopedCurrent(const Context& context)
    : previous_api_(eglQueryAPI()),
      previous_display_(EGL_NO_DISPLAY),
      previous_context_(EGL_NO_CONTEXT),
      previous_draw_(EGL_NO_SURFACE),
      previous_read_(EGL_NO_SURFACE) {
  eglBindAPI(EGL_OPENGL_API);
  previous_context_ = eglGetCurrentContext();
  if (previous_context_ == context.context()) return;  // already current here (nested call)
  previous_display_ = eglGetCurrentDisplay();
  previous_draw_ = eglGetCurrentSurface(EGL_DRAW);
  previous_read_ = eglGetCurrentSurface(EGL_READ);
  if (eglMakeCurrent(context.display(), EGL_NO_SURFACE, EGL_NO_SURFACE, context.context()) !=
      EGL_TRUE) {
    const EGLint error = eglGetError();
    eglBindAPI(previous_api_);
    throw RuntimeError("GL renderer: eglMakeCurrent failed (" + eglErrorName(error) +
                       "); is the renderer in use on another thread at the same time?");
  }
  switched_ = true;
}

ScopedCurrent::~ScopedCurrent() {
  if (switched_) {
    if (previous_context_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(previous_display_, previous_draw_, previous_read_, previous_context_);
    } else {
      eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
  }
  eglBindAPI(previous_api_);
}

}  // namespace handtrack::gl
