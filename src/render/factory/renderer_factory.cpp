// The backend factory: createRenderer() and availableRenderers() (include/handtrack/renderer.hpp),
// the one place that knows every backend, so it sits above them (docs/architecture.md, "Layers").
//
// createRenderer() maps RendererOptions::backend to a backend: "cpu", "reference", "gl" (when
// built with HANDTRACK_WITH_GL, i.e. HANDTRACK_HAVE_GL is defined) and "auto". "auto" takes the
// GL backend only on a hardware GPU: on llvmpipe (software OpenGL) the CPU backend is far
// faster. When it settles on the CPU backend it says why in info(), through a thin forwarding
// wrapper, so a caller never has to guess which backend it got.
#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

#include <memory>
#include <string>
#include <utility>

#include "render/cpu/cpu_renderer.hpp"
#include "render/reference/reference_renderer.hpp"
#ifdef HANDTRACK_HAVE_GL
#include "render/gl/gl_renderer.hpp"
#endif

namespace handtrack {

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
