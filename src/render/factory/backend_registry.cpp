// The backend registry's table (backend_registry.hpp): one row per backend.
#include "render/factory/backend_registry.hpp"

#include <iterator>

#include "render/cpu/cpu_renderer.hpp"
#include "render/reference/reference_renderer.hpp"
#ifdef HANDTRACK_HAVE_GL
#include "render/gl/gl_renderer.hpp"
#endif

namespace handtrack::render {

namespace {

constexpr BackendRow kRows[] = {
    {RendererBackend::kCpu,
     "multi-threaded analytic ray casting of the quadrics, SIMD kernels chosen at run time", "",
     &cpu::createCpuRenderer},
#ifdef HANDTRACK_HAVE_GL
    {RendererBackend::kGl,
     "headless EGL + OpenGL 4.3: batched instanced impostors, compare and reduction on the GPU", "",
     &gl::createGlRenderer},
#else
    {RendererBackend::kGl,
     "headless EGL + OpenGL 4.3: batched instanced impostors, compare and reduction on the GPU",
     "the 'gl' backend is not part of this build (configured with HANDTRACK_WITH_GL=OFF or "
     "without EGL/OpenGL development files); use backend = cpu or auto",
     nullptr},
#endif
    {RendererBackend::kReference,
     "deliberately naive scalar ray casting without culling, for tests and benchmark ratios", "",
     &reference::createReferenceRenderer},
};

}  // namespace

const BackendRow* backendRowsBegin() { return std::begin(kRows); }
const BackendRow* backendRowsEnd() { return std::end(kRows); }

const BackendRow* findBackendRow(RendererBackend backend) {
  for (const BackendRow& row : kRows) {
    if (row.backend == backend) return &row;
  }
  return nullptr;
}

}  // namespace handtrack::render
