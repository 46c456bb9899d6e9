// Benchmarks of the observation stage, and of the overlay the examples draw of each fit, on
// 640 × 480 frames (Google Benchmark; medians with
// --benchmark_repetitions=N --benchmark_report_aggregates_only=true). The frame is the
// synthetic sequence's frame 0 (a hand at 0.5 m over a checkered background) with a 16-bit
// depth image in mm, as a Kinect gives it. docs/performance.md quotes the figures.
#include <benchmark/benchmark.h>

#include <handtrack/hand_model.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/overlay.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/skin_detector.hpp>
#include <handtrack/synth/sequence.hpp>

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
    ro.backend = "cpu";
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

void BM_SkinDetect(benchmark::State& state) {
  const handtrack::SkinDetector detector;
  cv::Mat mask;
  for (auto _ : state) {
    detector.detect(frame().color, mask);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_SkinDetect)->Unit(benchmark::kMillisecond);

void BM_BuildObservation(benchmark::State& state) {
  handtrack::ObservationBuilder builder;
  handtrack::Observation obs;
  for (auto _ : state) {
    builder.build(frame().color, frame().depth16, frame().camera, obs);
    benchmark::DoNotOptimize(obs.depth.data());
  }
}
BENCHMARK(BM_BuildObservation)->Unit(benchmark::kMillisecond);

void BM_BuildObservationWithPrevious(benchmark::State& state) {
  handtrack::ObservationBuilder builder;
  handtrack::Observation obs;
  const Eigen::Vector3d previous(0.0, 0.0, 500.0);
  for (auto _ : state) {
    builder.build(frame().color, frame().depth16, frame().camera, obs, previous);
    benchmark::DoNotOptimize(obs.depth.data());
  }
}
BENCHMARK(BM_BuildObservationWithPrevious)->Unit(benchmark::kMillisecond);

void BM_BuildObservationFromMask(benchmark::State& state) {
  handtrack::ObservationBuilder builder;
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
  ro.backend = "cpu";
  auto renderer = handtrack::createRenderer(ro);
  handtrack::HandPose pose = model.defaultPose();
  pose.setPosition(Eigen::Vector3d(0, 0, 500));
  cv::Mat depth;
  f.depth16.convertTo(depth, CV_32FC1);
  cv::Mat out;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(
          handtrack::drawOverlay(*renderer, model, pose, f.camera, f.color, depth, "frame 0"));
    } else {
      handtrack::drawOverlay(*renderer, model, pose, f.camera, f.color, depth, "frame 0", out);
      benchmark::DoNotOptimize(out.data);
    }
  }
}
BENCHMARK(BM_DrawOverlay)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
