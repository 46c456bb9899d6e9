#include "render/cpu/cpu_renderer.hpp"

#include <handtrack/errors.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <thread>
#include <vector>

#include "render/cpu/kernel.hpp"
#include "render/cpu/thread_pool.hpp"
#include "render/observation_layout.hpp"
#include "render/prepare.hpp"

namespace handtrack::cpu {

namespace {

// Padding per row: the widest vector, so a vector starting at any pixel of a row stays in it.
constexpr int kPad = 16;
constexpr int kBandRows = 16;  // rows per task of renderDepth

// Every kernel cpu_isa names, widest first: kAuto takes the first this CPU runs. The portable
// one (no intrinsics) is built on every architecture and runs on every CPU.
constexpr CpuIsa kIsas[] = {CpuIsa::kAvx512, CpuIsa::kAvx2, CpuIsa::kSse2, CpuIsa::kPortable};

bool cpuHas(CpuIsa isa) {
  if (isa == CpuIsa::kPortable) return true;
#if defined(HANDTRACK_HAVE_X86_KERNELS) && defined(__GNUC__)
  __builtin_cpu_init();
  if (isa == CpuIsa::kAvx512) {
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  }
  if (isa == CpuIsa::kAvx2) {
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }
  return isa == CpuIsa::kSse2;
#else
  return false;  // the x86 kernels are not built for this architecture
#endif
}

const KernelTable* tableFor(CpuIsa isa) {
#ifdef HANDTRACK_HAVE_X86_KERNELS
  if (isa == CpuIsa::kAvx512) return &avx512::kTable;
  if (isa == CpuIsa::kAvx2) return &avx2::kTable;
  if (isa == CpuIsa::kSse2) return &sse2::kTable;
#endif
  if (isa == CpuIsa::kPortable) return &portable::kTable;
  return nullptr;
}

// `wanted` is an enumerator (RendererOptions::validate()).
const KernelTable* chooseKernel(CpuIsa wanted) {
  if (wanted == CpuIsa::kAuto) {
    for (const CpuIsa isa : kIsas) {
      if (cpuHas(isa)) return tableFor(isa);
    }
    return &portable::kTable;  // not reached: the portable kernels run everywhere
  }
  const KernelTable* t = cpuHas(wanted) ? tableFor(wanted) : nullptr;
  if (t == nullptr) {
    throw RuntimeError("CPU renderer: cpu_isa '" + toString(wanted) +
                       "' was asked for but this CPU lacks it (it runs: " + supportedIsas() +
                       "); use cpu_isa = auto");
  }
  return t;
}

class CpuRenderer final : public Renderer {
 public:
  CpuRenderer(const KernelTable* kernel, int threads)
      : Renderer(RendererBackend::kCpu), kernel_(kernel), pool_(threads) {
    scratch_.resize(static_cast<std::size_t>(pool_.threads()));
  }

 private:
  std::string doInfo() const override {
    std::ostringstream s;
    s << "cpu: analytic ray casting, " << pool_.threads() << " thread(s), " << kernel_->name
      << " kernels (" << kernel_->lanes << " lanes)";
    return s.str();
  }

  void doSetObservation(const ObservationTile& tile, const CompareThresholds& thresholds) override {
    obs_.assign(tile, thresholds, kPad);
    camera_ = render::kernelCamera(obs_.camera);
  }

  // The base has checked the instances of this path.
  void doScore(const PrimitiveInstance* prims, std::size_t per_hypothesis, std::size_t count,
               HypothesisSums* out) override {
    scoreImpl(per_hypothesis, count, out, [&](std::size_t h, std::vector<PrimitiveInstance>&) {
      return prims + h * per_hypothesis;
    });
  }

  // Each hypothesis is produced, and its instances checked, on the worker that renders it.
  void doScoreFromSource(const InstanceSource& source, std::size_t per_hypothesis,
                         std::size_t count, HypothesisSums* out) override {
    scoreImpl(per_hypothesis, count, out, [&](std::size_t h, std::vector<PrimitiveInstance>& buf) {
      if (buf.size() < per_hypothesis) buf.resize(per_hypothesis);
      source.produce(h, buf.data());
      for (std::size_t i = 0; i < per_hypothesis; ++i) {
        render::validateInstance(buf[i], h * per_hypothesis + i);
      }
      return static_cast<const PrimitiveInstance*>(buf.data());
    });
  }

  RendererStats doStats() const override {
    RendererStats total;
    for (const Scratch& s : scratch_) {
      total.hypotheses += s.stats.hypotheses;
      total.primitives += s.stats.primitives;
      total.primitives_culled += s.stats.primitives_culled;
      total.rectangle_pixels += s.stats.rectangle_pixels;
      total.pixel_tests += s.stats.pixel_tests;
      total.compared_pixels += s.stats.compared_pixels;
    }
    return total;
  }

  void doResetStats() override {
    for (Scratch& s : scratch_) s.stats = {};
  }

  void doRenderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* prims,
                     std::size_t count, float* depth_out) override {
    const int w = camera.width, h = camera.height, stride = w + kPad;
    prepared_.resize(count);
    if (count > 0) {
      kernel_->prepare(prims, static_cast<int>(count), render::kernelCamera(camera),
                       prepared_.data());
    }
    depth_.resize(static_cast<std::size_t>(stride) * static_cast<std::size_t>(h));
    const std::size_t bands = static_cast<std::size_t>((h + kBandRows - 1) / kBandRows);
    pool_.parallelFor(bands, [&](std::size_t b, int) {
      const PixelRect band{0, static_cast<int>(b) * kBandRows, w - 1,
                           std::min(h, static_cast<int>(b + 1) * kBandRows) - 1};
      kernel_->clear(depth_.data(), stride, band);
      std::int64_t ignored = 0;
      kernel_->rasterize(prepared_.data(), static_cast<int>(count), depth_.data(), stride, band,
                         &ignored);
      for (int y = band.y0; y <= band.y1; ++y) {
        for (int x = 0; x < w; ++x) {
          const float z = depth_[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) +
                                 static_cast<std::size_t>(x)];
          depth_out[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                    static_cast<std::size_t>(x)] = std::isfinite(z) ? z : 0.0F;
        }
      }
    });
  }

  struct Scratch {
    std::vector<float> zbuf;
    std::vector<PreparedPrimitive> prims;
    std::vector<PrimitiveInstance> instances;
    RendererStats stats;  // this worker's share
    char pad[64]{};       // keep workers' counters on separate cache lines
  };

  // Scores `count` hypotheses whose (valid) instances `get(h, scratch)` returns, each
  // hypothesis wholly on one worker (so the sums do not depend on the thread count).
  template <typename Get>
  void scoreImpl(std::size_t per_hypothesis, std::size_t count, HypothesisSums* out, Get&& get) {
    const std::size_t zsize =
        static_cast<std::size_t>(obs_.stride) * static_cast<std::size_t>(obs_.camera.height);
    const cpu::KernelObservation view = obs_.view();
    const PixelRect tile{0, 0, obs_.camera.width - 1, obs_.camera.height - 1};
    // Size every worker's buffers here, on the calling thread: a worker that happened to get
    // no hypothesis in an earlier call must not allocate later (no allocation once warm).
    for (Scratch& s : scratch_) {
      if (s.zbuf.size() < zsize) s.zbuf.resize(zsize);
      if (s.prims.size() < per_hypothesis) s.prims.resize(per_hypothesis);
      if (s.instances.size() < per_hypothesis) s.instances.resize(per_hypothesis);
    }
    pool_.parallelFor(count, [&](std::size_t h, int worker) {
      Scratch& s = scratch_[static_cast<std::size_t>(worker)];
      const PrimitiveInstance* prims = get(h, s.instances);
      // Prepare (culling rectangles included) and find the union of what the hypothesis covers.
      kernel_->prepare(prims, static_cast<int>(per_hypothesis), camera_, s.prims.data());
      PixelRect u{tile.x1 + 1, tile.y1 + 1, -1, -1};
      int n = 0;
      s.stats.hypotheses += 1;
      s.stats.primitives += static_cast<std::int64_t>(per_hypothesis);
      for (std::size_t i = 0; i < per_hypothesis; ++i) {
        const PixelRect& r = s.prims[i].rect;
        if (r.x1 < r.x0 || r.y1 < r.y0) {
          s.stats.primitives_culled += 1;
          continue;
        }
        s.stats.rectangle_pixels += static_cast<std::int64_t>(r.x1 - r.x0 + 1) * (r.y1 - r.y0 + 1);
        u.x0 = std::min(u.x0, r.x0);
        u.y0 = std::min(u.y0, r.y0);
        u.x1 = std::max(u.x1, r.x1);
        u.y1 = std::max(u.y1, r.y1);
        ++n;
      }
      CompareSums sums{0.0, 0, 0};
      if (n > 0) {
        kernel_->clear(s.zbuf.data(), obs_.stride, u);
        kernel_->rasterize(s.prims.data(), static_cast<int>(per_hypothesis), s.zbuf.data(),
                           obs_.stride, u, &s.stats.pixel_tests);
        kernel_->compare(s.zbuf.data(), view, u, &sums);
        s.stats.compared_pixels += static_cast<std::int64_t>(u.x1 - u.x0 + 1) * (u.y1 - u.y0 + 1);
      }
      out[h].depth_difference = obs_.base_depth + sums.depth_delta;
      out[h].skin_and_match = sums.and_count;
      out[h].skin_or_match = obs_.base_skin + sums.or_extra;
    });
  }

  const KernelTable* kernel_;
  ThreadPool pool_;
  render::PaddedObservation obs_;
  KernelCamera camera_{};
  std::vector<Scratch> scratch_;
  std::vector<PreparedPrimitive> prepared_;
  std::vector<float> depth_;
};

}  // namespace

std::string supportedIsas() {
  std::string s;
  for (const CpuIsa isa : kIsas) {
    if (cpuHas(isa)) s += (s.empty() ? "" : ", ") + toString(isa);
  }
  return s;
}

std::unique_ptr<Renderer> createCpuRenderer(const RendererOptions& options) {
  const KernelTable* kernel = chooseKernel(options.cpu_isa);
  int threads = options.threads;
  if (threads == 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  return std::make_unique<CpuRenderer>(kernel, threads);
}

}  // namespace handtrack::cpu
