#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <thread>

#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/synth/sequence.hpp>
#include <handtrack/tracker.hpp>

#include "support/test_support.hpp"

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
  o.renderer.backend = RendererBackend::kGl;
  EXPECT_THROW(Tracker(HandModel(), o), RuntimeError);
  ::unsetenv("HANDTRACK_DISABLE_EGL");
  EXPECT_EQ(TrackerOptions{}.particles, 64);
  EXPECT_EQ(TrackerOptions{}.generations, 25);
  EXPECT_EQ(TrackerOptions{}.tile_size, 64);
  EXPECT_EQ(TrackerOptions{}.renderer.backend, RendererBackend::kCpu);
  // The CPU backend by default, named rather than chosen by "auto"; an explicit kAuto is
  // honoured (the renderer says auto chose it, and why).
  EXPECT_EQ(Tracker(HandModel()).renderer().info().find("[auto"), std::string::npos);
  o = {};
  o.renderer.backend = RendererBackend::kAuto;
  EXPECT_NE(Tracker(HandModel(), o).renderer().info().find("[auto: "), std::string::npos);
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

// Thread rule (tracker.hpp): one Tracker per thread, distinct Trackers concurrently, sharing
// one HandModel. Two Trackers run in two threads at once give bit-identical results (states,
// poses, energies, confidences, keypoints) to the same two run one after the other: no hidden
// shared state (a static scratch buffer, a global random engine) couples them. One of them
// initialises by itself (PoseInitializer), the other starts from the truth.
TEST(Tracker, TwoTrackersInTwoThreadsMatchTheSameTwoInSequence) {
  const HandModel model;
  auto renderer = createRenderer();
  const Clip clip = makeClip(model, *renderer);
  struct Run {
    std::uint64_t seed;
    bool from_truth;
    std::vector<TrackResult> results;
  };
  const auto track = [&](Run& run) {
    TrackerOptions o;
    o.particles = 16;
    o.generations = 6;
    o.seed = run.seed;
    o.renderer.threads = 2;
    Tracker t(model, o);
    if (run.from_truth) t.reset(clip.truth.front());
    run.results.clear();
    for (std::size_t i = 0; i < 12; ++i) run.results.push_back(t.track(clip.frames[i]));
  };
  std::vector<Run> in_sequence = {{3, false, {}}, {11, true, {}}};
  for (Run& r : in_sequence) track(r);
  std::vector<Run> concurrent = in_sequence;
  {
    std::thread a([&] { track(concurrent[0]); });
    std::thread b([&] { track(concurrent[1]); });
    a.join();
    b.join();
  }
  for (std::size_t k = 0; k < in_sequence.size(); ++k) {
    SCOPED_TRACE("tracker " + std::to_string(k));
    ASSERT_EQ(concurrent[k].results.size(), in_sequence[k].results.size());
    for (std::size_t i = 0; i < in_sequence[k].results.size(); ++i) {
      const TrackResult& want = in_sequence[k].results[i];
      const TrackResult& got = concurrent[k].results[i];
      EXPECT_EQ(got.state, want.state) << "frame " << i;
      EXPECT_EQ(got.pose, want.pose) << "frame " << i;
      // Bit-identical, not merely close.
      EXPECT_EQ(std::memcmp(&got.energy, &want.energy, sizeof want.energy), 0) << "frame " << i;
      EXPECT_EQ(std::memcmp(&got.confidence, &want.confidence, sizeof want.confidence), 0)
          << "frame " << i;
      EXPECT_EQ(got.keypoints, want.keypoints) << "frame " << i;
    }
  }
  // The two trackers differ from each other, so the comparison above could fail.
  EXPECT_NE(in_sequence[0].results.back().pose, in_sequence[1].results.back().pose);
  EXPECT_EQ(in_sequence[0].results.front().state, TrackerState::kInitialising);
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

// A real scene: the face and torso behind the hand. The tracker is started on the face (as
// after a jump onto the wrong surface): the hand model cannot explain a head, the fit stays poor,
// tracking is declared lost within lost_frames, and the frame after that re-initialises on the
// hand, since the builder, told nothing by handPrior(), searches the whole image again.
TEST(TrackerScenes, AFitToTheFaceIsDeclaredLostAndReinitialisedOnTheHand) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  synth::SequenceOptions so;
  so.frames = 40;
  so.distance_mm = 700;
  so.scene.body = true;
  so.scene.forearm = synth::Forearm::kBare;
  synth::SyntheticSequence sequence(model, *renderer, so);
  synth::SyntheticFrame frame = sequence.frame(0);
  const CameraIntrinsics& cam = frame.observation.camera;
  // The face's front: the mean of the head's readings, 30 mm further in.
  Eigen::Vector3d face = Eigen::Vector3d::Zero();
  int head = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * cam.width + x;
      if (frame.scene_labels[p] == static_cast<std::uint8_t>(synth::SceneLabel::kHead) &&
          frame.scene_depth[p] > 0.0F) {
        face += cam.backProject(x, y, static_cast<double>(frame.scene_depth[p]));
        ++head;
      }
    }
  }
  ASSERT_GT(head, 500);
  face /= head;
  face.z() += 30.0;

  TrackerOptions options;
  Tracker tracker(model, options);
  HandPose on_face = sequence.groundTruth(0);
  on_face.setPosition(face);
  tracker.reset(on_face);
  ObservationBuilder builder;
  Observation obs;
  int first_lost = -1, first_init = -1;
  TrackResult r;
  for (int i = 0; i < so.frames; ++i) {
    sequence.frame(i, frame);
    const cv::Mat color(cam.height, cam.width, CV_8UC3, frame.color_bgr.data());
    const cv::Mat depth(cam.height, cam.width, CV_32FC1, frame.scene_depth.data());
    const std::optional<HandPrior> prior = tracker.handPrior();
    if (i == 0) {
      ASSERT_TRUE(prior.has_value());  // tracking from the face
    }
    BuildReport report;
    builder.build(color, depth, cam, obs, prior, &report);
    r = tracker.track(obs);
    if (r.state == TrackerState::kLost && first_lost < 0) first_lost = i;
    if (r.state == TrackerState::kInitialising && first_init < 0) {
      first_init = i;
      EXPECT_FALSE(prior.has_value()) << "a re-initialising frame is built without a prior";
    }
    if (first_lost < 0) {
      EXPECT_GT(eval::keypointError(model, r.pose, frame.truth), 60.0)
          << "frame " << i << ": the fit is still on the face, not the hand";
    }
  }
  ASSERT_GE(first_lost, 0) << "the fit to the face was never declared lost";
  EXPECT_LE(first_lost, options.lost_frames - 1);
  EXPECT_EQ(first_init, first_lost + 1);
  EXPECT_EQ(r.state, TrackerState::kTracking);
  EXPECT_LT(eval::keypointError(model, r.pose, frame.truth), 20.0)
      << "re-initialised and tracking on the hand";
}

}  // namespace
}  // namespace handtrack
