// The hand-over after an online calibration (docs/calibration.md, "The hand-over after
// --calibrate"): where the tracker with the fitted model should start. One case per run: a hand
// (SCALE x the default, VARIANT 0 or a finger variant drawn from SEED), clean or in the realistic
// scene (SCENE 1), the 360-frame motion in 240 frames. The default model tracks frames 0-119 from
// the first ground truth, ShapeCalibrator fits them, and frames 120-239 are tracked by (D) the
// default model going on, (A) the fit from the default model's last pose (handtrack_track before
// session 16), (B) the fit after tracking the 120 frames again (today's), (C) the true model from
// the truth at frame 119. Prints the mean keypoint error over frames 120-239 and over the first
// 10 of them, and the mean confidence over those 10. Not built by CMake; from the repository
// root after building build/ (one command line):
//   g++ -O2 -std=c++17 -Iinclude -Ibuild/include -I/usr/include/eigen3 -I/usr/include/opencv4
//   docs/figures/calibration_handover.cpp build/src/libhandtrack.a -lopencv_imgproc
//   -lopencv_imgcodecs -lopencv_core -lEGL -lpthread -o /tmp/handover
// and the documented 48 cases (about 28 s each, one thread):
//   for seed in 1 2 3 4; do for scene in 0 1; do for c in "0.8 0" "0.9 0" "1.1 0" "1.2 0" "1 1"
//   "1 2"; do /tmp/handover $c $scene $seed; done; done; done
// With GAP and RETRACK (SCALE VARIANT SCENE SEED GAP RETRACK), the live hand-over instead
// (docs/calibration.md, "Live"): the 360-frame motion at its own speed; the default model tracks
// frames 0-119, ShapeCalibrator fits them, frames 120 .. 120+GAP-1 are not tracked (the fit's
// seconds), and the rest is tracked by (B) the fit after tracking the 120 frames again (the
// live programs before session 21; that re-tracking loses RETRACK more frames, so B starts at
// 120+GAP+RETRACK), (I) the fit initialising itself on the first frame after the gap (no
// re-tracking, no prior), (A) the fit from the default model's last pose, (C) the true model
// initialising itself after the gap (reference). Every row is scored over the same frames,
// 120+GAP+RETRACK .. 359: the mean keypoint error, over the first 10, and the frames above 20 mm.
// Then the fit in the background (the live programs since session 22): the default model tracks
// the gap's frames too (Ggap: its mean error over them), and the fit takes over on frame
// 120+GAP from (G) the default model's pose of the frame before, (GR) the same with
// trackCalibrationFrame's rule on that frame, (T, "both") that pose or its own initialisation,
// whichever fits frame 120+GAP better (OnlineShapeCalibration::takeOver; "initialised" says
// which), scored over the same frames.
// The documented 48 cases: the loop above with "$c $scene $seed 90 30" (docs/figures/
// calibration_live_gap90.txt holds their lines; _gap0 and _gap60 those of GAP 0 0 and 60 30).
#include <cstdio>
#include <cstdlib>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/handtrack.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/synth/sequence.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>
namespace ht = handtrack;
int main(int argc, char** argv) {
  if (argc != 5 && argc != 7) {
    std::fprintf(stderr, "usage: %s SCALE VARIANT SCENE SEED [GAP RETRACK]\n", argv[0]);
    return 2;
  }
  const bool live = argc == 7;
  const double scale = std::atof(argv[1]);
  const int variant = std::atoi(argv[2]);  // 0: none; else seeded finger factors
  const bool scene = std::atoi(argv[3]) != 0;
  const std::uint64_t seed = std::strtoull(argv[4], nullptr, 10);
  const int N = 120, total = live ? 360 : 240;
  const int gap = live ? std::atoi(argv[5]) : 0, retrack = live ? std::atoi(argv[6]) : 0;
  const int from = N + gap + retrack;  // live: the first frame scored
  ht::ShapeParameters sp;
  sp.scale = scale;
  if (variant) {
    std::uint64_t s = seed * 7919 + variant;
    for (double& f : sp.finger_length) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      f = 0.85 + 0.30 * double(s >> 11) * 0x1.0p-53;
    }
  }
  const ht::HandModel truem(sp.apply(ht::HandDescription::defaultRight()));
  const ht::HandModel defm;
  ht::RendererOptions ro;
  ro.backend = ht::RendererBackend::kCpu;
  ro.threads = 1;
  auto renderer = ht::createRenderer(ro);
  ht::synth::SequenceOptions so;
  so.frames = total;
  so.seed = seed;
  if (scene) so.scene = ht::synth::SceneOptions::all();
  ht::synth::SyntheticSequence seq(truem, *renderer, so);
  ht::TrackerOptions to;
  to.renderer.threads = 1;
  to.seed = seed;
  ht::ObservationBuilderOptions bo;
  bo.hand_length_mm = ht::handLengthMm(defm);
  ht::ObservationBuilder builder(bo);
  std::vector<ht::synth::SyntheticFrame> frames(total);
  for (int i = 0; i < total; ++i) seq.frame(i, frames[i]);
  auto build = [&](ht::ObservationBuilder& b, int i, const ht::Tracker& t, ht::Observation& out) {
    if (!scene) {
      out = frames[i].observation;
      return;
    }
    const auto& cam = so.camera;
    const cv::Mat color(cam.height, cam.width, CV_8UC3, frames[i].color_bgr.data());
    const cv::Mat depth(cam.height, cam.width, CV_32FC1, frames[i].scene_depth.data());
    b.build(color, depth, cam, out, t.handPrior(), nullptr);
  };
  ht::Tracker def(defm, to);
  def.reset(seq.groundTruth(0));
  std::vector<ht::Observation> obs(N);
  std::vector<ht::HandPose> poses;
  std::vector<double> conf;
  for (int i = 0; i < N; ++i) {
    build(builder, i, def, obs[i]);
    auto r = def.track(obs[i]);
    poses.push_back(r.pose);
    conf.push_back(r.confidence);
  }
  ht::ShapeCalibratorOptions co;
  co.renderer.threads = 1;
  co.seed = seed;
  ht::OnlineCalibrationOptions oc;  // the calibration as the programs run it
  oc.frames = N;
  oc.hand_over = false;
  oc.calibrator = co;
  ht::OnlineShapeCalibration online(oc);
  for (int i = 0; i < N; ++i) {
    ht::TrackResult r;
    r.state = ht::TrackerState::kTracking;
    r.pose = poses[i];
    r.confidence = conf[i];
    online.add(obs[i], r);
  }
  const ht::CalibrationResult res = online.calibrate();  // = ShapeCalibrator(co).calibrate(obs,
                                                         // poses, conf)
  const ht::HandModel fit(res.description);
  if (live) {
    // Tracks frames `begin`..total-1 with `model` and `t`, scoring from `from` on.
    struct Score {
      double mean = 0, first10 = 0;
      int over20 = 0;
    };
    auto after = [&](const ht::HandModel& model, ht::Tracker& t, int begin) {
      ht::ObservationBuilderOptions b2 = bo;
      b2.hand_length_mm = ht::handLengthMm(model);
      ht::ObservationBuilder bb(b2);
      ht::Observation o;
      Score s;
      for (int i = begin; i < total; ++i) {
        build(bb, i, t, o);
        auto r = t.track(o);
        if (i < from) continue;
        const double e = ht::eval::keypointError(model, r.pose, truem, frames[i].truth);
        s.mean += e / (total - from);
        if (i < from + 10) s.first10 += e / 10;
        s.over20 += e > 20.0;
      }
      return s;
    };
    // B: the fit re-tracks the N calibration frames from the first pose, then the gap and the
    // re-tracking's own frames are lost
    ht::Tracker tb(fit, to);
    tb.reset(poses.front());
    for (int i = 0; i < N; ++i) tb.track(obs[i]);
    const Score B = after(fit, tb, from);
    // I: the fit initialises itself on the first frame after the gap
    ht::Tracker ti(fit, to);
    const Score I = after(fit, ti, N + gap);
    // A: the fit from the default model's last pose
    ht::Tracker ta(fit, to);
    ta.reset(poses.back());
    const Score A = after(fit, ta, N + gap);
    // C: the true model initialising itself after the gap
    ht::Tracker tc(truem, to);
    const Score C = after(truem, tc, N + gap);
    // G: the fit in the background: the default model tracks the gap's frames (scored over
    // them: Ggap), then the fit goes on from its pose of the last of them; GR: the same with the
    // first frame after the gap tracked by trackCalibrationFrame's rule (again from its own
    // initialisation if that fit is poor)
    double g_gap = 0;
    std::vector<ht::HandPose> gap_pose;  // the default model's pose at the gap's last frame
    {
      ht::Observation o;
      for (int i = N; i < N + gap; ++i) {
        build(builder, i, def, o);
        const auto r = def.track(o);
        g_gap += ht::eval::keypointError(defm, r.pose, truem, frames[i].truth) / gap;
        if (i == N + gap - 1) gap_pose.push_back(r.pose);
      }
    }
    const ht::HandPose handed = gap_pose.empty() ? poses.back() : gap_pose.front();
    ht::Tracker tg(fit, to);
    tg.reset(handed);
    const Score G = after(fit, tg, N + gap);
    ht::Tracker tr(fit, to);
    tr.reset(handed);
    int reinit = 0;
    {
      ht::ObservationBuilderOptions b2 = bo;
      b2.hand_length_mm = ht::handLengthMm(fit);
      ht::ObservationBuilder bb(b2);
      ht::Observation o, fresh_o;
      build(bb, N + gap, tr, o);
      const auto ft = ht::trackCalibrationFrame(tr, o, [&]() -> const ht::Observation& {
        if (!scene) return o;
        const auto& cam = so.camera;
        const cv::Mat color(cam.height, cam.width, CV_8UC3, frames[N + gap].color_bgr.data());
        const cv::Mat depth(cam.height, cam.width, CV_32FC1, frames[N + gap].scene_depth.data());
        bb.build(color, depth, cam, fresh_o, std::nullopt, nullptr);
        return fresh_o;
      });
      reinit = ft.reinitialised;
    }
    const Score GR = after(fit, tr, N + gap + 1);
    // T: OnlineShapeCalibration::takeOver on the first frame after the gap: the fit tracks it
    // from the default model's pose and from its own initialisation (the frame segmented without
    // a prior), and the better confidence goes on (the live programs since session 22)
    ht::Tracker tt(fit, to);
    bool gb_initialised = false;
    {
      ht::ObservationBuilderOptions b2 = bo;
      b2.hand_length_mm = ht::handLengthMm(fit);
      ht::ObservationBuilder bb(b2);
      ht::Observation o;
      gb_initialised = online
                           .takeOver(tt, handed,
                                     [&](const ht::Tracker& t) -> const ht::Observation& {
                                       build(bb, N + gap, t, o);
                                       return o;
                                     })
                           .reinitialised;
    }
    const Score GB = after(fit, tt, N + gap + 1);
    std::printf(
        "scale %.2f var %d scene %d seed %llu gap %d | mean: B %.2f I %.2f A %.2f C %.2f | "
        "first10: "
        "B %.2f I %.2f A %.2f C %.2f | over20: %d %d %d %d | fit %.3f | background: G %.2f "
        "GR %.2f first10 G %.2f GR %.2f over20 %d %d reinit %d Ggap %.2f | both: GB %.2f first10 "
        "%.2f over20 %d initialised %d\n",
        scale, variant, int(scene), (unsigned long long)seed, gap, B.mean, I.mean, A.mean, C.mean,
        B.first10, I.first10, A.first10, C.first10, B.over20, I.over20, A.over20, C.over20,
        res.measures.scale, G.mean, GR.mean, G.first10, GR.first10, G.over20, GR.over20, reinit,
        g_gap, GB.mean, GB.first10, GB.over20, int(gb_initialised));
    return 0;
  }
  // after the handoff: track frames N..total-1 with `model` starting from `start`
  auto after = [&](const ht::HandModel& model, ht::Tracker& t, double& first10, double& conf10) {
    ht::ObservationBuilderOptions b2 = bo;
    b2.hand_length_mm = ht::handLengthMm(model);
    ht::ObservationBuilder bb(b2);
    ht::Observation o;
    double sum = 0, s10 = 0, c10 = 0;
    for (int i = N; i < total; ++i) {
      build(bb, i, t, o);
      auto r = t.track(o);
      double e = ht::eval::keypointError(model, r.pose, truem, frames[i].truth);
      sum += e;
      if (i < N + 10) {
        s10 += e;
        c10 += r.confidence;
      }
    }
    first10 = s10 / 10;
    conf10 = c10 / 10;
    return sum / (total - N);
  };
  double f10, c10;
  // D: the default model goes on
  ht::Tracker d2 = std::move(def);
  double eD = after(defm, d2, f10, c10);
  double fD = f10, cD = c10;
  // A: fit from the default tracker's last pose (handtrack_track today)
  ht::Tracker ta(fit, to);
  ta.reset(poses.back());
  double eA = after(fit, ta, f10, c10);
  double fA = f10, cA = c10;
  // B: fit re-tracks the N calibration frames from the first pose, then goes on
  ht::Tracker tb(fit, to);
  tb.reset(poses.front());
  for (int i = 0; i < N; ++i) tb.track(obs[i]);
  double eB = after(fit, tb, f10, c10);
  double fB = f10, cB = c10;
  // C: the true model from the truth at N-1 (reference)
  ht::Tracker tc(truem, to);
  tc.reset(frames[N - 1].truth);
  double eC = after(truem, tc, f10, c10);
  double fC = f10, cC = c10;
  std::printf(
      "scale %.2f var %d scene %d seed %llu | mean120-239: D %.2f A %.2f B %.2f C %.2f | first10: "
      "D %.2f A %.2f B %.2f C %.2f | conf10: %.2f %.2f %.2f %.2f | fit %.3f\n",
      scale, variant, int(scene), (unsigned long long)seed, eD, eA, eB, eC, fD, fA, fB, fC, cD, cA,
      cB, cC, res.measures.scale);
}
