#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

#include "render/cpu/cpu_renderer.hpp"

namespace handtrack {

Renderer::~Renderer() = default;
InstanceSource::~InstanceSource() = default;

void Renderer::score(const InstanceSource& source, std::size_t per, std::size_t count,
                     HypothesisSums* out) {
  if (produced_.size() < per * count) produced_.resize(per * count);
  for (std::size_t h = 0; h < count; ++h) source.produce(h, produced_.data() + h * per);
  score(produced_.data(), per, count, out);
}

void RendererOptions::validate() const {
  if (backend != "auto" && backend != "cpu" && backend != "reference" && backend != "gl") {
    throw InvalidArgument("RendererOptions::backend must be auto, cpu, gl or reference, got '" +
                          backend + "'");
  }
  if (threads < 0 || threads > 1024) {
    throw InvalidArgument("RendererOptions::threads must be in [0, 1024] (0 = all cores), got " +
                          std::to_string(threads));
  }
  if (cpu_isa != "auto" && cpu_isa != "avx512" && cpu_isa != "avx2" && cpu_isa != "sse2") {
    throw InvalidArgument("RendererOptions::cpu_isa must be auto, avx512, avx2 or sse2, got '" +
                          cpu_isa + "'");
  }
}

std::unique_ptr<Renderer> createRenderer(const RendererOptions& options) {
  options.validate();
  if (options.backend == "gl") {
    throw RuntimeError(
        "createRenderer: the 'gl' backend is not part of this build (it is not implemented yet); "
        "use backend = cpu or auto");
  }
  if (options.backend == "reference") return reference::createReferenceRenderer(options);
  // "auto": the GL backend does not exist yet, so the CPU backend is the choice everywhere.
  return cpu::createCpuRenderer(options);
}

std::string availableRenderers() { return "cpu, reference"; }

}  // namespace handtrack
