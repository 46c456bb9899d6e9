// PoseInitializer (single-frame estimation from no prior): seeded synthetic frames, following the
// observed blob, determinism, options. The Tracker's states are in test_tracker.cpp.
#include <gtest/gtest.h>

#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/pose_initializer.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/synth/sequence.hpp>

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

}  // namespace
}  // namespace handtrack
