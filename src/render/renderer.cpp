// The Renderer base class: the argument checks every backend shares (made here once, before the
// backend's virtual is called), the default InstanceSource path, the enums' names and the
// validation of RendererOptions. The factory that picks a backend is factory/, a layer above
// the backends.
#include <handtrack/errors.hpp>
#include <handtrack/renderer.hpp>

#include <cmath>
#include <sstream>
#include <utility>

#include "render/prepare.hpp"

namespace handtrack {

namespace {

// Name tables, in enum order: toString() and the parse functions share them.
constexpr const char* kBackendNames[] = {"auto", "cpu", "gl", "reference"};
constexpr const char* kIsaNames[] = {"auto", "avx512", "avx2", "sse2", "portable"};
constexpr const char* kGeometryNames[] = {"impostors", "meshes"};

template <typename Enum, std::size_t N>
std::string nameOf(Enum value, const char* const (&names)[N], const char* what) {
  const auto i = static_cast<std::size_t>(value);
  if (i >= N) {
    throw InvalidArgument(std::string("toString: ") + what + " value " +
                          std::to_string(static_cast<int>(value)) + " is not an enumerator");
  }
  return names[i];
}

template <typename Enum, std::size_t N>
Enum parse(std::string_view name, const char* const (&names)[N], const char* what) {
  std::string valid;
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i]) return static_cast<Enum>(i);
    valid += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i]);
  }
  throw InvalidArgument(std::string(what) + " must be " + valid + ", got '" + std::string(name) +
                        "'");
}

template <typename Enum, std::size_t N>
bool isEnumerator(Enum value, const char* const (&)[N]) {
  return static_cast<std::size_t>(value) < N;
}

}  // namespace

std::string toString(RendererBackend backend) {
  return nameOf(backend, kBackendNames, "RendererBackend");
}
RendererBackend parseRendererBackend(std::string_view name) {
  return parse<RendererBackend>(name, kBackendNames, "renderer backend");
}
std::string toString(CpuIsa isa) { return nameOf(isa, kIsaNames, "CpuIsa"); }
CpuIsa parseCpuIsa(std::string_view name) { return parse<CpuIsa>(name, kIsaNames, "cpu_isa"); }
std::string toString(GlGeometry geometry) { return nameOf(geometry, kGeometryNames, "GlGeometry"); }
GlGeometry parseGlGeometry(std::string_view name) {
  return parse<GlGeometry>(name, kGeometryNames, "gl_geometry");
}

// The base's own state, kept out of the public header.
struct Renderer::State {
  RendererBackend backend = RendererBackend::kCpu;
  std::string auto_reason;                  // why createRenderer("auto") chose it; "" otherwise
  bool observation_set = false;             // setObservation() succeeded once
  std::vector<PrimitiveInstance> produced;  // buffer of the default doScoreFromSource()
};

Renderer::Renderer(RendererBackend backend) : state_(std::make_unique<State>()) {
  state_->backend = backend;
}
Renderer::~Renderer() = default;

RendererBinding::State::~State() = default;
RendererBinding::RendererBinding() noexcept = default;
RendererBinding::RendererBinding(std::unique_ptr<State> state) noexcept
    : state_(std::move(state)) {}
RendererBinding::RendererBinding(RendererBinding&&) noexcept = default;
RendererBinding::~RendererBinding() = default;
void RendererBinding::reset() noexcept { state_.reset(); }

InstanceSource::~InstanceSource() = default;

void Renderer::setAutoReason(std::string reason) { state_->auto_reason = std::move(reason); }

RendererBackend Renderer::backend() const { return state_->backend; }
std::string Renderer::name() const { return toString(state_->backend); }

std::string Renderer::info() const {
  std::string s = doInfo();
  if (!state_->auto_reason.empty()) {
    s += " [auto: " + name() + " backend because " + state_->auto_reason + "]";
  }
  return s;
}

void Renderer::setObservation(const ObservationTile& tile, const CompareThresholds& t) {
  tile.validate();
  if (!std::isfinite(t.d_m) || t.d_m <= 0.0F || !std::isfinite(t.d_M) || t.d_M <= 0.0F) {
    std::ostringstream msg;
    msg << "Renderer::setObservation: thresholds d_m and d_M must be finite and > 0, got d_m = "
        << t.d_m << ", d_M = " << t.d_M;
    throw InvalidArgument(msg.str());
  }
  doSetObservation(tile, t);
  state_->observation_set = true;
}

namespace {

// The checks of both score() overloads but the instances'; false: nothing to do (count 0).
bool checkScore(bool observation_set, bool primitives_null, std::size_t per_hypothesis,
                std::size_t count, const HypothesisSums* out) {
  if (!observation_set) {
    throw InvalidArgument("Renderer::score: no observation set; call setObservation() first");
  }
  if (count == 0) return false;
  if (out == nullptr) {
    throw InvalidArgument("Renderer::score: out is null for count " + std::to_string(count));
  }
  if (primitives_null) {
    throw InvalidArgument("Renderer::score: primitives is null for count " + std::to_string(count));
  }
  if (per_hypothesis == 0) {
    throw InvalidArgument("Renderer::score: primitives_per_hypothesis is 0 for count " +
                          std::to_string(count) + " (must be > 0)");
  }
  return true;
}

}  // namespace

void Renderer::score(const PrimitiveInstance* primitives, std::size_t primitives_per_hypothesis,
                     std::size_t count, HypothesisSums* out) {
  if (!checkScore(state_->observation_set, primitives == nullptr, primitives_per_hypothesis, count,
                  out)) {
    return;
  }
  const std::size_t total = primitives_per_hypothesis * count;
  for (std::size_t i = 0; i < total; ++i) render::validateInstance(primitives[i], i);
  doScore(primitives, primitives_per_hypothesis, count, out);
}

void Renderer::score(const InstanceSource& source, std::size_t primitives_per_hypothesis,
                     std::size_t count, HypothesisSums* out) {
  if (!checkScore(state_->observation_set, false, primitives_per_hypothesis, count, out)) return;
  doScoreFromSource(source, primitives_per_hypothesis, count, out);
}

void Renderer::doScoreFromSource(const InstanceSource& source,
                                 std::size_t primitives_per_hypothesis, std::size_t count,
                                 HypothesisSums* out) {
  std::vector<PrimitiveInstance>& produced = state_->produced;
  const std::size_t total = primitives_per_hypothesis * count;
  if (produced.size() < total) produced.resize(total);
  for (std::size_t h = 0; h < count; ++h) {
    source.produce(h, produced.data() + h * primitives_per_hypothesis);
  }
  for (std::size_t i = 0; i < total; ++i) render::validateInstance(produced[i], i);
  doScore(produced.data(), primitives_per_hypothesis, count, out);
}

RendererStats Renderer::stats() const { return doStats(); }
void Renderer::resetStats() { doResetStats(); }
RendererBinding Renderer::bindThread() { return doBindThread(); }
RendererBinding Renderer::doBindThread() { return {}; }

void Renderer::renderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* primitives,
                           std::size_t count, float* depth_out) {
  render::validateRenderDepth(camera, primitives, count, depth_out);
  doRenderDepth(camera, primitives, count, depth_out);
}

void RendererOptions::validate() const {
  if (!isEnumerator(backend, kBackendNames)) {
    throw InvalidArgument("RendererOptions::backend must be auto, cpu, gl or reference, got " +
                          std::to_string(static_cast<int>(backend)));
  }
  if (threads < 0 || threads > 1024) {
    throw InvalidArgument("RendererOptions::threads must be in [0, 1024] (0 = all cores), got " +
                          std::to_string(threads));
  }
  if (!isEnumerator(cpu_isa, kIsaNames)) {
    throw InvalidArgument(
        "RendererOptions::cpu_isa must be auto, avx512, avx2, sse2 or portable, got " +
        std::to_string(static_cast<int>(cpu_isa)));
  }
  if (gl_hypotheses_per_pass < 1 || gl_hypotheses_per_pass > 4096) {
    throw InvalidArgument("RendererOptions::gl_hypotheses_per_pass must be in [1, 4096], got " +
                          std::to_string(gl_hypotheses_per_pass));
  }
  if (!isEnumerator(gl_geometry, kGeometryNames)) {
    throw InvalidArgument("RendererOptions::gl_geometry must be impostors or meshes, got " +
                          std::to_string(static_cast<int>(gl_geometry)));
  }
  if (gl_mesh_segments < 4 || gl_mesh_segments > 256) {
    throw InvalidArgument("RendererOptions::gl_mesh_segments must be in [4, 256], got " +
                          std::to_string(gl_mesh_segments));
  }
}

}  // namespace handtrack
