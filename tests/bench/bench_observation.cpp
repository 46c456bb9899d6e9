// Benchmarks of the observation stage, and of the overlay the examples draw of each fit, on
// 640 × 480 frames (Google Benchmark; medians with
// --benchmark_repetitions=N --benchmark_report_aggregates_only=true). docs/performance.md quotes
// the figures.
//  - The skin benchmarks (BM_SkinDetect; BM_BuildObservation*, with SegmentationMethod::kSkin)
//    and BM_DrawOverlay use the synthetic sequence's frame 0 (a hand at 0.5 m over a checkered
//    background) with a 16-bit depth image in mm, as a Kinect gives it.
//  - BM_Build/depth:D/scene:S/prior:P times ObservationBuilder::build in the default method,
//    combined (D = 0), and in the depth method (D = 1) on two frames, each without a prior
//    (P = 0: the whole image is searched) and with HandPrior::fromPose of the frame's ground
//    truth (P = 1, the tracking case: the surface nearest the previous hand, cut at its wrist
//    plane where the region goes on behind it). S = 1 is frame 0 with every scene element on
//    (synth::SceneOptions::all(): bare forearm, head and torso, skin distractor, wall and
//    table, exposure 1.8, a warm white balance, Kinect-like depth), S = 0 the hand-only frame 0.
//    Depth is CV_32FC1 in mm (scene_depth), colour color_bgr. The counters say what the build
//    found (kept readings, forearm readings cut, wrist cut, surfaces, candidates, skin seen), so
//    a figure cannot come from a frame where nothing was segmented.
#include <benchmark/benchmark.h>

#include <handtrack/hand_model.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/overlay.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/skin_detector.hpp>
#include <handtrack/synth/scene.hpp>
#include <handtrack/synth/sequence.hpp>

#include <optional>

namespace {

struct Frame {
  handtrack::CameraIntrinsics camera;
  cv::Mat color;
  cv::Mat depth16;
};

const Frame& frame() {
  static const Frame f = [] {
    const handtrack::HandModel model;
    handtrack::RendererOptions ro;
    ro.backend = handtrack::RendererBackend::kCpu;
    auto renderer = handtrack::createRenderer(ro);
    handtrack::synth::SyntheticSequence sequence(model, *renderer);
    const handtrack::synth::SyntheticFrame s = sequence.frame(0);
    Frame out;
    out.camera = s.observation.camera;
    const int w = out.camera.width, h = out.camera.height;
    out.color = cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(s.color_bgr.data())).clone();
    cv::Mat(h, w, CV_32FC1, const_cast<float*>(s.observation.depth.data()))
        .convertTo(out.depth16, CV_16UC1);
    return out;
  }();
  return f;
}

// Frame 0 of the default sequence, hand only or with every scene element, as the builder's
// inputs (colour over color_bgr, CV_32FC1 depth in mm over scene_depth) with its ground truth.
struct SceneFrame {
  handtrack::CameraIntrinsics camera;
  cv::Mat color;
  cv::Mat depth;
  handtrack::HandPose truth;
};

SceneFrame makeSceneFrame(bool scene) {
  const handtrack::HandModel model;
  handtrack::RendererOptions ro;
  ro.backend = handtrack::RendererBackend::kCpu;
  auto renderer = handtrack::createRenderer(ro);
  handtrack::synth::SequenceOptions so;
  if (scene) so.scene = handtrack::synth::SceneOptions::all();
  handtrack::synth::SyntheticSequence sequence(model, *renderer, so);
  const handtrack::synth::SyntheticFrame s = sequence.frame(0);
  SceneFrame out;
  out.camera = s.observation.camera;
  out.truth = s.truth;
  const int w = out.camera.width, h = out.camera.height;
  out.color = cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(s.color_bgr.data())).clone();
  out.depth = cv::Mat(h, w, CV_32FC1, const_cast<float*>(s.scene_depth.data())).clone();
  return out;
}

const SceneFrame& sceneFrame(bool scene) {
  static const SceneFrame hand_only = makeSceneFrame(false);
  static const SceneFrame all = makeSceneFrame(true);
  return scene ? all : hand_only;
}

// Args: method (0 = combined, the default; 1 = depth), frame (0 = hand only, 1 = scene),
// prior (0 = none, 1 = HandPrior::fromPose(model, truth)).
void BM_Build(benchmark::State& state) {
  const bool depth_only = state.range(0) == 1;
  const SceneFrame& f = sceneFrame(state.range(1) == 1);
  const handtrack::HandModel model;
  std::optional<handtrack::HandPrior> prior;
  if (state.range(2) == 1) prior = handtrack::HandPrior::fromPose(model, f.truth);
  handtrack::ObservationBuilderOptions options;
  options.method =
      depth_only ? handtrack::SegmentationMethod::kDepth : handtrack::SegmentationMethod::kCombined;
  handtrack::ObservationBuilder builder(options);
  handtrack::Observation obs;
  handtrack::BuildReport report;
  for (auto _ : state) {
    builder.build(f.color, f.depth, f.camera, obs, prior, &report);
    benchmark::DoNotOptimize(obs.depth.data());
  }
  if (!report.hand_found) state.SkipWithError("no hand found");
  state.counters["kept"] = static_cast<double>(report.depth_pixels);
  state.counters["forearm"] = static_cast<double>(report.forearm_pixels);
  state.counters["surfaces"] = static_cast<double>(report.surfaces);
  state.counters["cut"] = static_cast<double>(report.wrist_cut);  // 0 none, 1 prior, 2 shape
  state.counters["skin"] = report.skin_seen ? 1.0 : 0.0;
  state.counters["candidates"] = static_cast<double>(report.candidates);
}
BENCHMARK(BM_Build)
    ->ArgNames({"depth", "scene", "prior"})
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

void BM_SkinDetect(benchmark::State& state) {
  const handtrack::SkinDetector detector;
  cv::Mat mask;
  for (auto _ : state) {
    detector.detect(frame().color, mask);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_SkinDetect)->Unit(benchmark::kMillisecond);

// The paper's skin segmentation (kSkin, explicitly: the default is now kCombined, timed by
// BM_Build), as docs/performance.md quoted it before the depth methods.
handtrack::ObservationBuilder skinBuilder() {
  handtrack::ObservationBuilderOptions options;
  options.method = handtrack::SegmentationMethod::kSkin;
  return handtrack::ObservationBuilder(options);
}

void BM_BuildObservation(benchmark::State& state) {
  handtrack::ObservationBuilder builder = skinBuilder();
  handtrack::Observation obs;
  for (auto _ : state) {
    builder.build(frame().color, frame().depth16, frame().camera, obs);
    benchmark::DoNotOptimize(obs.depth.data());
  }
}
BENCHMARK(BM_BuildObservation)->Unit(benchmark::kMillisecond);

void BM_BuildObservationWithPrevious(benchmark::State& state) {
  handtrack::ObservationBuilder builder = skinBuilder();
  handtrack::Observation obs;
  const Eigen::Vector3d previous(0.0, 0.0, 500.0);
  for (auto _ : state) {
    builder.build(frame().color, frame().depth16, frame().camera, obs, previous);
    benchmark::DoNotOptimize(obs.depth.data());
  }
}
BENCHMARK(BM_BuildObservationWithPrevious)->Unit(benchmark::kMillisecond);

void BM_BuildObservationFromMask(benchmark::State& state) {
  handtrack::ObservationBuilder builder = skinBuilder();
  handtrack::Observation obs;
  const cv::Mat mask = frame().depth16 > 0;
  for (auto _ : state) {
    builder.buildFromMask(mask, frame().depth16, frame().camera, obs);
    benchmark::DoNotOptimize(obs.depth.data());
  }
}
BENCHMARK(BM_BuildObservationFromMask)->Unit(benchmark::kMillisecond);

// drawOverlay with the depth view, as handtrack_track --overlay draws it: arg 0 returns a new
// image per call, arg 1 draws into one image reused across calls.
void BM_DrawOverlay(benchmark::State& state) {
  const Frame& f = frame();
  const handtrack::HandModel model;
  handtrack::RendererOptions ro;
  ro.backend = handtrack::RendererBackend::kCpu;
  auto renderer = handtrack::createRenderer(ro);
  handtrack::HandPose pose = model.defaultPose();
  pose.setPosition(Eigen::Vector3d(0, 0, 500));
  cv::Mat depth;
  f.depth16.convertTo(depth, CV_32FC1);
  cv::Mat out;
  handtrack::OverlayDrawer drawer;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(
          handtrack::drawOverlay(*renderer, model, pose, f.camera, f.color, depth, "frame 0"));
    } else {
      drawer.draw(*renderer, model, pose, f.camera, f.color, depth, "frame 0", out);
      benchmark::DoNotOptimize(out.data);
    }
  }
}
BENCHMARK(BM_DrawOverlay)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
