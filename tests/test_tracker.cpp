// Tracker: options, staying at the truth of a static frame, a clip within the stated bound,
// determinism, two trackers in two threads, bad observations, a fit to the face declared lost, and
// its states (frames without a hand, losing the hand and finding it elsewhere, a poor fit).
#include <gtest/gtest.h>

#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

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
  blind.objective.lambda = 0.0;            // skin term off and
  blind.objective.thresholds.d_M = 0.01F;  // depth term saturated: no gradient left
  blind.objective.thresholds.d_m = 0.01F;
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

// The state machine: frames without a hand, losing and finding the hand, a poor fit.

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
