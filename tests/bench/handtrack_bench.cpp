// handtrack_bench: how many tracker frames of P particles × G generations the renderer scores
// per second. Each frame has its own ground-truth pose (seeded random articulation and
// orientation); its observation tile is rendered exactly from that pose; each generation scores
// P seeded perturbations of it, as a PSO generation near convergence would.
//
// Prints a table (one row per variant) and, last, one line of JSON with the figures of the
// main variant, the same for every backend (--backend cpu, gl, reference or auto). The
// deliberately naive reference backend is timed in the same run on a few generations so the
// speed-up is a ratio measured on the same machine at the same moment.
//
// --mode track times the whole tracking loop on the synthetic sequence; --mode soak runs the
// long reliability soak (soak.hpp, docs/reliability_soak.md): exits from the view, occlusion,
// corrupt frames, allocations per frame and resident memory, with its own pass/fail checks.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <handtrack/handtrack.hpp>

#include "../support/test_support.hpp"
#include "soak.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace handtrack;

struct Frame {
  HandPose truth;
  ObservationTile tile;              // rendered from truth by the CPU backend (exact)
  std::vector<HandPose> hypotheses;  // G × P
};

std::vector<Frame> makeFrames(const HandModel& model, Renderer& renderer, int frames, int tile,
                              int particles, int generations, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Frame> out;
  for (int f = 0; f < frames; ++f) {
    HandPose gt = model.defaultPose();
    for (int i = HandPose::kFirstFingerAngle; i < HandPose::kNumParameters; ++i) {
      gt[i] = std::uniform_real_distribution<double>(model.bounds().lower[i],
                                                     model.bounds().upper[i])(rng);
    }
    // Mostly palm-on views (as in tracking), with random tilt.
    const Eigen::Quaterniond q =
        Eigen::Quaterniond::Identity() *
        Eigen::Quaterniond(Eigen::AngleAxisd(0.6 * g(rng), Eigen::Vector3d::UnitX())) *
        Eigen::Quaterniond(Eigen::AngleAxisd(0.6 * g(rng), Eigen::Vector3d::UnitY())) *
        Eigen::Quaterniond(Eigen::AngleAxisd(0.6 * g(rng), Eigen::Vector3d::UnitZ()));
    gt.setOrientation(q);
    gt.setPosition(Eigen::Vector3d(30 * g(rng), 30 * g(rng), 500 + 50 * g(rng)));
    Frame fr;
    fr.truth = gt;
    fr.tile.camera = CameraIntrinsics::kinectV1().tileCamera(
        test::roiAround(model, gt, CameraIntrinsics::kinectV1(), 20.0), tile, tile);
    fr.tile.depth.resize(static_cast<std::size_t>(tile * tile));
    const auto prims = model.primitives(gt);
    renderer.renderDepth(fr.tile.camera, prims.data(), prims.size(), fr.tile.depth.data());
    fr.tile.skin.resize(fr.tile.depth.size());
    for (std::size_t i = 0; i < fr.tile.depth.size(); ++i)
      fr.tile.skin[i] = fr.tile.depth[i] > 0 ? 1 : 0;
    for (int h = 0; h < particles * generations; ++h) {
      HandPose p = gt;
      for (int i = 0; i < 3; ++i) p[i] += 10.0 * g(rng);
      for (int i = 3; i < 7; ++i) p[i] += 0.1 * g(rng);
      for (int i = 7; i < HandPose::kNumParameters; ++i) p[i] += 0.1 * g(rng);
      fr.hypotheses.push_back(model.clamp(p));
    }
    out.push_back(std::move(fr));
  }
  return out;
}

struct Result {
  std::string variant;
  double ms_per_generation;  // median
  double fps;                // median frames per second
  double p10_ms_frame, p90_ms_frame;
  std::size_t frames;
};

// The medians and deciles of per-frame times (ms) of `generations` generations each.
Result summarize(const std::string& variant, const std::vector<double>& frame_ms, int generations) {
  const double med = eval::percentile(frame_ms, 0.5);
  return {variant,
          med / generations,
          1000.0 / med,
          eval::percentile(frame_ms, 0.1),
          eval::percentile(frame_ms, 0.9),
          frame_ms.size()};
}

int threadsUsed(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
}

// The fields of the JSON line that every mode and backend prints.
nlohmann::json jsonLine(const Renderer& renderer, const char* mode, int tile, int particles,
                        int generations, int threads, const Result& timing) {
  nlohmann::json j;
  j["backend"] = renderer.name();
  j["renderer"] = renderer.info();
  j["mode"] = mode;
  j["tile"] = tile;
  j["particles"] = particles;
  j["generations"] = generations;
  j["threads"] = threadsUsed(threads);
  j["frames"] = timing.frames;
  j["ms_per_generation"] = timing.ms_per_generation;
  j["fps"] = timing.fps;
  j["p10_ms_per_frame"] = timing.p10_ms_frame;
  j["p90_ms_per_frame"] = timing.p90_ms_frame;
  return j;
}

// Times whole frames: set the observation, then G evaluations of P poses each. Each frame holds
// one Renderer::bindThread() binding, as Tracker::track() does, unless bind_per_frame is false
// (then every call binds and releases the backend's thread state itself).
Result timeFrames(const std::string& variant, const HandModel& model, Renderer& renderer,
                  const std::vector<Frame>& frames, int particles, int generations, int repeats,
                  bool bind_per_frame = true) {
  Objective objective(model, renderer);
  std::vector<double> energies(static_cast<std::size_t>(particles));
  std::vector<double> frame_ms;
  // One untimed frame first: shaders compile and buffers grow on first use, not per variant.
  objective.setObservation(frames.front().tile);
  objective.evaluate(frames.front().hypotheses.data(), static_cast<std::size_t>(particles),
                     energies.data());
  for (int rep = 0; rep < repeats; ++rep) {
    for (const Frame& f : frames) {
      const auto t0 = Clock::now();
      const RendererBinding binding = bind_per_frame ? renderer.bindThread() : RendererBinding();
      objective.setObservation(f.tile);
      for (int g = 0; g < generations; ++g) {
        objective.evaluate(f.hypotheses.data() + static_cast<std::size_t>(g * particles),
                           static_cast<std::size_t>(particles), energies.data());
      }
      frame_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  }
  return summarize(variant, frame_ms, generations);
}

// --mode track: the whole tracking loop (tile resampling, P×G hypotheses, result) on the
// default synthetic sequence, started at its first ground truth; frames are rendered outside
// the timed region.
int runTrack(const RendererOptions& renderer, int tile, int particles, int generations, int frames,
             unsigned seed) {
  const HandModel model;
  TrackerOptions opts;
  opts.particles = particles;
  opts.generations = generations;
  opts.tile_size = tile;
  opts.renderer = renderer;
  const int threads = renderer.threads;
  opts.seed = seed;
  opts.auto_initialize = false;  // the tracking loop alone, started at the ground truth
  Tracker tracker(model, opts);
  std::cerr << "renderer: " << tracker.renderer().info() << "\n";
  auto frame_renderer = createRenderer();
  synth::SyntheticSequence sequence(model, *frame_renderer);
  const int n = std::min(frames, sequence.size());
  tracker.reset(sequence.groundTruth(0));
  synth::SyntheticFrame frame;
  std::vector<double> ms, errors;
  for (int i = 0; i < n; ++i) {
    sequence.frame(i, frame);
    const auto t0 = Clock::now();
    const TrackResult r = tracker.track(frame.observation);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    errors.push_back(eval::phalanxEndpointError(model, r.pose, frame.truth));
  }
  const eval::SequenceError e = eval::summarize(errors);
  const Result t = summarize(tracker.renderer().info(), ms, generations);
  std::printf("%-72s %12s %10s %12s %12s %10s\n", "variant (track)", "ms/gen(med)", "fps(med)",
              "p10 ms/frame", "p90 ms/frame", "delta(mm)");
  std::printf("%-72s %12.3f %10.1f %12.2f %12.2f %10.2f\n", t.variant.c_str(), t.ms_per_generation,
              t.fps, t.p10_ms_frame, t.p90_ms_frame, e.mean);
  nlohmann::json j =
      jsonLine(tracker.renderer(), "track", tile, particles, generations, threads, t);
  j["delta_mean_mm"] = e.mean;
  j["delta_median_mm"] = e.median;
  j["delta_p90_mm"] = e.p90;
  j["delta_max_mm"] = e.max;
  std::cout << j.dump() << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Benchmark the renderer + objective on tracker-sized batches"};
  std::string backend = "cpu";
  std::string isa = "auto";
  std::string gl_geometry = "impostors";
  int gl_mesh_segments = 16;
  int tile = 64, particles = 64, generations = 25, threads = 0, frames = 0, repeats = 3;
  int reference_generations = 2;
  unsigned seed = 1;
  bool compare_isas = true;
  std::string mode = "objective";
  bench::SoakOptions soak;
  std::string soak_camera = "640x480";
  app.add_option("--mode", mode,
                 "objective: score P x G hypotheses per frame around ground truths; track: the "
                 "whole tracking loop on the default synthetic sequence; soak: the long "
                 "reliability run (exits, occlusion, corrupt frames, allocations, memory)")
      ->check(CLI::IsMember({"objective", "track", "soak"}))
      ->capture_default_str();
  app.add_option("--backend", backend, "Renderer backend: cpu, gl, reference, auto")
      ->check(CLI::IsMember({"cpu", "gl", "reference", "auto"}))
      ->capture_default_str();
  app.add_option("--cpu-isa", isa, "CPU kernels: auto, avx512, avx2, sse2, portable")
      ->capture_default_str();
  app.add_option("--gl-geometry", gl_geometry, "GL backend primitives: impostors or meshes")
      ->check(CLI::IsMember({"impostors", "meshes"}))
      ->capture_default_str();
  app.add_option("--gl-mesh-segments", gl_mesh_segments,
                 "Segments around each mesh primitive (--gl-geometry meshes)")
      ->check(CLI::Range(4, 256))
      ->capture_default_str();
  app.add_option("--tile", tile, "Tile size (pixels per side)")
      ->check(CLI::Range(8, 1024))
      ->capture_default_str();
  app.add_option("--particles", particles, "Particles (hypotheses per generation)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--generations", generations, "Generations per frame")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--threads", threads, "Renderer threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--frames", frames,
                 "Distinct frames (objective: ground-truth poses, default 20; track: sequence "
                 "frames, default 360; soak: frames of the run, default 10000)")
      ->check(CLI::Range(1, 10000000));
  app.add_option("--report-every", soak.report_every,
                 "soak: a table row (and an --output record) every K frames")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  app.add_option("--output", soak.output,
                 "soak: write the per-interval figures to this file (JSON Lines; CSV if it ends "
                 "in .csv)");
  app.add_option("--warmup", soak.warmup,
                 "soak: frames before the steady state and the resident-memory baseline")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  app.add_option("--camera", soak_camera, "soak: camera size, 640x480 or 320x240 (the same halved)")
      ->check(CLI::IsMember({"640x480", "320x240"}))
      ->capture_default_str();
  app.add_option("--max-rss-growth-kb", soak.max_rss_growth_kb,
                 "soak: fail when resident memory grows by this much after the warm-up")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--trace-allocations", soak.trace_allocations,
                 "soak: print the call stacks of the first N allocations in steady-state frames")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--repeats", repeats, "Passes over the frames")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--reference-generations", reference_generations,
                 "Generations of one frame to time the naive reference on (0 = skip)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_option("--seed", seed, "Seed of the poses")->capture_default_str();
  app.add_flag("!--no-isa-comparison", compare_isas,
               "Do not also time the narrower instruction sets");
  CLI11_PARSE(app, argc, argv);

  try {
    RendererOptions opts;
    opts.backend = parseRendererBackend(backend);
    opts.cpu_isa = parseCpuIsa(isa);
    opts.threads = threads;
    opts.gl_geometry = parseGlGeometry(gl_geometry);
    opts.gl_mesh_segments = gl_mesh_segments;
    if (mode == "soak") {
      soak.frames = frames > 0 ? frames : 10000;
      soak.seed = seed;
      soak.threads = threads;
      soak.width = soak_camera == "320x240" ? 320 : 640;
      soak.height = soak_camera == "320x240" ? 240 : 480;
      return bench::runSoak(soak);
    }
    if (mode == "track") {
      return runTrack(opts, tile, particles, generations, frames > 0 ? frames : 360, seed);
    }
    if (frames == 0) frames = 20;
    const HandModel model;
    auto renderer = createRenderer(opts);
    std::cerr << "renderer: " << renderer->info() << "\n";
    RendererOptions cpu_options;
    cpu_options.backend = RendererBackend::kCpu;
    auto cpu_renderer = createRenderer(cpu_options);
    const auto data = makeFrames(model, *cpu_renderer, frames, tile, particles, generations, seed);

    std::vector<Result> results;
    renderer->resetStats();
    results.push_back(
        timeFrames(renderer->info(), model, *renderer, data, particles, generations, repeats));
    const RendererStats stats = renderer->stats();

    // The exact-footprint limit: pixels each primitive really covers, from rendering every
    // primitive of the first generation of the first frame alone (with the CPU backend: it is a
    // property of the poses, and thousands of tiny renders are what a GPU backend is worst at).
    double footprint = 0.0;
    {
      Renderer& counter = *cpu_renderer;
      const Frame& f = data.front();
      std::vector<PrimitiveInstance> prims(static_cast<std::size_t>(particles) *
                                           HandModel::kNumPrimitives);
      model.computePrimitives(f.hypotheses.data(), static_cast<std::size_t>(particles),
                              prims.data());
      std::vector<float> depth(f.tile.depth.size());
      for (const PrimitiveInstance& p : prims) {
        counter.renderDepth(f.tile.camera, &p, 1, depth.data());
        for (float d : depth) footprint += d > 0.0F ? 1.0 : 0.0;
      }
      footprint /= particles;
    }
    // The GL backend binds its context to the thread: once per frame (the main variant, as the
    // Tracker does) or twice per call, ~50 eglMakeCurrent per frame (Renderer::bindThread()).
    double fps_binding_per_call = 0.0;
    if (renderer->name() == "gl") {
      results.push_back(timeFrames(renderer->info() + " [binding per call]", model, *renderer, data,
                                   particles, generations, repeats, false));
      fps_binding_per_call = results.back().fps;
    }
    if (compare_isas && renderer->name() == "cpu" && isa == "auto") {
      for (const CpuIsa other : {CpuIsa::kAvx2, CpuIsa::kSse2}) {
        RendererOptions o = opts;
        o.cpu_isa = other;
        try {
          auto r = createRenderer(o);
          if (r->info() == renderer->info()) continue;
          results.push_back(
              timeFrames(r->info(), model, *r, data, particles, generations, repeats));
        } catch (const RuntimeError&) {
          // not on this CPU
        }
      }
    }
    double reference_ms_per_generation = 0.0;
    if (reference_generations > 0) {
      RendererOptions o;
      o.backend = RendererBackend::kReference;
      auto ref = createRenderer(o);
      const auto one = std::vector<Frame>(data.begin(), data.begin() + 1);
      const int g = std::min(reference_generations, generations);
      const Result r = timeFrames(ref->info(), model, *ref, one, particles, g, 1);
      reference_ms_per_generation = r.ms_per_generation;
      Result scaled = r;
      scaled.fps = 1000.0 / (r.ms_per_generation * generations);
      results.push_back(scaled);
    }

    // The backend's depth of each frame's true pose against the CPU backend's (the observation):
    // zero for the CPU backend, float rounding for the impostors, the polygons' error for meshes.
    std::vector<double> depth_errors;
    std::int64_t tile_pixels = 0, coverage_disagreements = 0;
    for (const Frame& f : data) {
      const auto prims = model.primitives(f.truth);
      std::vector<float> depth(f.tile.depth.size());
      renderer->renderDepth(f.tile.camera, prims.data(), prims.size(), depth.data());
      for (std::size_t p = 0; p < depth.size(); ++p) {
        const bool mine = depth[p] > 0.0F, cpu = f.tile.depth[p] > 0.0F;
        coverage_disagreements += mine != cpu;
        if (mine && cpu)
          depth_errors.push_back(static_cast<double>(std::fabs(depth[p] - f.tile.depth[p])));
      }
      tile_pixels += static_cast<std::int64_t>(depth.size());
    }
    const double coverage_agreement =
        1.0 - static_cast<double>(coverage_disagreements) / static_cast<double>(tile_pixels);
    const double depth_p95 = depth_errors.empty() ? 0.0 : eval::percentile(depth_errors, 0.95);
    const double depth_max =
        depth_errors.empty() ? 0.0 : *std::max_element(depth_errors.begin(), depth_errors.end());

    std::printf("%-72s %12s %10s %12s %12s\n", "variant", "ms/gen(med)", "fps(med)", "p10 ms/frame",
                "p90 ms/frame");
    for (const auto& r : results) {
      std::printf("%-72s %12.3f %10.1f %12.2f %12.2f\n", r.variant.c_str(), r.ms_per_generation,
                  r.fps, r.p10_ms_frame, r.p90_ms_frame);
    }
    const Result& main = results.front();
    const double hyps = static_cast<double>(std::max<std::int64_t>(stats.hypotheses, 1));
    const double tests_per_hyp = static_cast<double>(stats.pixel_tests) / hyps;
    const double rect_per_hyp = static_cast<double>(stats.rectangle_pixels) / hyps;
    const double compared_per_hyp = static_cast<double>(stats.compared_pixels) / hyps;
    const double culled = static_cast<double>(stats.primitives_culled) /
                          static_cast<double>(std::max<std::int64_t>(stats.primitives, 1));
    if (stats.hypotheses > 0 && stats.pixel_tests > 0) {
      const int used_threads = threadsUsed(threads);
      std::printf(
          "\nwork per hypothesis (%s): %.0f pixel tests (vector lanes), %.0f px in primitive "
          "rectangles, %.0f px exact footprint (sum over primitives), %.0f px compared; "
          "%.1f%% of primitives culled; %.2f ns per pixel test per thread\n",
          renderer->name().c_str(), tests_per_hyp, rect_per_hyp, footprint, compared_per_hyp,
          100.0 * culled,
          main.ms_per_generation * 1e6 * used_threads / (tests_per_hyp * particles));
    }
    std::printf(
        "\ndepth of the true poses against the CPU backend (%s): coverage agrees on %.4f%% of "
        "tile pixels, depth differs by %.4f mm (p95) and %.4f mm (max) where both cover\n",
        renderer->name().c_str(), 100.0 * coverage_agreement, depth_p95, depth_max);
    nlohmann::json j =
        jsonLine(*renderer, "objective", tile, particles, generations, threads, main);
    j["coverage_agreement_vs_cpu"] = coverage_agreement;
    j["depth_vs_cpu_p95_mm"] = depth_p95;
    j["depth_vs_cpu_max_mm"] = depth_max;
    // Backends that do not count pixel tests (the GL backend: that work is on the GPU) leave
    // those two figures out.
    if (stats.hypotheses > 0 && stats.pixel_tests > 0) {
      j["pixel_tests_per_hypothesis"] = tests_per_hyp;
      j["rectangle_pixels_per_hypothesis"] = rect_per_hyp;
    }
    j["footprint_pixels_per_hypothesis"] = footprint;
    if (fps_binding_per_call > 0.0) j["fps_binding_per_call"] = fps_binding_per_call;
    if (stats.hypotheses > 0) j["compared_pixels_per_hypothesis"] = compared_per_hyp;
    if (reference_generations > 0) {
      j["reference_ms_per_generation"] = reference_ms_per_generation;
      j["speedup_vs_reference"] = reference_ms_per_generation / main.ms_per_generation;
    }
    std::cout << j.dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "handtrack_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
