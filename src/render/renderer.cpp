// The Renderer base class and the backend factory.
//
// createRenderer() maps RendererOptions::backend to a backend: "cpu", "reference", "gl" (when
// built with HANDTRACK_WITH_GL, i.e. HANDTRACK_HAVE_GL is defined) and "auto". "auto" takes the
// GL backend only on a hardware GPU: on llvmpipe (software OpenGL) the CPU backend is far
// faster. When it settles on the CPU backend it says why in info(), through a thin forwarding
// wrapper, so a caller never has to guess which backend it got.
#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

#include <utility>

#include "render/cpu/cpu_renderer.hpp"
#ifdef HANDTRACK_HAVE_GL
#include "render/gl/gl_renderer.hpp"
#endif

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
  if (cpu_isa != "auto" && cpu_isa != "avx512" && cpu_isa != "avx2" && cpu_isa != "sse2") {
    throw InvalidArgument("RendererOptions::cpu_isa must be auto, avx512, avx2 or sse2, got '" +
                          cpu_isa + "'");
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

namespace {

// The backend "auto" settled on, with the reason appended to its info(); everything else is
// forwarded unchanged (score(InstanceSource) included, so the CPU backend still poses each
// hypothesis on its worker threads).
class AutoChosen final : public Renderer {
 public:
  AutoChosen(std::unique_ptr<Renderer> inner, std::string reason)
      : inner_(std::move(inner)), reason_(std::move(reason)) {}

  std::string name() const override { return inner_->name(); }
  std::string info() const override {
    return inner_->info() + " [auto: " + inner_->name() + " backend because " + reason_ + "]";
  }
  void setObservation(const ObservationTile& tile, const CompareThresholds& thresholds) override {
    inner_->setObservation(tile, thresholds);
  }
  void score(const PrimitiveInstance* primitives, std::size_t per_hypothesis, std::size_t count,
             HypothesisSums* out) override {
    inner_->score(primitives, per_hypothesis, count, out);
  }
  void score(const InstanceSource& source, std::size_t per_hypothesis, std::size_t count,
             HypothesisSums* out) override {
    inner_->score(source, per_hypothesis, count, out);
  }
  RendererStats stats() const override { return inner_->stats(); }
  void resetStats() override { inner_->resetStats(); }
  RendererBinding bindThread() override { return inner_->bindThread(); }
  void renderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* primitives,
                   std::size_t count, float* depth_out) override {
    inner_->renderDepth(camera, primitives, count, depth_out);
  }

 private:
  std::unique_ptr<Renderer> inner_;
  std::string reason_;
};

}  // namespace

std::unique_ptr<Renderer> createRenderer(const RendererOptions& options) {
  options.validate();
  if (options.backend == "reference") return reference::createReferenceRenderer(options);
  if (options.backend == "cpu") return cpu::createCpuRenderer(options);
#ifdef HANDTRACK_HAVE_GL
  if (options.backend == "gl") return gl::createGlRenderer(options);
  gl::AutoChoice choice = gl::createGlRendererIfHardware(options);
  if (choice.renderer) {
    return std::make_unique<AutoChosen>(std::move(choice.renderer), choice.reason);
  }
  return std::make_unique<AutoChosen>(cpu::createCpuRenderer(options), choice.reason);
#else
  if (options.backend == "gl") {
    throw RuntimeError(
        "createRenderer: the 'gl' backend is not part of this build (configured with "
        "HANDTRACK_WITH_GL=OFF or without EGL/OpenGL development files); use backend = cpu or "
        "auto");
  }
  return std::make_unique<AutoChosen>(cpu::createCpuRenderer(options),
                                      "this build has no GL backend (HANDTRACK_WITH_GL=OFF)");
#endif
}

std::string availableRenderers() {
#ifdef HANDTRACK_HAVE_GL
  return "cpu, gl, reference";
#else
  return "cpu, reference";
#endif
}

}  // namespace handtrack
