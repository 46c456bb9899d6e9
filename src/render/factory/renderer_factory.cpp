// The backend factory: createRenderer() and availableRenderers() (include/handtrack/renderer.hpp),
// the one place that knows every backend, so it sits above them (docs/architecture.md, "Layers").
// Both read the registry (backend_registry.hpp); only "auto" is decided here.
//
// "auto" resolves to a concrete backend at creation: the GL backend only on a hardware GPU (on
// llvmpipe, software OpenGL, the CPU backend is far faster), the CPU backend otherwise. The
// reason is stored in the renderer's base, and info() ends with it, so a caller never has to
// guess which backend it got or why.
#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

#include <memory>
#include <string>
#include <utility>

#include "render/cpu/cpu_renderer.hpp"
#include "render/factory/backend_registry.hpp"
#ifdef HANDTRACK_HAVE_GL
#include "render/gl/gl_renderer.hpp"
#endif

namespace handtrack {

std::unique_ptr<Renderer> createRenderer(const RendererOptions& options) {
  options.validate();
  if (options.backend != RendererBackend::kAuto) {
    const render::BackendRow* row = render::findBackendRow(options.backend);
    if (!row->built()) throw RuntimeError("createRenderer: " + std::string(row->not_built_reason));
    return row->create(options);
  }
#ifdef HANDTRACK_HAVE_GL
  gl::AutoChoice choice = gl::createGlRendererIfHardware(options);
  std::unique_ptr<Renderer> chosen =
      choice.renderer ? std::move(choice.renderer) : cpu::createCpuRenderer(options);
  chosen->setAutoReason(std::move(choice.reason));
#else
  std::unique_ptr<Renderer> chosen = cpu::createCpuRenderer(options);
  chosen->setAutoReason("this build has no GL backend (HANDTRACK_WITH_GL=OFF)");
#endif
  return chosen;
}

std::vector<std::string> availableRenderers() {
  std::vector<std::string> names;
  for (const auto* row = render::backendRowsBegin(); row != render::backendRowsEnd(); ++row) {
    if (row->built()) names.push_back(toString(row->backend));
  }
  return names;
}

}  // namespace handtrack
