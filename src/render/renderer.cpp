// The Renderer base class and the validation of RendererOptions, shared by every backend (the
// factory that picks one is factory/renderer_factory.cpp, a layer above the backends).
#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

#include <utility>

namespace handtrack {

Renderer::~Renderer() = default;

RendererBinding::State::~State() = default;
RendererBinding::RendererBinding() noexcept = default;
RendererBinding::RendererBinding(std::unique_ptr<State> state) noexcept
    : state_(std::move(state)) {}
RendererBinding::RendererBinding(RendererBinding&&) noexcept = default;
RendererBinding::~RendererBinding() = default;
void RendererBinding::reset() noexcept { state_.reset(); }

RendererBinding Renderer::bindThread() { return {}; }
InstanceSource::~InstanceSource() = default;

void Renderer::score(const InstanceSource& source, std::size_t primitives_per_hypothesis,
                     std::size_t count, HypothesisSums* out) {
  if (produced_.size() < primitives_per_hypothesis * count)
    produced_.resize(primitives_per_hypothesis * count);
  for (std::size_t h = 0; h < count; ++h)
    source.produce(h, produced_.data() + h * primitives_per_hypothesis);
  score(produced_.data(), primitives_per_hypothesis, count, out);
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
  if (cpu_isa != "auto" && cpu_isa != "avx512" && cpu_isa != "avx2" && cpu_isa != "sse2" &&
      cpu_isa != "portable") {
    throw InvalidArgument(
        "RendererOptions::cpu_isa must be auto, avx512, avx2, sse2 or portable, got '" + cpu_isa +
        "'");
  }
  if (gl_hypotheses_per_pass < 1 || gl_hypotheses_per_pass > 4096) {
    throw InvalidArgument("RendererOptions::gl_hypotheses_per_pass must be in [1, 4096], got " +
                          std::to_string(gl_hypotheses_per_pass));
  }
  if (gl_geometry != "impostors" && gl_geometry != "meshes") {
    throw InvalidArgument("RendererOptions::gl_geometry must be impostors or meshes, got '" +
                          gl_geometry + "'");
  }
  if (gl_mesh_segments < 4 || gl_mesh_segments > 256) {
    throw InvalidArgument("RendererOptions::gl_mesh_segments must be in [4, 256], got " +
                          std::to_string(gl_mesh_segments));
  }
}

}  // namespace handtrack
