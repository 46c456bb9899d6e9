// Online refinement, measured (docs/calibration.md, "Session 23: a second fit later in a run"):
// does a second fit, on the frames the first fit's tracker tracks next, do better than the first?
// One case per run: a hand (SCALE x the default, VARIANT 0 or a finger variant drawn from SEED,
// as calibration_handover.cpp draws it), clean or in the realistic scene (SCENE 1), the 360-frame
// motion at its own speed (the live protocol). The default model tracks frames 0-119 from the
// first ground truth and ShapeCalibrator fits them ("first"); the first fit's tracker initialises
// itself on frame 120 and tracks 120-239. Two second fits, both with the first fit as their base
// (ShapeCalibratorOptions::base: the prior centred there, as a later pass's): "carried", on the
// first fit's chosen frames (in frame order, with their final poses) and frames 120-239; "all", on
// frames 0-239 (0-119 with the default model's poses, 120-239 with the first fit's). Frames
// 240-359 are then tracked by the first fit (its tracker going on), by each second fit and by the
// true model (both from the first fit's pose of frame 239). Prints, per fit, the scale's error,
// the worst finger and the fingers' RMS (mm), the palm's width and length errors (mm), the mean
// keypoint error over 240-359, and the fits' seconds (one renderer thread).
// Not built by CMake; from the repository root after building build/ (one command line):
//   g++ -O2 -std=c++17 -Iinclude -Ibuild/include -I/usr/include/eigen3 -I/usr/include/opencv4
//   docs/figures/calibration_refine.cpp build/src/libhandtrack.a -lopencv_imgproc
//   -lopencv_imgcodecs -lopencv_core -lEGL -lpthread -o /tmp/refine
// The documented 48 cases (about 75 s each; docs/figures/calibration_refine.txt holds their lines):
//   for seed in 1 2 3; do for scene in 0 1; do for c in "0.8 0" "0.9 0" "1.1 0" "1.2 0" "1 1"
//   "1 2" "1 3" "1 4"; do echo "$c $scene $seed"; done; done; done | xargs -P2 -L1 /tmp/refine
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/handtrack.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/synth/sequence.hpp>
#include <opencv2/core.hpp>
#include <vector>
namespace ht = handtrack;
int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s SCALE VARIANT SCENE SEED\n", argv[0]);
    return 2;
  }
  const double scale = std::atof(argv[1]);
  const int variant = std::atoi(argv[2]);
  const bool scene = std::atoi(argv[3]) != 0;
  const std::uint64_t seed = std::strtoull(argv[4], nullptr, 10);
  ht::ShapeParameters sp;
  sp.scale = scale;
  if (variant) {
    std::uint64_t s = seed * 7919 + variant;
    for (double& f : sp.finger_length) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      f = 0.85 + 0.30 * double(s >> 11) * 0x1.0p-53;
    }
  }
  const ht::HandDescription truth_d = sp.apply(ht::HandDescription::defaultRight());
  const ht::HandModel truem(truth_d), defm;
  ht::RendererOptions ro;
  ro.backend = ht::RendererBackend::kCpu;
  ro.threads = 1;
  auto renderer = ht::createRenderer(ro);
  ht::synth::SequenceOptions so;
  so.frames = 360;
  so.seed = seed;
  if (scene) so.scene = ht::synth::SceneOptions::all();
  ht::synth::SyntheticSequence seq(truem, *renderer, so);
  std::vector<ht::synth::SyntheticFrame> fr(360);
  for (int i = 0; i < 360; ++i) seq.frame(i, fr[i]);
  ht::TrackerOptions to;
  to.renderer.threads = 1;
  to.seed = seed;
  auto build = [&](ht::ObservationBuilder& b, int i, const ht::Tracker& t, ht::Observation& o) {
    if (!scene) {
      o = fr[i].observation;
      return;
    }
    const auto& cam = so.camera;
    const cv::Mat color(cam.height, cam.width, CV_8UC3, fr[i].color_bgr.data());
    const cv::Mat depth(cam.height, cam.width, CV_32FC1, fr[i].scene_depth.data());
    b.build(color, depth, cam, o, t.handPrior(), nullptr);
  };
  // tracks [a, b) with m from `t`'s state; returns obs, poses, conf and the mean error
  struct Run {
    std::vector<ht::Observation> obs;
    std::vector<ht::HandPose> poses;
    std::vector<double> conf;
    double err = 0;
  };
  auto run = [&](const ht::HandModel& m, ht::Tracker& t, int a, int b) {
    ht::ObservationBuilderOptions bo;
    bo.hand_length_mm = ht::handLengthMm(m);
    ht::ObservationBuilder bb(bo);
    Run r;
    r.obs.resize(b - a);
    for (int i = a; i < b; ++i) {
      build(bb, i, t, r.obs[i - a]);
      auto res = t.track(r.obs[i - a]);
      r.poses.push_back(res.pose);
      r.conf.push_back(res.confidence);
      r.err += ht::eval::keypointError(m, res.pose, truem, fr[i].truth) / (b - a);
    }
    return r;
  };
  const auto tm = ht::ShapeMeasures::of(truth_d);
  auto shape = [&](const ht::CalibrationResult& c, char* out) {
    double worst = 0, rms = 0;
    for (int k = 0; k < 5; ++k) {
      const double e = c.measures.finger_length_mm[k] - tm.finger_length_mm[k];
      worst = std::max(worst, std::abs(e));
      rms += e * e / 5;
    }
    std::sprintf(out, "scale %+.2f%% worst %.2f rms %.2f palm %+.1f/%+.1f",
                 100 * (c.measures.scale / tm.scale - 1), worst, std::sqrt(rms),
                 c.measures.palm_width_mm - tm.palm_width_mm,
                 c.measures.palm_length_mm - tm.palm_length_mm);
  };
  ht::Tracker td(defm, to);
  td.reset(seq.groundTruth(0));
  Run r0 = run(defm, td, 0, 120);
  ht::ShapeCalibratorOptions co;
  co.renderer.threads = 1;
  co.seed = seed;
  const auto fit1 = ht::ShapeCalibrator(co).calibrate(r0.obs, r0.poses, r0.conf);
  const ht::HandModel m1(fit1.description);
  ht::Tracker t1(m1, to);
  Run r1 = run(m1, t1, 120, 240);
  ht::ShapeCalibratorOptions co2 = co;
  co2.base = fit1.description;
  Run r15;
  {
    std::vector<ht::CalibrationFrame> ch = fit1.frames;
    std::sort(ch.begin(), ch.end(), [](const auto& x, const auto& y) { return x.index < y.index; });
    for (const auto& c : ch) {
      r15.obs.push_back(r0.obs[c.index]);
      r15.poses.push_back(c.pose);
      r15.conf.push_back(c.confidence);
    }
    r15.obs.insert(r15.obs.end(), r1.obs.begin(), r1.obs.end());
    r15.poses.insert(r15.poses.end(), r1.poses.begin(), r1.poses.end());
    r15.conf.insert(r15.conf.end(), r1.conf.begin(), r1.conf.end());
  }
  const auto fit2 = ht::ShapeCalibrator(co2).calibrate(r15.obs, r15.poses, r15.conf);
  // "all": frames 0-239, from the first fit
  Run r01 = r0;
  r01.obs.insert(r01.obs.end(), r1.obs.begin(), r1.obs.end());
  r01.poses.insert(r01.poses.end(), r1.poses.begin(), r1.poses.end());
  r01.conf.insert(r01.conf.end(), r1.conf.begin(), r1.conf.end());
  const auto fit12 = ht::ShapeCalibrator(co2).calibrate(r01.obs, r01.poses, r01.conf);
  const ht::HandModel m2(fit2.description), m12(fit12.description);
  ht::Tracker& a = t1;
  ht::Tracker b(m2, to), c(truem, to);
  b.reset(r1.poses.back());
  c.reset(r1.poses.back());
  ht::Tracker d(m12, to);
  d.reset(r1.poses.back());
  const double e1 = run(m1, a, 240, 360).err, e2 = run(m2, b, 240, 360).err,
               et = run(truem, c, 240, 360).err;
  const double e12 = run(m12, d, 240, 360).err;
  char s1[200], s2[200], s12[200];
  shape(fit1, s1);
  shape(fit2, s2);
  shape(fit12, s12);
  std::printf(
      "scale %.2f var %d scene %d seed %llu | first %s | carried %s | all %s | track 240-359: "
      "first %.2f carried %.2f all %.2f true %.2f | 120-239 by first %.2f | %.1f s %.1f s %.1f s\n",
      scale, variant, int(scene), (unsigned long long)seed, s1, s2, s12, e1, e2, e12, et, r1.err,
      fit1.seconds, fit2.seconds, fit12.seconds);
}
