// ShapeCalibrator: recovers a known shape from synthetic frames, keeps to its bounds, is
// deterministic, and rejects bad input with clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/synth/sequence.hpp>

#include "test_support.hpp"

namespace handtrack {
namespace {

// Frames of the synthetic sequence rendered with `truth`: every `step`-th of `count` frames of
// a `length`-frame sequence, with the ground-truth poses.
struct Frames {
  std::vector<Observation> observations;
  std::vector<HandPose> truth;
};

Frames renderFrames(const HandDescription& truth, int length, int count, int step) {
  const HandModel model(truth);
  auto renderer = test::cpuRenderer();
  synth::SequenceOptions so;
  so.frames = length;
  synth::SyntheticSequence seq(model, *renderer, so);
  Frames f;
  for (int i = 0; i < count; ++i) {
    synth::SyntheticFrame fr = seq.frame(i * step);
    f.observations.push_back(fr.observation);
    f.truth.push_back(fr.truth);
  }
  return f;
}

ShapeParameters variant() {
  ShapeParameters s;
  s.scale = 0.9;
  s.finger_length = {1.0, 1.1, 0.92, 1.06, 0.9};
  return s;
}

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
  o.min_confidence = 1.0;
  expectField(o, "min_confidence");
  EXPECT_THROW(ShapeCalibrator{o}, InvalidArgument);
}

TEST(ShapeCalibrator, RecoversAKnownShapeFromSyntheticFrames) {
  const ShapeParameters truth_shape = variant();
  const HandDescription truth = truth_shape.apply(HandDescription::defaultRight());
  // 40 consecutive frames of a 120-frame sequence: open hand, waving, the palm turning.
  const Frames f = renderFrames(truth, 120, 40, 1);
  ShapeCalibratorOptions o;
  ShapeCalibrator calibrator(o);
  const CalibrationResult r = calibrator.calibrate(f.observations);
  const ShapeMeasures want = ShapeMeasures::of(truth);
  std::cout << r.briefReport() << "\n";
  EXPECT_NEAR(r.shape.scale, truth_shape.scale, 0.02 * truth_shape.scale);
  for (int k = 0; k < kNumFingers; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_NEAR(r.measures.finger_length_mm[i], want.finger_length_mm[i], 3.0) << "finger " << k;
  }
  // The fit got better than with the default hand.
  EXPECT_GT(r.final_confidence, r.initial_confidence);
  EXPECT_LT(r.final_energy, r.initial_energy);
  EXPECT_GE(static_cast<int>(r.frames.size()), o.min_frames);
  EXPECT_LE(static_cast<int>(r.frames.size()), o.max_frames);
}

}  // namespace
}  // namespace handtrack
