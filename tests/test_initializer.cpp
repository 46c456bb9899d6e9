// PoseInitializer (single-frame estimation) and the Tracker's states: initialisation from no
// prior, loss detection, recovery after the hand leaves the view, frames without a hand.
#include <gtest/gtest.h>

#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/pose_initializer.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/synth/sequence.hpp>
#include <handtrack/tracker.hpp>

#include "support/test_support.hpp"

#include <cstdio>

namespace handtrack {
namespace {

// Share of `frames` frames of the default sequence (spread over it) whose estimate from no
// prior lies within 40 mm (mean keypoint distance) of the ground truth.
double shareWithin40mm(const HandModel& model, Renderer& renderer, const InitializerOptions& o,
                       int frames) {
  synth::SyntheticSequence sequence(model, renderer);
  PoseInitializer initializer(model, renderer, o);
  int within = 0;
  for (int k = 0; k < frames; ++k) {
    const synth::SyntheticFrame f = sequence.frame(k * sequence.size() / frames + 3);
    const InitializerResult r = initializer.estimate(f.observation);
    EXPECT_TRUE(r.hand_found);
    const double e = eval::keypointError(model, r.pose, f.truth);
    within += e <= 40.0;
  }
  return static_cast<double>(within) / frames;
}

TEST(PoseInitializer, EstimatesSeededSyntheticFramesFromNoPrior) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  // Measured 12/12 with the defaults (handtrack_reproduce --experiment init: 96-97 % of all
  // estimates over 45 frames); the bound leaves room for one or two hard frames.
  const double share = shareWithin40mm(model, *renderer, InitializerOptions{}, 12);
  std::printf("default initialiser: %.0f %% within 40 mm\n", 100.0 * share);
  EXPECT_GE(share, 10.0 / 12.0);

  // The bound is not loose: one start, hardly any search, no mirror test fails it.
  InitializerOptions crippled;
  crippled.roll_steps = 1;
  crippled.both_sides = false;
  crippled.closed_hands = false;
  crippled.screening_generations = 1;
  crippled.refined_starts = 1;
  crippled.refinement_generations = 2;
  crippled.test_mirrored = false;
  const double crippled_share = shareWithin40mm(model, *renderer, crippled, 12);
  std::printf("crippled initialiser: %.0f %% within 40 mm\n", 100.0 * crippled_share);
  EXPECT_LT(crippled_share, 10.0 / 12.0);
}

TEST(PoseInitializer, FollowsTheObservedBlobAndIsDeterministic) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  HandPose truth = model.defaultPose();
  truth.setPosition(Eigen::Vector3d(-120.0, 60.0, 700.0));  // far from the default pose
  const Observation obs = test::renderedObservation(*renderer, model, truth, test::vgaCamera());
  PoseInitializer initializer(model, *renderer);
  const InitializerResult a = initializer.estimate(obs);
  ASSERT_TRUE(a.hand_found);
  EXPECT_LT(eval::keypointError(model, a.pose, truth), 20.0);
  EXPECT_LT((a.centroid_mm - truth.position()).norm(), 60.0);
  EXPECT_GT(a.confidence, 0.6);
  EXPECT_EQ(a.evaluations, InitializerOptions{}.evaluations());
  const InitializerResult b = initializer.estimate(obs);
  EXPECT_EQ(a.pose, b.pose);
  EXPECT_EQ(a.energy, b.energy);
  // No depth reading: no hand, no exception.
  Observation empty = obs;
  std::fill(empty.depth.begin(), empty.depth.end(), 0.0F);
  EXPECT_FALSE(initializer.estimate(empty).hand_found);
}

TEST(PoseInitializer, OptionsValidation) {
  EXPECT_NO_THROW(InitializerOptions{}.validate());
  InitializerOptions o;
  o.roll_steps = 0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.position_window_mm = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  EXPECT_EQ(InitializerOptions{}.starts(), 32);
}

Observation emptyObservation(const CameraIntrinsics& cam) {
  Observation o;
  o.camera = cam;
  o.depth.assign(static_cast<std::size_t>(cam.width * cam.height), 0.0F);
  o.skin.assign(o.depth.size(), 0);
  o.roi = {0, 0, cam.width, cam.height};
  return o;
}

TEST(TrackerStates, FramesWithoutAHandNeverThrow) {
  const HandModel model;
  Tracker tracker(model);
  const CameraIntrinsics cam = test::vgaCamera();
  Observation empty = emptyObservation(cam);
  TrackResult r = tracker.track(empty);
  EXPECT_EQ(r.state, TrackerState::kNoHand);
  EXPECT_EQ(r.confidence, 0.0);
  EXPECT_EQ(r.keypoints.size(), 21U);
  empty.roi = {};  // an empty ROI is no hand too
  EXPECT_EQ(tracker.track(empty).state, TrackerState::kNoHand);
  // A tiny blob (3 x 3 px of skin and depth) is no hand.
  Observation tiny = emptyObservation(cam);
  for (int y = 200; y < 203; ++y) {
    for (int x = 300; x < 303; ++x) {
      tiny.depth[static_cast<std::size_t>(y * cam.width + x)] = 600.0F;
      tiny.skin[static_cast<std::size_t>(y * cam.width + x)] = 1;
    }
  }
  tiny.roi = {290, 190, 23, 23};
  r = tracker.track(tiny);
  EXPECT_TRUE(r.state == TrackerState::kNoHand || r.state == TrackerState::kInitialising)
      << toString(r.state);
  // A hand cut by the image border initialises without an exception.
  HandPose edge = model.defaultPose();
  edge.setPosition(Eigen::Vector3d(-290.0, 0.0, 600.0));
  auto renderer = test::cpuRenderer();
  Observation border = test::renderedObservation(*renderer, model, edge, cam);
  border.roi.width += border.roi.x;  // clip the ROI to the image, as the builder does
  border.roi.x = 0;
  ASSERT_GT(std::count(border.skin.begin(), border.skin.end(), 1), 500);
  r = tracker.track(border);
  EXPECT_EQ(r.state, TrackerState::kInitialising);
  EXPECT_TRUE(r.pose.vector().allFinite());
  // Bad images still throw: they break the contract, they are not a missing hand.
  Observation bad = emptyObservation(cam);
  bad.depth.pop_back();
  EXPECT_THROW(tracker.track(bad), InvalidArgument);
  bad.roi = {};  // with an empty ROI too
  EXPECT_THROW(tracker.track(bad), InvalidArgument);
}

TEST(TrackerStates, StartsByItselfLosesTheHandAndRecoversElsewhere) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  synth::SequenceOptions near_options;
  near_options.frames = 360;
  synth::SyntheticSequence near(model, *renderer, near_options);
  synth::SequenceOptions far_options = near_options;
  far_options.distance_mm = 800.0;  // the hand comes back 30 cm further away
  synth::SyntheticSequence far(model, *renderer, far_options);

  Tracker tracker(model);  // no reset(pose): it must start by itself
  std::vector<TrackerState> states;
  std::vector<double> errors;
  for (int i = 0; i < 15; ++i) {
    const synth::SyntheticFrame f = near.frame(i);
    const TrackResult r = tracker.track(f.observation);
    states.push_back(r.state);
    errors.push_back(eval::phalanxEndpointError(model, r.pose, f.truth));
  }
  EXPECT_EQ(states.front(), TrackerState::kInitialising);
  for (int i = 1; i < 15; ++i) EXPECT_EQ(states[i], TrackerState::kTracking) << "frame " << i;
  EXPECT_LT(eval::percentile(std::vector<double>(errors.begin() + 3, errors.end()), 0.5), 10.0);

  // The hand vanishes for 10 frames.
  const Observation empty = emptyObservation(near.options().camera);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(tracker.track(empty).state, TrackerState::kNoHand);

  // ... and returns elsewhere (frames 100-114 of the sequence at 0.8 m).
  states.clear();
  errors.clear();
  for (int i = 100; i < 115; ++i) {
    const synth::SyntheticFrame f = far.frame(i);
    const TrackResult r = tracker.track(f.observation);
    states.push_back(r.state);
    errors.push_back(eval::phalanxEndpointError(model, r.pose, f.truth));
  }
  EXPECT_EQ(states.front(), TrackerState::kInitialising);
  EXPECT_EQ(states.back(), TrackerState::kTracking);
  // Back under the tracking bound within 3 frames of the return.
  for (std::size_t i = 3; i < errors.size(); ++i) EXPECT_LT(errors[i], 12.0) << "frame " << i;
}

TEST(TrackerStates, APoorFitIsDeclaredLostAndReinitialised) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  synth::SyntheticSequence sequence(model, *renderer);
  TrackerOptions o;
  o.lost_frames = 3;
  o.position_window_mm = 10.0;  // the swarm cannot walk to the hand by itself
  o.sigma_position_mm = 1.0;
  Tracker tracker(model, o);
  HandPose wrong = sequence.groundTruth(0);
  wrong.setPosition(wrong.position() + Eigen::Vector3d(150.0, 0.0, 0.0));
  tracker.reset(wrong);
  std::vector<TrackerState> states;
  double last_error = 0.0;
  for (int i = 0; i < 8; ++i) {
    const synth::SyntheticFrame f = sequence.frame(i);
    const TrackResult r = tracker.track(f.observation);
    states.push_back(r.state);
    last_error = eval::phalanxEndpointError(model, r.pose, f.truth);
    if (i < 3) {
      EXPECT_LT(r.confidence, o.lost_confidence) << "frame " << i;
    }
  }
  EXPECT_EQ(states[0], TrackerState::kTracking);
  EXPECT_EQ(states[1], TrackerState::kTracking);
  EXPECT_EQ(states[2], TrackerState::kLost);
  EXPECT_EQ(states[3], TrackerState::kInitialising);
  EXPECT_EQ(states[7], TrackerState::kTracking);
  EXPECT_LT(last_error, 12.0);

  // Without automatic initialisation it reports the loss and keeps going.
  o.auto_initialize = false;
  Tracker manual(model, o);
  manual.reset(wrong);
  for (int i = 0; i < 6; ++i) {
    const TrackerState s = manual.track(sequence.frame(i).observation).state;
    EXPECT_NE(s, TrackerState::kInitialising);
  }
  EXPECT_STREQ(toString(TrackerState::kLost), "lost");
  EXPECT_STREQ(toString(TrackerState::kNoHand), "no_hand");
}

}  // namespace
}  // namespace handtrack
