// Shared by the calibration tests (test_shape_calibrator.cpp, test_online_calibration.cpp):
// frames of the synthetic sequence, a hand of another shape, a quick calibrator configuration.
#pragma once

#include <exception>
#include <string>
#include <vector>

#include <handtrack/hand_model.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/synth/sequence.hpp>

#include "test_support.hpp"

namespace handtrack::test {

// Frames of the synthetic sequence rendered with `truth`: every `step`-th of `count` frames of
// a `length`-frame sequence, with the ground-truth poses.
struct Frames {
  std::vector<Observation> observations;
  std::vector<HandPose> truth;
};

inline Frames renderFrames(const HandDescription& truth, int length, int count, int step) {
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

// A hand 0.9 × the default with fingers × (1, 1.1, 0.92, 1.06, 0.9), thumb to pinky.
inline ShapeParameters variant() {
  ShapeParameters s;
  s.scale = 0.9;
  s.finger_length = {1.0, 1.1, 0.92, 1.06, 0.9};
  return s;
}

// A quick configuration for the tests that check rules rather than accuracy.
inline ShapeCalibratorOptions quick() {
  ShapeCalibratorOptions o;
  o.rounds = 2;
  o.pose_particles = 32;
  o.pose_generations = 8;
  o.final_pose_generations = 4;
  o.shape_particles = 16;
  o.shape_generations = 8;
  o.max_frames = 6;
  return o;
}

// What `call` throws (its what()), or "no exception".
template <typename Call>
inline std::string messageOf(Call&& call) {
  try {
    call();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no exception";
}

}  // namespace handtrack::test
