// Renderer: the backend interface that renders batches of hand hypotheses and compares them
// with the observation, the hot loop of the tracker (paper Sec. 2.3 and 2.5).
//
// Usage per frame: setObservation() once with the frame's ObservationTile, then score() each
// PSO generation. Only three sums per hypothesis come back (Eq. 2): pixel work and reductions
// stay inside the backend. renderDepth() renders the depth map of one hypothesis with any
// camera, for tests, overlays and synthetic data.
//
// Backends are created by createRenderer(): kCpu, "cpu" (multi-threaded analytic ray casting of
// the quadrics, always built), kGl, "gl" (headless EGL + OpenGL 4.3: all hypotheses of a pass
// drawn as instanced ray-cast impostors into a grid of tiles, compare and reduction on the GPU;
// built when HANDTRACK_WITH_GL is ON), kReference, "reference" (naive, for tests), kAuto, "auto"
// (the best one available, see RendererOptions::backend).
// A Renderer is move-only in spirit (held through unique_ptr), owns threads and buffers, and
// must not be used from two threads at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/primitive.hpp>

namespace handtrack {

/// Per-hypothesis sums of Eq. 2 over the tile.
struct HypothesisSums {
  /// Σ min(|o_d − r_d|, d_M) over all tile pixels (r_d = 0 where the hypothesis shows nothing,
  /// o_d = 0 where there is no reading), mm.
  double depth_difference = 0.0;
  /// Σ (o_s ∧ r_m) and Σ (o_s ∨ r_m), pixel counts; r_m(p) = 1 where the hypothesis covers p
  /// and either o_d(p) = 0 or |o_d(p) − r_d(p)| < d_m.
  std::int64_t skin_and_match = 0;
  std::int64_t skin_or_match = 0;
};

/// The pixel-wise compare thresholds of Eq. 2 (mm).
struct CompareThresholds {
  float d_m = 10.0F;  ///< depth agreement for r_m
  float d_M = 40.0F;  ///< clamp of the depth difference
};

/// Produces hypotheses' primitive instances on demand, so a backend can pose each hypothesis on
/// the worker thread that renders it (e.g. HandModel forward kinematics inside the CPU
/// backend's threads). produce() may be called concurrently for different hypotheses.
class HANDTRACK_EXPORT InstanceSource {
 public:
  virtual ~InstanceSource();
  /// Writes the instances of `hypothesis` to out[0 .. primitives_per_hypothesis).
  virtual void produce(std::size_t hypothesis, PrimitiveInstance* out) const = 0;

 protected:
  InstanceSource() = default;
  InstanceSource(const InstanceSource&) = default;
  InstanceSource& operator=(const InstanceSource&) = default;
};

/// Work counters of a backend since creation or the last resetStats(), for benchmarks and the
/// performance notes (docs/performance.md). Backends that do not count report zeros.
struct RendererStats {
  std::int64_t hypotheses = 0;         ///< hypotheses scored
  std::int64_t primitives = 0;         ///< primitive instances prepared
  std::int64_t primitives_culled = 0;  ///< of those, outside the tile (nothing to draw)
  std::int64_t rectangle_pixels = 0;   ///< Σ screen-rectangle areas of the drawn primitives
  std::int64_t pixel_tests = 0;        ///< pixel–primitive intersection tests (vector lanes)
  std::int64_t compared_pixels = 0;    ///< pixels compared with the observation
};

/// The renderer backends (RendererOptions::backend). toString() gives the name used by the CLIs
/// and in JSON outputs ("auto", "cpu", "gl", "reference"); parseRendererBackend() takes it back
/// and throws InvalidArgument listing the valid names otherwise.
enum class RendererBackend { kAuto, kCpu, kGl, kReference };
HANDTRACK_EXPORT std::string toString(RendererBackend backend);
HANDTRACK_EXPORT RendererBackend parseRendererBackend(std::string_view name);

/// Instruction sets of the CPU backend's pixel kernels (RendererOptions::cpu_isa): "auto",
/// "avx512", "avx2", "sse2", "portable"; parse throws InvalidArgument listing them otherwise.
enum class CpuIsa { kAuto, kAvx512, kAvx2, kSse2, kPortable };
HANDTRACK_EXPORT std::string toString(CpuIsa isa);
HANDTRACK_EXPORT CpuIsa parseCpuIsa(std::string_view name);

/// How the GL backend draws primitives (RendererOptions::gl_geometry): "impostors", "meshes";
/// parse throws InvalidArgument listing them otherwise.
enum class GlGeometry { kImpostors, kMeshes };
HANDTRACK_EXPORT std::string toString(GlGeometry geometry);
HANDTRACK_EXPORT GlGeometry parseGlGeometry(std::string_view name);

struct HANDTRACK_EXPORT RendererOptions {
  /// kCpu, kGl, kReference or kAuto. kAuto picks the GL backend on a hardware GPU and the CPU
  /// backend otherwise (llvmpipe is slower than the CPU backend); Renderer::info() says what was
  /// chosen and why, Renderer::name() the backend created. The GL backend honours
  /// HANDTRACK_DISABLE_EGL=1 (for tests): it then behaves as if the machine had no EGL.
  RendererBackend backend = RendererBackend::kAuto;
  /// Worker threads of the CPU backend; 0 = the hardware's concurrency.
  int threads = 0;
  /// Instruction set of the CPU backend's pixel kernels: kAuto (the widest this CPU runs),
  /// kAvx512, kAvx2, kSse2 (x86-64 builds) or kPortable (no intrinsics; every build, the only
  /// one off x86-64). Naming one this CPU lacks, or this build has not, is a RuntimeError at
  /// createRenderer().
  CpuIsa cpu_isa = CpuIsa::kAuto;
  /// Hypotheses the GL backend renders per pass, one tile each, in [1, 4096]; larger batches
  /// take several passes. Fewer when the grid of tiles would exceed the GPU's largest render
  /// target. Results do not depend on it.
  int gl_hypotheses_per_pass = 64;
  /// How the GL backend draws primitives: kImpostors (screen quads ray-casting the exact
  /// quadrics, the default: the CPU backend's depths to 0.0002 mm) or kMeshes (the paper's
  /// instanced unit sphere and cylinder, tessellated with gl_mesh_segments segments around;
  /// depths and silhouettes are then those of the polygons, which the conformance bounds do not
  /// promise). docs/performance.md compares the two.
  GlGeometry gl_geometry = GlGeometry::kImpostors;
  /// Segments around each mesh primitive (the sphere has half as many rings), in [4, 256].
  int gl_mesh_segments = 16;

  /// Throws InvalidArgument naming the bad option (an enum field holding a value outside its
  /// enumerators included).
  void validate() const;
};

class Renderer;

/// Creates a renderer (kCpu, kGl, kAuto, or kReference: a deliberately naive scalar backend
/// without culling, for tests and benchmark ratios); throws InvalidArgument for bad options,
/// RuntimeError when a named backend is not available here (with the reason).
HANDTRACK_EXPORT std::unique_ptr<Renderer> createRenderer(const RendererOptions& options = {});

/// Keeps a renderer's per-thread state (the GL backend's context) bound to the thread that
/// called Renderer::bindThread() until it is destroyed or reset(). Rules: release it on that
/// same thread, before the renderer is destroyed, and in the reverse order of making when
/// bindings nest (as scoped objects do). Move-constructible, not assignable (assigning a new
/// binding over a held one would make the new one before releasing the old, out of order); a
/// default-constructed or moved-from binding holds nothing.
class HANDTRACK_EXPORT RendererBinding {
 public:
  /// What a backend keeps bound; its destructor releases it.
  class HANDTRACK_EXPORT State {
   public:
    virtual ~State();
  };

  RendererBinding() noexcept;
  explicit RendererBinding(std::unique_ptr<State> state) noexcept;
  RendererBinding(RendererBinding&&) noexcept;
  RendererBinding& operator=(RendererBinding&&) = delete;
  RendererBinding(const RendererBinding&) = delete;
  RendererBinding& operator=(const RendererBinding&) = delete;
  ~RendererBinding();

  /// Releases the binding now (nothing if it holds none).
  void reset() noexcept;
  /// Whether it holds anything (backends without per-thread state return empty bindings).
  bool active() const noexcept { return state_ != nullptr; }

 private:
  std::unique_ptr<State> state_;
};

/// Threads: one thread at a time per renderer (the CPU backend fans each call out to its own pool,
/// the GL backend makes its context current per call or per bindThread()); distinct renderers may
/// be used concurrently, and results do not depend on the CPU backend's thread count.
///
/// The public functions are not virtual: each checks its arguments here, once for every backend,
/// and then calls the private virtual a backend implements (doScore(), doScoreFromSource(),
/// doSetObservation(), doRenderDepth(), ...), which may assume them valid. docs/architecture.md
/// ("Renderer backends") says how a backend plugs in.
class HANDTRACK_EXPORT Renderer {
 public:
  virtual ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// The backend created (never kAuto: "auto" resolves to a concrete backend at creation).
  RendererBackend backend() const;
  /// Backend name, toString(backend()): "cpu", "gl" or "reference".
  std::string name() const;
  /// Human-readable description: backend, threads / device, instruction set; for a renderer
  /// created with backend kAuto, ending in "[auto: <name> backend because <reason>]".
  std::string info() const;

  /// Sets the frame's observation tile and compare thresholds; the tile is copied. Throws
  /// InvalidArgument for an invalid tile (ObservationTile::validate()) or thresholds (d_m, d_M
  /// must be finite and > 0), leaving the previous observation, if any, in place.
  void setObservation(const ObservationTile& tile, const CompareThresholds& thresholds);

  /// Renders `count` hypotheses of `primitives_per_hypothesis` consecutive instances each (the
  /// layout HandModel::forwardKinematics writes) with the tile camera and writes their sums to
  /// out[0 .. count). Every backend checks the same things, in this order, each an
  /// InvalidArgument naming the problem: an observation must have been set (also for count 0);
  /// count 0 then does nothing (primitives and out may be null); otherwise out and primitives
  /// must not be null, primitives_per_hypothesis must be > 0 and every instance valid (finite
  /// transform, known type, sizes finite and > 0; the message names the instance's index).
  void score(const PrimitiveInstance* primitives, std::size_t primitives_per_hypothesis,
             std::size_t count, HypothesisSums* out);

  /// Same as score() with the instances of hypothesis h taken from source.produce(h, ...), and
  /// the same checks (the instances once produced). Backends produce all of them first into a
  /// buffer of the renderer; the CPU backend produces each hypothesis on the thread that renders
  /// it. Exceptions from produce() propagate.
  void score(const InstanceSource& source, std::size_t primitives_per_hypothesis, std::size_t count,
             HypothesisSums* out);

  /// Counters of the work done (see RendererStats); not to be called during score().
  RendererStats stats() const;
  void resetStats();

  /// Binds what the backend needs on the calling thread until the returned binding is released,
  /// so that the calls made meanwhile on this thread skip binding and releasing it each time.
  /// Every call works without one: the GL backend then makes its context current and releases
  /// it again in each call (two eglMakeCurrent per PSO generation, ~50 per tracked frame).
  /// Tracker::track() and PoseInitializer::estimate() hold one for their whole call; hold one
  /// across your own loop of setObservation() / score() calls. While a binding is held the
  /// renderer belongs to that thread: a call from another thread throws RuntimeError (GL).
  /// The CPU and reference backends have nothing to bind and return an empty binding.
  RendererBinding bindThread();

  /// Depth (mm, 0 = no surface; nearest surface wins) of `count` instances seen by `camera`,
  /// written row-major to depth_out[0 .. width × height). Throws InvalidArgument for an invalid
  /// camera, a null depth_out, null primitives with count > 0 or an invalid instance.
  void renderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* primitives,
                   std::size_t count, float* depth_out);

 protected:
  /// `backend`: the concrete backend the subclass implements (not kAuto).
  explicit Renderer(RendererBackend backend);

 private:
  // What each backend implements; called only with the arguments checked as documented above.
  virtual std::string doInfo() const = 0;
  virtual void doSetObservation(const ObservationTile& tile,
                                const CompareThresholds& thresholds) = 0;
  // count > 0, an observation set, primitives and out non-null, per_hypothesis > 0, every
  // instance valid.
  virtual void doScore(const PrimitiveInstance* primitives, std::size_t primitives_per_hypothesis,
                       std::size_t count, HypothesisSums* out) = 0;
  // Same preconditions, the instances not yet produced (nor checked). The default produces them
  // all into the renderer's buffer, checks them and calls doScore(); an override must check each
  // instance it produces (render::validateInstance) before rendering it.
  virtual void doScoreFromSource(const InstanceSource& source,
                                 std::size_t primitives_per_hypothesis, std::size_t count,
                                 HypothesisSums* out);
  virtual RendererStats doStats() const { return {}; }
  virtual void doResetStats() {}
  virtual RendererBinding doBindThread();
  virtual void doRenderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* primitives,
                             std::size_t count, float* depth_out) = 0;

  // createRenderer() records why "auto" chose the backend (shown by info()).
  friend std::unique_ptr<Renderer> createRenderer(const RendererOptions& options);
  void setAutoReason(std::string reason);

  struct State;  // the base's own state (src/render/renderer.cpp)
  std::unique_ptr<State> state_;
};

/// Names of the backends compiled into this build, in toString() spelling and registry order:
/// {"cpu", "gl", "reference"}, or {"cpu", "reference"} without the GL backend. A backend built
/// may still fail to start on this machine (GL without EGL): createRenderer() then says why.
HANDTRACK_EXPORT std::vector<std::string> availableRenderers();

}  // namespace handtrack
