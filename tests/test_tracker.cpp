#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <cstdio>
#include <random>

#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/tracker.hpp>

#include "test_support.hpp"

namespace handtrack {
namespace {

HandPose lerp(const HandModel& model, const HandPose& a, const HandPose& b, double t) {
  HandPose p = a;
  p.vector() = (1 - t) * a.vector() + t * b.vector();
  p.setOrientation(a.orientation().slerp(t, b.orientation()));
  return model.clamp(p);
}

TEST(Tracker, OptionsValidation) {
  TrackerOptions o;
  EXPECT_NO_THROW(o.validate());
  o.particles = 0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.tile_size = 4;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.sigma_angle = -1;
  EXPECT_THROW(Tracker(HandModel(), o), InvalidArgument);
  o = {};
  o.lost_frames = 0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.lost_confidence = 1.5;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.initializer.particles = 1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  // A backend that is not available here (no EGL, simulated) is a RuntimeError.
  ::setenv("HANDTRACK_DISABLE_EGL", "1", 1);
  o = {};
  o.renderer.backend = "gl";
  EXPECT_THROW(Tracker(HandModel(), o), RuntimeError);
  ::unsetenv("HANDTRACK_DISABLE_EGL");
  EXPECT_EQ(TrackerOptions{}.particles, 64);
  EXPECT_EQ(TrackerOptions{}.generations, 25);
  EXPECT_EQ(TrackerOptions{}.tile_size, 64);
  EXPECT_EQ(TrackerOptions{}.renderer.backend, "cpu");
}

TEST(Tracker, StaysAtTheGroundTruthOfAStaticFrame) {
  const HandModel model;
  Tracker tracker(model);
  std::mt19937 rng(21);
  HandPose gt = test::randomPose(model, rng, 520.0);
  gt.setOrientation(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0.5).normalized())));
  const Observation obs =
      test::renderedObservation(tracker.renderer(), model, gt, test::vgaCamera());
  tracker.reset(gt);
  for (int frame = 0; frame < 5; ++frame) {
    const TrackResult r = tracker.track(obs);
    EXPECT_EQ(r.frame, frame);
    EXPECT_EQ(r.evaluations, 64 * 25);
    EXPECT_EQ(r.keypoints.size(), 21U);
    EXPECT_LT(eval::phalanxEndpointError(model, r.pose, gt), 1.0) << "frame " << frame;
    EXPECT_NEAR(r.pose.orientation().norm(), 1.0, 1e-12);
  }
}

// A 60-frame clip: from an open hand to a rotated, translated hand with bent fingers.
struct Clip {
  std::vector<HandPose> truth;
  std::vector<Observation> frames;
};

Clip makeClip(const HandModel& model, Renderer& renderer) {
  HandPose a = model.defaultPose();
  HandPose b = a;
  b.setPosition(Eigen::Vector3d(40, -25, 560));
  b.setOrientation(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.3, 1, 0.2).normalized())));
  for (int f = 1; f < 5; ++f) {
    b.setAngle(static_cast<Finger>(f), FingerAngle::kBaseFlexion, 0.2 + 0.25 * f);
    b.setAngle(static_cast<Finger>(f), FingerAngle::kMiddleFlexion, 0.9);
  }
  b.setAngle(Finger::kThumb, FingerAngle::kBaseFlexion, 0.5);
  Clip c;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.5 - 0.5 * std::cos(M_PI * i / 59.0);
    c.truth.push_back(lerp(model, a, b, t));
    c.frames.push_back(
        test::renderedObservation(renderer, model, c.truth.back(), test::vgaCamera()));
  }
  return c;
}

double meanError(const HandModel& model, const Clip& clip, const TrackerOptions& options) {
  Tracker tracker(model, options);
  tracker.reset(clip.truth.front());
  double sum = 0;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    sum += eval::phalanxEndpointError(model, tracker.track(clip.frames[i]).pose, clip.truth[i]);
  }
  return sum / static_cast<double>(clip.frames.size());
}

TEST(Tracker, TracksAClipWithinTheStatedBound) {
  const HandModel model;
  auto renderer = createRenderer();
  const Clip clip = makeClip(model, *renderer);
  TrackerOptions reduced;
  reduced.particles = 32;
  reduced.generations = 15;
  const double error = meanError(model, clip, reduced);
  RecordProperty("mean_delta_mm", std::to_string(error));
  std::printf("mean delta %.3f mm\n", error);
  // Measured 4.7 mm (seed 1, this clip: 60 frames from an open hand to a turned, bent one);
  // the bound leaves room for other instruction sets.
  constexpr double kBound = 8.0;
  EXPECT_LT(error, kBound);

  // The bound is not loose: without optimisation (best of the initial swarm only) or with a
  // blind objective the error is far above it (without re-initialisation, which would search).
  reduced.auto_initialize = false;
  TrackerOptions no_search = reduced;
  no_search.generations = 1;
  no_search.particles = 1;
  const double no_search_error = meanError(model, clip, no_search);
  std::printf("no search %.3f mm\n", no_search_error);
  EXPECT_GT(no_search_error, 2.0 * kBound);
  TrackerOptions blind = reduced;
  blind.objective.lambda = 0.0;  // skin term off and
  blind.objective.d_M = 0.01F;   // depth term saturated: no gradient left
  blind.objective.d_m = 0.01F;
  const double blind_error = meanError(model, clip, blind);
  std::printf("blind objective %.3f mm\n", blind_error);
  EXPECT_GT(blind_error, 2.0 * kBound);
}

TEST(Tracker, IsDeterministic) {
  const HandModel model;
  auto renderer = createRenderer();
  const Clip clip = makeClip(model, *renderer);
  auto run = [&](std::uint64_t seed) {
    TrackerOptions o;
    o.particles = 16;
    o.generations = 6;
    o.seed = seed;
    Tracker t(model, o);
    t.reset(clip.truth.front());
    std::vector<HandPose> out;
    for (std::size_t i = 20; i < 25; ++i) out.push_back(t.track(clip.frames[i]).pose);
    return out;
  };
  const auto a = run(1), b = run(1), c = run(2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Tracker, BadObservationsThrow) {
  const HandModel model;
  Tracker tracker(model);
  Observation o =
      test::renderedObservation(tracker.renderer(), model, model.defaultPose(), test::vgaCamera());
  o.depth.resize(10);
  EXPECT_THROW(tracker.track(o), InvalidArgument);
  HandPose bad = model.defaultPose();
  bad[HandPose::kQuaternionW] = std::nan("");
  EXPECT_THROW(tracker.reset(bad), InvalidArgument);
}

}  // namespace
}  // namespace handtrack
