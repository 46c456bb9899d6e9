// Benchmark of ShapeCalibrator (issue 14: calibration from 30 frames in <= 10 s on the 2-core
// machine), Google Benchmark; medians with --benchmark_repetitions=N
// --benchmark_report_aggregates_only=true. The frames: 30 consecutive frames of the 120-frame
// synthetic sequence (open hand, waving, the palm turning) rendered with a hand 0.9 × the
// default with other finger lengths, as a user would show them to the camera.
//  - BM_Calibrate30Frames: calibrate(frames) from the frames alone, the initial tracking with
//    the default model included (what handtrack_calibrate costs, reading the recording aside);
//  - BM_Calibrate30FramesFromPoses: calibrate(frames, poses, confidences) from the tracker's
//    poses (what handtrack_track --calibrate 30 adds after the 30 frames).
//  - BM_Calibrate120FramesFromPoses: the same from all 120 frames of the sequence (the whole
//    motion, 4 s at 30 fps: the protocol of handtrack_reproduce --experiment shape).
// All three passes (ShapeCalibratorOptions::passes, 3) are included: each after the first
// tracks the frames again with the last pass's fit. The argument is
// ShapeCalibratorOptions::pose_generations: 50 (the default since session 11) and 25 (before),
// the rest of the options the defaults.
// The counters: hypotheses rendered, frames chosen, and the calibrated scale (truth 0.9).
// Run: handtrack_bench_calibration --benchmark_repetitions=3
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include <handtrack/hand_model.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/synth/sequence.hpp>
#include <handtrack/tracker.hpp>

namespace {

struct Frames {
  std::vector<handtrack::Observation> observations;
  std::vector<handtrack::HandPose> poses;
  std::vector<double> confidences;
};

// The first `count` frames of the sequence, tracked with the default model.
Frames makeFrames(int count) {
  handtrack::ShapeParameters shape;
  shape.scale = 0.9;
  shape.finger_length = {1.0, 1.1, 0.92, 1.06, 0.9};
  const handtrack::HandModel truth(shape.apply(handtrack::HandDescription::defaultRight()));
  handtrack::RendererOptions ro;
  ro.backend = handtrack::RendererBackend::kCpu;
  auto renderer = handtrack::createRenderer(ro);
  handtrack::synth::SequenceOptions so;
  so.frames = 120;
  handtrack::synth::SyntheticSequence sequence(truth, *renderer, so);
  const handtrack::HandModel def;
  handtrack::Tracker tracker(def);
  Frames out;
  for (int i = 0; i < count; ++i) {
    out.observations.push_back(sequence.frame(i).observation);
    const handtrack::TrackResult r = tracker.track(out.observations.back());
    out.poses.push_back(r.pose);
    out.confidences.push_back(r.confidence);
  }
  return out;
}

const Frames& frames() {
  static const Frames f = makeFrames(30);
  return f;
}

void report(benchmark::State& state, const handtrack::CalibrationResult& r) {
  state.counters["hypotheses"] = static_cast<double>(r.evaluations);
  state.counters["chosen_frames"] = static_cast<double>(r.frames.size());
  const double scale = r.shape.scale;
  state.counters["calibrated_scale"] = benchmark::Counter(scale);
}

// Every benchmark at the default pose_generations and at session 9's 25, one calibration per
// repetition, in seconds of wall time.
void budgets(benchmark::internal::Benchmark* b) {
  b->Arg(handtrack::ShapeCalibratorOptions().pose_generations)
      ->Arg(25)
      ->Unit(benchmark::kSecond)
      ->Iterations(1)
      ->UseRealTime();
}

// The default options with the benchmark's argument as pose_generations.
handtrack::ShapeCalibratorOptions options(const benchmark::State& state) {
  handtrack::ShapeCalibratorOptions o;
  o.pose_generations = static_cast<int>(state.range(0));
  return o;
}

void BM_Calibrate30Frames(benchmark::State& state) {
  const Frames& f = frames();
  handtrack::ShapeCalibrator calibrator(options(state));
  handtrack::CalibrationResult r;
  for (auto _ : state) {
    r = calibrator.calibrate(f.observations);
    benchmark::ClobberMemory();
  }
  report(state, r);
}
BENCHMARK(BM_Calibrate30Frames)->Apply(budgets);

// Calibrates on `f` from its poses, once per iteration.
void calibrateFromPoses(benchmark::State& state, const Frames& f) {
  handtrack::ShapeCalibrator calibrator(options(state));
  handtrack::CalibrationResult r;
  for (auto _ : state) {
    r = calibrator.calibrate(f.observations, f.poses, f.confidences);
    benchmark::ClobberMemory();
  }
  report(state, r);
}

void BM_Calibrate30FramesFromPoses(benchmark::State& state) { calibrateFromPoses(state, frames()); }
BENCHMARK(BM_Calibrate30FramesFromPoses)->Apply(budgets);

void BM_Calibrate120FramesFromPoses(benchmark::State& state) {
  static const Frames f = makeFrames(120);
  calibrateFromPoses(state, f);
}
BENCHMARK(BM_Calibrate120FramesFromPoses)->Apply(budgets);

}  // namespace
