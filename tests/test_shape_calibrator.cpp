// ShapeCalibrator: recovers a known shape from synthetic frames, keeps to its bounds, is
// deterministic, and rejects bad input with clear errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/synth/sequence.hpp>
#include <handtrack/tracker.hpp>

#include "support/calibration_frames.hpp"
#include "support/test_support.hpp"

namespace handtrack {
namespace {

using test::Frames;
using test::messageOf;
using test::quick;
using test::renderFrames;
using test::variant;

TEST(ShapeParameters, ApplyScalesTheDescribedQuantities) {
  const HandDescription base = HandDescription::defaultRight();
  ShapeParameters s;
  s.scale = 0.9;
  s.palm_width = 1.1;
  s.palm_length = 0.95;
  s.finger_length = {1.0, 1.1, 1.0, 1.0, 0.8};
  s.thickness = 1.2;
  const HandDescription d = s.apply(base);
  EXPECT_DOUBLE_EQ(d.scale, 0.9);
  EXPECT_DOUBLE_EQ(d.palm.half_width, base.palm.half_width * 1.1);
  EXPECT_DOUBLE_EQ(d.palm.length, base.palm.length * 0.95);
  EXPECT_DOUBLE_EQ(d.palm.wrist[1], base.palm.wrist[1] * 0.95);
  EXPECT_DOUBLE_EQ(d.fingers[1].lengths[2], base.fingers[1].lengths[2] * 1.1);
  EXPECT_DOUBLE_EQ(d.fingers[4].lengths[0], base.fingers[4].lengths[0] * 0.8);
  EXPECT_DOUBLE_EQ(d.fingers[2].lengths[0], base.fingers[2].lengths[0]);
  EXPECT_DOUBLE_EQ(d.fingers[1].base[0], base.fingers[1].base[0] * 1.1);
  EXPECT_DOUBLE_EQ(d.fingers[1].base[1], base.fingers[1].base[1] * 0.95);
  EXPECT_DOUBLE_EQ(d.fingers[0].radii[3], base.fingers[0].radii[3] * 1.2);
  EXPECT_DOUBLE_EQ(d.palm.half_thickness, base.palm.half_thickness * 1.2);
  EXPECT_EQ(d.bounds.lower, base.bounds.lower);
  const ShapeMeasures m = ShapeMeasures::of(d);
  EXPECT_NEAR(m.finger_length_mm[2], 0.9 * (51.2 + 31.5 + 20.0), 1e-9);
  EXPECT_NEAR(m.palm_width_mm, 0.9 * 82.0 * 1.1, 1e-9);
  // The vector form round-trips.
  const std::vector<double> v = s.toVector(true);
  ASSERT_EQ(v.size(), 9U);
  EXPECT_EQ(ShapeParameters::fromVector(v.data(), true).apply(base), d);
  s.finger_length[3] = -1.0;
  try {
    s.apply(base);
    FAIL() << "a negative factor was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ring_length"), std::string::npos) << e.what();
  }
}

TEST(ShapeCalibrator, OptionsAreValidated) {
  ShapeCalibratorOptions o;
  EXPECT_NO_THROW(o.validate());
  auto expectField = [](ShapeCalibratorOptions bad, const char* field) {
    try {
      bad.validate();
      ADD_FAILURE() << field << " was accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  o = {};
  o.max_frames = 2;
  expectField(o, "max_frames");
  o = {};
  o.bounds.scale_lower = 1.1;
  expectField(o, "bounds.scale_lower");
  o = {};
  o.bounds.finger_upper = 0.9;
  expectField(o, "bounds.finger_upper");
  o = {};
  o.rounds = 0;
  expectField(o, "rounds");
  o = {};
  o.prior_weight = -1.0;
  expectField(o, "prior_weight");
  o = {};
  o.candidate_fraction = 0.0;
  expectField(o, "candidate_fraction");
  o = {};
  o.candidate_area_exponent = -1.0;
  expectField(o, "candidate_area_exponent");
  o = {};
  o.min_confidence = 1.0;
  expectField(o, "min_confidence");
  o = {};
  o.passes = 0;
  expectField(o, "passes");
  o = {};
  o.finger_prior_sigma = 0.0;
  expectField(o, "finger_prior_sigma");
  o = {};
  o.palm_prior_sigma = -0.1;
  expectField(o, "palm_prior_sigma");
  o = {};
  o.dip_pip_tolerance = -0.5;
  expectField(o, "dip_pip_tolerance");
  o = {};
  o.min_confidence = 1.0;
  EXPECT_THROW(ShapeCalibrator{o}, InvalidArgument);
}

// The default model's tracked poses of every frame of a 120-frame sequence of `truth`.
std::vector<TrackResult> trackWithDefault(const Frames& f) {
  TrackerOptions to;
  to.auto_initialize = false;  // started at the truth, as handtrack_reproduce's experiments
  Tracker tracker(HandModel(), to);
  tracker.reset(f.truth.front());
  std::vector<TrackResult> out;
  for (const Observation& o : f.observations) out.push_back(tracker.track(o));
  return out;
}

// The protocol of handtrack_reproduce --experiment shape: the 120 frames of the sequence (open
// hand, waving, palm turns, each finger flexing, pinch, fist, grasp), starting from the default
// model's tracked poses, as handtrack_track --calibrate 120 would calibrate.
CalibrationResult calibrateSequence(const HandDescription& truth) {
  const Frames all = renderFrames(truth, 120, 120, 1);
  const std::vector<TrackResult> tracked = trackWithDefault(all);
  std::vector<HandPose> poses;
  std::vector<double> confidences;
  for (const TrackResult& t : tracked) {
    poses.push_back(t.pose);
    confidences.push_back(t.confidence);
  }
  const std::vector<Observation>& frames = all.observations;
  ShapeCalibrator calibrator;
  CalibrationResult r = calibrator.calibrate(frames, poses, confidences);
  std::cout << r.briefReport() << "\n";
  EXPECT_GT(r.final_confidence, r.initial_confidence);
  EXPECT_LT(r.final_energy, r.initial_energy);
  EXPECT_GE(static_cast<int>(r.frames.size()), ShapeCalibratorOptions().min_frames);
  EXPECT_LE(static_cast<int>(r.frames.size()), ShapeCalibratorOptions().max_frames);
  return r;
}

// A hand 1.1 × the default: the bounds, scale within 2 %, every finger within 3 mm
// (the default hand is 10 % and 7.7–10.3 mm off; measured: scale 1.106, fingers within 0.3 mm).
TEST(ShapeCalibrator, RecoversAKnownShapeFromSyntheticFrames) {
  ShapeParameters truth_shape;
  truth_shape.scale = 1.1;
  const HandDescription truth = truth_shape.apply(HandDescription::defaultRight());
  const CalibrationResult r = calibrateSequence(truth);
  EXPECT_NEAR(r.shape.scale, 1.1, 0.02 * 1.1);
  const ShapeMeasures want = ShapeMeasures::of(truth);
  for (int k = 0; k < kNumFingers; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_NEAR(r.measures.finger_length_mm[i], want.finger_length_mm[i], 3.0) << "finger " << k;
  }
}

// Scale 0.9 with fingers × (1, 1.1, 0.92, 1.06, 0.9). Measured: scale 0.904, every finger within
// 3.6 mm, mean 2.1 mm (the default hand: 9.8 mm). Bounds with a margin: scale within 3 %, every
// finger within 4 mm, the mean finger error below a third of the default hand's.
TEST(ShapeCalibrator, RecoversTheFingerProportions) {
  const HandDescription truth = variant().apply(HandDescription::defaultRight());
  const CalibrationResult r = calibrateSequence(truth);
  EXPECT_NEAR(r.shape.scale, 0.9, 0.03 * 0.9);
  const ShapeMeasures want = ShapeMeasures::of(truth);
  const ShapeMeasures def = ShapeMeasures::of(HandDescription::defaultRight());
  double mine = 0.0, theirs = 0.0;
  for (int k = 0; k < kNumFingers; ++k) {
    const auto i = static_cast<std::size_t>(k);
    mine += std::abs(r.measures.finger_length_mm[i] - want.finger_length_mm[i]) / kNumFingers;
    theirs += std::abs(def.finger_length_mm[i] - want.finger_length_mm[i]) / kNumFingers;
    EXPECT_NEAR(r.measures.finger_length_mm[i], want.finger_length_mm[i], 4.0) << "finger " << k;
  }
  EXPECT_LT(mine, theirs / 3.0) << "mean finger error " << mine << " mm, default " << theirs;
}

// What handtrack_track --calibrate sees: consecutive frames (the first 40 of 120: open hand,
// waving, the palm turning), tracked from scratch inside calibrate(). Measured: scale 0.906
// (truth 0.9), fingers within 1.6 mm (4 of 5 within 0.7 mm). Bounds here: the scale error at most
// half the default hand's, every finger within 5 mm (the default is up to 17 mm off).
TEST(ShapeCalibrator, ImprovesTheShapeFromConsecutiveFrames) {
  const ShapeParameters truth_shape = variant();
  const HandDescription truth = truth_shape.apply(HandDescription::defaultRight());
  const Frames f = renderFrames(truth, 120, 40, 1);
  ShapeCalibrator calibrator;
  const CalibrationResult r = calibrator.calibrate(f.observations);
  std::cout << r.briefReport() << "\n";
  EXPECT_LT(std::abs(r.shape.scale - truth_shape.scale), 0.5 * (1.0 - truth_shape.scale));
  const ShapeMeasures want = ShapeMeasures::of(truth);
  for (int k = 0; k < kNumFingers; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_NEAR(r.measures.finger_length_mm[i], want.finger_length_mm[i], 5.0) << "finger " << k;
  }
}

// A hand 1.4 × the default, beyond the bounds' 1.3: the scale stops at the bound, says so,
// and no factor leaves its range.
TEST(ShapeCalibrator, BoundsHold) {
  ShapeParameters big;
  big.scale = 1.4;
  big.finger_length = {1.3, 1.3, 1.3, 1.3, 1.3};
  const HandDescription truth = big.apply(HandDescription::defaultRight());
  const Frames f = renderFrames(truth, 120, 12, 3);
  ShapeCalibratorOptions o = quick();
  o.min_confidence = 0.0;  // the default hand fits this one too badly to pass the usual 0.2
  ShapeCalibrator calibrator(o);
  const CalibrationResult r = calibrator.calibrate(f.observations, f.truth);
  const ShapeBounds& b = o.bounds;
  EXPECT_GE(r.shape.scale, b.scale_lower);
  EXPECT_LE(r.shape.scale, b.scale_upper);
  EXPECT_GT(r.shape.scale, 1.2);  // it went as far as it could toward 1.4
  for (double v : {r.shape.palm_width, r.shape.palm_length}) {
    EXPECT_GE(v, b.palm_lower);
    EXPECT_LE(v, b.palm_upper);
  }
  for (double v : r.shape.finger_length) {
    EXPECT_GE(v, b.finger_lower);
    EXPECT_LE(v, b.finger_upper);
  }
  EXPECT_EQ(r.shape.thickness, 1.0);  // not fitted unless asked
  EXPECT_NO_THROW(HandModel{r.description});
  bool any = false;
  for (const std::string& name : r.at_bound)
    any = any || name == "scale" || name.find("_length") != std::string::npos;
  EXPECT_TRUE(any) << r.briefReport();
}

// Drops, with probability 0.5 (seeded), the reading and the skin of every hand pixel at a depth
// edge (a 4-neighbour that is not the hand, or more than max(20 mm, 2 %) nearer or farther: the
// outline, and a finger in front of the palm): what a structured-light sensor loses
// (SceneOptions::kinect_depth) and a segmentation that keeps only pixels with a reading.
void dropOutline(Observation& o, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int w = o.camera.width, h = o.camera.height;
  const std::vector<float> depth = o.depth;
  auto smooth = [&](int x, int y, float d) {
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    const float n = depth[static_cast<std::size_t>(y * w + x)];
    return n > 0.0F && std::abs(n - d) <= std::max(20.0F, 0.02F * d);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float d = depth[static_cast<std::size_t>(y * w + x)];
      if (!(d > 0.0F)) continue;
      if (smooth(x - 1, y, d) && smooth(x + 1, y, d) && smooth(x, y - 1, d) && smooth(x, y + 1, d))
        continue;
      if ((rng() >> 63) != 0) continue;
      o.depth[static_cast<std::size_t>(y * w + x)] = 0.0F;
      o.skin[static_cast<std::size_t>(y * w + x)] = 0;
    }
  }
}

// Held at the true poses the shape search finds the true hand; with half of the outline's
// readings dropped it fits a thinner hand (the radii, and the scale with them, docs/
// calibration.md "The outline"), unless the outline is closed first (close_outline, default).
TEST(ShapeCalibrator, ClosingTheOutlineUndoesDroppedOutlineReadings) {
  ShapeParameters truth_shape;
  truth_shape.scale = 1.1;
  const HandDescription truth = truth_shape.apply(HandDescription::defaultRight());
  const Frames clean = renderFrames(truth, 120, 12, 10);
  Frames dropped = clean;
  for (std::size_t i = 0; i < dropped.observations.size(); ++i)
    dropOutline(dropped.observations[i], 17 + i);
  ShapeCalibratorOptions o = quick();
  o.passes = 1;
  const double on_clean = ShapeCalibrator(o).calibrate(clean.observations, clean.truth).shape.scale;
  const double closed =
      ShapeCalibrator(o).calibrate(dropped.observations, dropped.truth).shape.scale;
  o.close_outline = false;
  const double open = ShapeCalibrator(o).calibrate(dropped.observations, dropped.truth).shape.scale;
  std::cout << "scale: clean frames " << on_clean << ", dropped outline " << open
            << ", dropped and closed " << closed << " (truth 1.1)\n";
  // Measured: 1.102 on the clean frames, 1.087 with the outline dropped, 1.093 closed.
  EXPECT_LT(open, on_clean - 0.01);  // the dropped outline shrinks the hand by more than 1 %
  EXPECT_GT(closed - open, 0.4 * (on_clean - open));  // the closing wins back most of it
  EXPECT_NEAR(closed, on_clean, 0.01);
  EXPECT_NEAR(closed, 1.1, 0.02 * 1.1);
}

// Frames that are not consecutive (every 20th of the sequence, as the real SR305 frames are
// every 20th of a recording) with good poses: a later pass's re-tracking in order cannot follow
// them, and a frame it loses keeps the last pass's pose, so every frame stays usable (before,
// the second pass found 3 of 6 usable and calibrate() threw although the first pass had 6).
// A frame it fits poorly (0.21–0.27, below the tracker's lost_confidence 0.35 but usable)
// keeps the last pass's pose too: the second pass then fits from five good poses, not two
// (final confidence 0.856; when only frames below min_confidence kept theirs, 0.760).
TEST(ShapeCalibrator, LaterPassesKeepTheFramesTheirReTrackingLoses) {
  const HandDescription truth = variant().apply(HandDescription::defaultRight());
  const Frames f = renderFrames(truth, 120, 6, 20);
  ShapeCalibratorOptions o = quick();
  o.passes = 2;
  ShapeCalibrator calibrator(o);
  const std::vector<double> confidences(f.truth.size(), 0.9);
  const CalibrationResult r = calibrator.calibrate(f.observations, f.truth, confidences);
  EXPECT_EQ(r.usable_frames, 6);
  EXPECT_EQ(static_cast<int>(r.frames.size()), o.min_frames);  // the better-fitting half, >= 5
  EXPECT_GT(r.final_confidence, 0.82);
  EXPECT_NEAR(r.shape.scale, 0.9, 0.02 * 0.9);  // variant(): scale 0.9
}

// The same frames from scratch: calibrate() tracks them itself, and a frame that the tracker,
// following the frame before, fits below its lost_confidence is tracked again from its own
// initialisation, the better fit kept. Measured: all 6 frames usable, the chosen frames' mean
// confidence 0.603 with the base model; before, 5 usable at 0.395 (the tracker re-initialised
// only after lost_frames poor fits in a row).
// Six frames 20 apart of a `length`-frame sequence of variant()'s hand, calibrated from scratch
// (calibrate() tracks them itself) with quick() and `passes`.
CalibrationResult calibrateFramesFarApart(int length, int passes) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), length, 6, 20);
  ShapeCalibratorOptions o = quick();
  o.passes = passes;
  return ShapeCalibrator(o).calibrate(f.observations);
}

TEST(ShapeCalibrator, TracksAgainFromItsOwnInitialisationAFrameItCannotFollow) {
  const CalibrationResult r = calibrateFramesFarApart(120, 1);
  EXPECT_EQ(r.usable_frames, 6);
  EXPECT_GT(r.initial_confidence, 0.55);
}

// The later passes re-track the frames in order with the new shape and re-initialise a frame
// they cannot follow in the same way (the kept last pass's pose compared whenever the followed
// fit was poor). Every 20th frame of a 180-frame sequence, from scratch, two passes: final
// confidence 0.741, scale 0.907; before (the passes only followed), 0.623 and 0.923, 2.5 % off.
TEST(ShapeCalibrator, LaterPassesTrackAgainFromItsOwnInitialisationAFrameTheyCannotFollow) {
  const CalibrationResult r = calibrateFramesFarApart(180, 2);
  EXPECT_EQ(r.usable_frames, 6);
  EXPECT_GT(r.final_confidence, 0.70);
  EXPECT_NEAR(r.shape.scale, 0.9, 0.015 * 0.9);
}

// trackCalibrationFrame(), the rule of the two tests above on its own: a frame the tracker
// follows well is tracked once; one it follows from a pose 150 mm off (beyond the tracker's
// ±60 mm search window) fits poorly and is tracked again from its own initialisation, on the
// caller's observation, and that fit is kept.
TEST(ShapeCalibrator, TrackCalibrationFrameTracksAgainOnlyAFrameItFollowsPoorly) {
  const Frames f = renderFrames(HandDescription::defaultRight(), 120, 2, 1);
  Tracker tracker{HandModel()};
  int fresh_calls = 0;
  const auto fresh = [&]() -> const Observation& {
    ++fresh_calls;
    return f.observations[1];
  };
  tracker.reset(f.truth[0]);
  const FrameTrack good = trackCalibrationFrame(tracker, f.observations[1], fresh);
  EXPECT_FALSE(good.poor_followed_fit);
  EXPECT_FALSE(good.reinitialised);
  EXPECT_EQ(fresh_calls, 0);
  EXPECT_EQ(good.evaluations, good.result.evaluations);

  HandPose off = f.truth[1];
  off.setPosition(off.position() + Eigen::Vector3d(150.0, 0.0, 0.0));
  tracker.reset(off);
  const FrameTrack poor = trackCalibrationFrame(tracker, f.observations[1], fresh);
  EXPECT_TRUE(poor.poor_followed_fit);
  EXPECT_TRUE(poor.reinitialised);
  EXPECT_EQ(fresh_calls, 1);
  EXPECT_GT(poor.result.confidence, tracker.options().lost_confidence);
  EXPECT_GT(poor.evaluations, poor.result.evaluations);
}

// The report says so when the fit scores lower than the base model did: before session 18,
// handtrack_track --init every --calibrate 6 --calibrate-thickness on the SR305 frames fitted
// scale 1.300 (on its bound) at confidence 0.596 -> 0.466 and only printed the numbers.
TEST(ShapeCalibrator, TheReportWarnsWhenTheFitScoresLowerThanTheBase) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 8, 2);
  CalibrationResult r = ShapeCalibrator(quick()).calibrate(f.observations, f.truth);
  ASSERT_GT(r.final_confidence, r.initial_confidence);  // from the default hand to the variant
  EXPECT_EQ(r.briefReport().find("warning"), std::string::npos) << r.briefReport();
  r.initial_confidence = 0.596;
  r.final_confidence = 0.466;
  const std::string report = r.briefReport();
  EXPECT_NE(report.find("warning: the fit scores lower on its chosen frames than the base model "
                        "did on the first pass's (confidence 0.596 -> 0.466)"),
            std::string::npos)
      << report;
}

TEST(ShapeCalibrator, IsDeterministicAndSeeded) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 8, 2);
  ShapeCalibratorOptions o = quick();
  const CalibrationResult a = ShapeCalibrator(o).calibrate(f.observations, f.truth);
  const CalibrationResult b = ShapeCalibrator(o).calibrate(f.observations, f.truth);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.evaluations, b.evaluations);
  o.seed = 7;
  const CalibrationResult c = ShapeCalibrator(o).calibrate(f.observations, f.truth);
  EXPECT_NE(a.description, c.description);
}

// Each hypothesis' model is built and posed on the CPU renderer's worker that renders it: the
// fit must not depend on how many workers there are (or which one took a hypothesis).
TEST(ShapeCalibrator, DoesNotDependOnTheThreadCount) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 8, 2);
  ShapeCalibratorOptions o = quick();
  o.renderer.threads = 1;
  const CalibrationResult one = ShapeCalibrator(o).calibrate(f.observations, f.truth);
  o.renderer.threads = 3;
  const CalibrationResult three = ShapeCalibrator(o).calibrate(f.observations, f.truth);
  EXPECT_EQ(one.description, three.description);
  EXPECT_EQ(one.evaluations, three.evaluations);
  EXPECT_EQ(one.final_energy, three.final_energy);
}

// setProgress(): reports in order, pass by pass (each pass's tracking, when there is one, then
// its rounds, then each chosen frame's last pose search), each with the share of the planned
// hypotheses done (here the plan is exact: 8 frames, 5 chosen in each pass), 1 only in the last
// report, and the same fit as without a callback.
TEST(ShapeCalibrator, ReportsItsProgressToTheEnd) {
  using Stage = CalibrationProgress::Stage;
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 8, 2);
  ShapeCalibratorOptions o = quick();
  o.passes = 2;
  const CalibrationResult plain = ShapeCalibrator(o).calibrate(f.observations);
  ShapeCalibrator calibrator(o);
  std::vector<CalibrationProgress> reports;
  calibrator.setProgress([&](const CalibrationProgress& p) { reports.push_back(p); });
  const CalibrationResult reported = calibrator.calibrate(f.observations);
  EXPECT_EQ(reported.description, plain.description);
  EXPECT_EQ(reported.evaluations, plain.evaluations);
  const int K = 5;  // min_frames 5 of the 8 (the better-fitting half is 4)
  ASSERT_EQ(static_cast<int>(reported.frames.size()), K);
  // Per pass: 8 frames tracked (the first tracking; the second pass's re-tracking), then per
  // round K joint searches and the shape search, then K last pose searches; the hypotheses of
  // each report's step.
  const double track = o.pose_particles * o.final_pose_generations;
  const double joint = o.pose_particles * o.pose_generations;
  const double shape = o.shape_particles * o.shape_generations * K;
  const std::size_t per_pass = 8 + static_cast<std::size_t>(o.rounds) * (K + 1) + K;
  const double total = 2 * (8 * track + o.rounds * (K * joint + shape) + K * track);
  ASSERT_EQ(reports.size(), 2 * per_pass);
  double done = 0.0, seconds = 0.0;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const CalibrationProgress& p = reports[i];
    const std::size_t at = i % per_pass;
    SCOPED_TRACE("report " + std::to_string(i));
    EXPECT_EQ(p.pass, static_cast<int>(i / per_pass) + 1);
    EXPECT_EQ(p.passes, 2);
    const std::size_t rounds_end = 8 + static_cast<std::size_t>(o.rounds) * (K + 1);
    if (at < 8) {
      EXPECT_EQ(p.stage, Stage::kTracking);
      EXPECT_EQ(p.step, static_cast<int>(at) + 1);
      EXPECT_EQ(p.steps, 8);
      done += track;
    } else if (at < rounds_end) {
      const int in_round = static_cast<int>(at - 8) % (K + 1);
      EXPECT_EQ(p.stage, Stage::kRounds);
      EXPECT_EQ(p.step, static_cast<int>(at - 8) / (K + 1) + (in_round == K ? 1 : 0));
      EXPECT_EQ(p.steps, o.rounds);
      done += in_round == K ? shape : joint;
    } else {
      EXPECT_EQ(p.stage, Stage::kFinal);
      EXPECT_EQ(p.step, static_cast<int>(at - rounds_end) + 1);
      EXPECT_EQ(p.steps, K);
      done += track;
    }
    if (i + 1 < reports.size()) {
      EXPECT_NEAR(p.fraction, done / total, 1e-12);
      EXPECT_LT(p.fraction, 0.999);
    }
    EXPECT_GE(p.seconds, seconds);
    seconds = p.seconds;
  }
  EXPECT_EQ(reports.back().fraction, 1.0);
  EXPECT_DOUBLE_EQ(done, total);
}

// An exception from the progress callback stops the calibration wherever it is thrown (the first
// tracking, a round, a later pass's re-tracking, the last report) and leaves calibrate(); the
// calibrator then calibrates as a fresh one does.
TEST(ShapeCalibrator, StopsWhenTheProgressCallbackThrows) {
  using Stage = CalibrationProgress::Stage;
  struct Stop {};
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 8, 2);
  ShapeCalibratorOptions o = quick();
  o.passes = 2;
  const CalibrationResult fresh = ShapeCalibrator(o).calibrate(f.observations);
  ShapeCalibrator calibrator(o);
  // Where to stop: the n-th report of (pass, stage), n from 1; {2, kFinal, 5}: the last one.
  struct At {
    int pass;
    Stage stage;
    int nth;
  };
  for (const At at : {At{1, Stage::kTracking, 1}, At{1, Stage::kRounds, 3},
                      At{2, Stage::kTracking, 4}, At{2, Stage::kFinal, 5}}) {
    int seen = 0;
    bool stopped = false;
    calibrator.setProgress([&](const CalibrationProgress& p) {
      if (p.pass == at.pass && p.stage == at.stage && ++seen == at.nth) {
        stopped = true;
        throw Stop{};
      }
    });
    EXPECT_THROW(calibrator.calibrate(f.observations), Stop);
    EXPECT_TRUE(stopped);
    calibrator.setProgress({});
    const CalibrationResult again = calibrator.calibrate(f.observations);
    EXPECT_EQ(again.description, fresh.description) << "stopped in pass " << at.pass;
    EXPECT_EQ(again.evaluations, fresh.evaluations) << "stopped in pass " << at.pass;
  }
}

TEST(ShapeCalibrator, BadInputGetsAClearError) {
  ShapeCalibrator calibrator(quick());
  const Frames f = renderFrames(HandDescription::defaultRight(), 120, 8, 2);
  // No frames.
  EXPECT_NE(messageOf([&] { calibrator.calibrate({}); }).find("no frames"), std::string::npos);
  // No hand in any frame: the same frames with nothing in them.
  std::vector<Observation> empty = f.observations;
  for (Observation& o : empty) {
    std::fill(o.depth.begin(), o.depth.end(), 0.0F);
    std::fill(o.skin.begin(), o.skin.end(), std::uint8_t{0});
  }
  std::string m = messageOf([&] { calibrator.calibrate(empty); });
  EXPECT_NE(m.find("no hand in any of the 8 frames"), std::string::npos) << m;
  EXPECT_THROW(calibrator.calibrate(empty), RuntimeError);
  // Too few frames with a hand: 3 of 8.
  std::vector<Observation> few = empty;
  for (int i = 0; i < 3; ++i)
    few[static_cast<std::size_t>(i)] = f.observations[static_cast<std::size_t>(i)];
  m = messageOf([&] { calibrator.calibrate(few, f.truth); });
  EXPECT_NE(m.find("3 of 8 frames"), std::string::npos) << m;
  EXPECT_NE(m.find("at least 5"), std::string::npos) << m;
  // One pose per frame.
  m = messageOf([&] {
    calibrator.calibrate(f.observations, std::vector<HandPose>(3, HandModel().defaultPose()));
  });
  EXPECT_NE(m.find("8 frames, 3 poses"), std::string::npos) << m;
  EXPECT_THROW(calibrator.calibrate(f.observations, std::vector<HandPose>(3)), InvalidArgument);
}

}  // namespace
}  // namespace handtrack
