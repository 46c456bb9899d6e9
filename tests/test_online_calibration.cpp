// OnlineShapeCalibration: the first frames kept while tracking, calibrated in the foreground or
// on a thread of its own, and handed over to a tracker with the fit. Also in the
// ThreadSanitizer build (its calibration thread).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/tracker.hpp>

#include "support/calibration_frames.hpp"

namespace handtrack {
namespace {

using test::Frames;
using test::messageOf;
using test::quick;
using test::renderFrames;
using test::variant;

// Eight frames, the quick calibrator, no hand-over: the live programs' way.
OnlineCalibrationOptions liveOptions() {
  OnlineCalibrationOptions oc;
  oc.frames = 8;
  oc.hand_over = false;
  oc.calibrator = quick();
  return oc;
}

// Adds the first 8 frames with their true poses as the tracker's (confidence 0.8).
void addTruth(OnlineShapeCalibration& online, const Frames& f) {
  for (std::size_t i = 0; i < 8; ++i) {
    TrackResult r;
    r.state = TrackerState::kTracking;
    r.pose = f.truth[i];
    r.confidence = 0.8;
    online.add(f.observations[i], r);
  }
}

// OnlineShapeCalibration: keeps the first `frames` tracked frames and says when the calibration
// is due, calibrates them exactly as ShapeCalibrator does from the tracker's poses, refuses a
// hand-over to a tracker of another model, and hands over by tracking the kept frames again with
// the fit from the start given (the same pose as doing it by hand).
TEST(OnlineShapeCalibration, CalibratesTheFirstFramesAndHandsOverToTheFit) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 10, 2);
  OnlineCalibrationOptions oc;
  oc.frames = 8;
  oc.calibrator = quick();
  OnlineShapeCalibration online(oc);
  TrackerOptions to;
  to.auto_initialize = false;
  Tracker tracker(HandModel(), to);
  tracker.reset(f.truth.front());
  std::vector<HandPose> poses;
  std::vector<double> confidences;
  for (int i = 0; i < 10; ++i) {
    const Observation& o = f.observations[static_cast<std::size_t>(i)];
    const TrackResult r = tracker.track(o);
    EXPECT_EQ(online.add(o, r), i == 7) << "frame " << i;
    EXPECT_EQ(online.due(), i >= 7) << "frame " << i;
    EXPECT_EQ(online.kept(), std::min(i + 1, 8)) << "frame " << i;
    if (i < 8) {
      poses.push_back(r.pose);
      confidences.push_back(r.confidence);
    }
  }
  EXPECT_FALSE(online.calibrated());
  EXPECT_FALSE(online.handOverPending());
  const CalibrationResult fit = online.calibrate();
  const std::vector<Observation> kept(f.observations.begin(), f.observations.begin() + 8);
  const CalibrationResult direct = ShapeCalibrator(quick()).calibrate(kept, poses, confidences);
  EXPECT_EQ(fit.description, direct.description);
  EXPECT_EQ(fit.evaluations, direct.evaluations);
  EXPECT_TRUE(online.calibrated());
  EXPECT_FALSE(online.due());
  EXPECT_EQ(online.kept(), 0);
  EXPECT_FALSE(online.add(f.observations[8], tracker.track(f.observations[8])));
  EXPECT_TRUE(online.handOverPending());
  try {
    online.handOver(tracker);
    ADD_FAILURE() << "a tracker of the old model was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("not the calibrated one"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(online.handOverPending());
  Tracker handed(HandModel(fit.description), to);
  EXPECT_EQ(online.handOver(handed, f.truth.front()), 8);
  Tracker by_hand(HandModel(fit.description), to);
  by_hand.reset(f.truth.front());
  for (const Observation& o : kept) by_hand.track(o);
  EXPECT_EQ(handed.current(), by_hand.current());
  EXPECT_NE(handed.current(), tracker.current());
  EXPECT_FALSE(online.handOverPending());
  EXPECT_EQ(online.handOver(handed), 0);  // nothing pending: untouched
  EXPECT_EQ(handed.current(), by_hand.current());
  EXPECT_THROW(online.calibrate(), RuntimeError);
}

// startCalibration(): the same fit as calibrate(), on a thread of its own; meanwhile nothing
// is kept and nothing else starts; wait() takes the result, or the calibration's error after
// which the frames are still kept and may be calibrated again.
TEST(OnlineShapeCalibration, CalibratesInTheBackgroundAsInTheForeground) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 9, 2);
  const OnlineCalibrationOptions oc = liveOptions();
  OnlineShapeCalibration foreground(oc);
  OnlineShapeCalibration background(oc);
  EXPECT_NE(messageOf([&] { background.startCalibration(); }).find("no frame was added"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { background.wait(); }).find("no calibration was started"),
            std::string::npos);
  TrackerOptions to;
  to.auto_initialize = false;
  Tracker tracker(HandModel(), to);
  tracker.reset(f.truth.front());
  for (int i = 0; i < 8; ++i) {
    const Observation& o = f.observations[static_cast<std::size_t>(i)];
    const TrackResult r = tracker.track(o);
    foreground.add(o, r);
    background.add(o, r);
  }
  EXPECT_FALSE(background.calibrating());
  EXPECT_FALSE(background.finished());
  EXPECT_EQ(background.progress(), 0.0);
  background.startCalibration();
  EXPECT_TRUE(background.calibrating());
  EXPECT_FALSE(background.due());
  EXPECT_FALSE(background.add(f.observations[8], tracker.track(f.observations[8])));
  EXPECT_EQ(background.kept(), 8);
  EXPECT_NE(messageOf([&] { background.calibrate(); }).find("has not been waited for"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { background.startCalibration(); }).find("has not been waited for"),
            std::string::npos);
  // Meanwhile the same fit on this thread, and a third thread reading progress() while the
  // background fit writes it: it never decreases and stays within [0, 1]. finished() turns
  // true by itself (the deadline only keeps a broken build from hanging).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  std::thread poller([&] {
    double progress = 0.0;
    while (!background.finished() && std::chrono::steady_clock::now() < deadline) {
      const double now = background.progress();
      EXPECT_GE(now, progress);
      EXPECT_LE(now, 1.0);
      progress = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  EXPECT_EQ(foreground.progress(), 0.0);
  const CalibrationResult direct = foreground.calibrate();
  EXPECT_EQ(foreground.progress(), 1.0);
  poller.join();
  ASSERT_TRUE(background.finished());
  EXPECT_EQ(background.progress(), 1.0);
  EXPECT_TRUE(background.calibrating());
  const CalibrationResult fit = background.wait();
  EXPECT_EQ(fit.description, direct.description);
  EXPECT_EQ(fit.evaluations, direct.evaluations);
  EXPECT_TRUE(background.calibrated());
  EXPECT_FALSE(background.calibrating());
  EXPECT_FALSE(background.finished());
  EXPECT_EQ(background.kept(), 0);
  EXPECT_THROW(background.wait(), RuntimeError);
  EXPECT_THROW(background.startCalibration(), RuntimeError);

  // Six frames without a hand: wait() throws the calibrator's error and nothing has changed.
  OnlineShapeCalibration no_hand(oc);
  TrackResult none;
  none.state = TrackerState::kNoHand;
  for (int i = 0; i < 6; ++i) no_hand.add(f.observations[static_cast<std::size_t>(i)], none);
  no_hand.startCalibration();
  const std::string m = messageOf([&] { no_hand.wait(); });
  EXPECT_NE(m.find("0 of 6 frames"), std::string::npos) << m;
  EXPECT_EQ(no_hand.progress(), 0.0);  // it failed before its first report
  EXPECT_FALSE(no_hand.calibrating());
  EXPECT_FALSE(no_hand.calibrated());
  EXPECT_EQ(no_hand.kept(), 6);
  no_hand.startCalibration();  // may start again

  // Moved and destroyed while a calibration that succeeds runs: each waits for it (the
  // ThreadSanitizer build checks that nothing it reads goes first).
  OnlineShapeCalibration running(oc), busy(oc);
  addTruth(running, f);
  addTruth(busy, f);
  running.startCalibration();
  busy.startCalibration();
  OnlineShapeCalibration moved(std::move(running));
  EXPECT_TRUE(moved.calibrating());
  moved = std::move(busy);  // waits for moved's own calibration, takes busy's
  EXPECT_TRUE(moved.calibrating());
  EXPECT_GT(moved.wait().final_confidence, 0.5);
  OnlineShapeCalibration left(oc);
  addTruth(left, f);
  left.startCalibration();  // destroyed at the end of the test while it runs
}

// takeOver(): the fit's first frame after a background calibration, tracked from the fit's own
// initialisation (the observation built for a tracker without a prior) and from the old model's
// pose (built with that pose's prior); the better confidence is kept, and the tracker goes on
// exactly as that start alone would have (this frame and the next equal the same tracking by
// hand). A pose 150 mm off (a lost hand) loses to the initialisation; where one start sees no
// hand the other wins; without a pose the fit initialises; with a hand-over pending it refuses.
TEST(OnlineShapeCalibration, TakesOverFromThePoseOrItsOwnInitialisationWhicheverFitsBetter) {
  const Frames f = renderFrames(variant().apply(HandDescription::defaultRight()), 120, 10, 1);
  const OnlineCalibrationOptions oc = liveOptions();
  OnlineShapeCalibration online(oc);
  TrackerOptions to;
  Tracker old_model(HandModel(), to);
  old_model.reset(f.truth.front());
  HandPose last;
  for (int i = 0; i < 8; ++i) {
    const Observation& o = f.observations[static_cast<std::size_t>(i)];
    const TrackResult r = old_model.track(o);
    online.add(o, r);
    last = r.pose;
  }
  const Observation& next = f.observations[8];
  const Observation& after = f.observations[9];
  Observation no_hand = next;
  std::fill(no_hand.skin.begin(), no_hand.skin.end(), std::uint8_t{0});
  enum class Blind { kNone, kFresh, kFollowed };  // which start sees no hand
  Blind blind = Blind::kNone;
  std::vector<bool> with_prior;  // per call: the tracker's handPrior() was set
  const auto observe = [&](const Tracker& t) -> const Observation& {
    const bool prior = t.handPrior().has_value();
    with_prior.push_back(prior);
    return (prior ? blind == Blind::kFollowed : blind == Blind::kFresh) ? no_hand : next;
  };
  EXPECT_NE(
      messageOf([&] { online.takeOver(old_model, last, observe); }).find("nothing was calibrated"),
      std::string::npos);
  const HandModel fit(online.calibrate().description);
  EXPECT_NE(
      messageOf([&] { online.takeOver(old_model, last, observe); }).find("not the calibrated one"),
      std::string::npos);
  EXPECT_THROW(online.takeOver(old_model, last, observe), InvalidArgument);

  // One start by hand: its results on `next` (or no_hand) and on `after`.
  struct Run {
    TrackResult first, second;
  };
  const auto byHand = [&](const std::optional<HandPose>& from, bool sees_no_hand) {
    Tracker t(fit, to);
    if (from) t.reset(*from);
    Run run;
    run.first = t.track(sees_no_hand ? no_hand : next);
    run.second = t.track(after);
    return run;
  };
  HandPose lost = last;
  lost[HandPose::kPositionX] += 150.0;
  EXPECT_GT(byHand(std::nullopt, false).first.confidence,
            byHand(lost, false).first.confidence + 0.2);
  struct Case {
    std::optional<HandPose> from;
    Blind blind;
    bool reinitialised;
  };
  for (const Case& c : {Case{last, Blind::kFresh, false}, Case{last, Blind::kFollowed, true},
                        Case{lost, Blind::kNone, true}, Case{std::nullopt, Blind::kNone, true},
                        Case{last, Blind::kNone, false}}) {
    blind = c.blind;
    with_prior.clear();
    Tracker tracker(fit, to);
    const FrameTrack t = online.takeOver(tracker, c.from, observe);
    const std::vector<bool> want_priors =
        c.from ? std::vector<bool>{false, true} : std::vector<bool>{false};
    EXPECT_EQ(with_prior, want_priors);
    const Run fresh = byHand(std::nullopt, c.blind == Blind::kFresh);
    const Run followed = c.from ? byHand(c.from, c.blind == Blind::kFollowed) : Run{};
    const bool want_fresh = !c.from || (fresh.first.state != TrackerState::kNoHand &&
                                        (followed.first.state == TrackerState::kNoHand ||
                                         fresh.first.confidence > followed.first.confidence));
    EXPECT_EQ(t.reinitialised, want_fresh);
    if (c.from && c.blind != Blind::kNone) {
      EXPECT_EQ(t.reinitialised, c.reinitialised);
    }
    const Run& want = want_fresh ? fresh : followed;
    EXPECT_EQ(t.result.pose, want.first.pose);
    EXPECT_EQ(t.result.confidence, want.first.confidence);
    EXPECT_EQ(t.evaluations, followed.first.evaluations + fresh.first.evaluations);
    // It goes on as the start it kept would have alone.
    const TrackResult second = tracker.track(after);
    EXPECT_EQ(second.pose, want.second.pose);
    EXPECT_EQ(second.frame, want.second.frame);
    EXPECT_EQ(second.state, want.second.state);
  }
  // The pose lost by 150 mm and the missing pose initialise (above, want_fresh agrees).
  Tracker from_lost(fit, to);
  EXPECT_TRUE(online.takeOver(from_lost, lost, observe).reinitialised);

  // With hand_over on, the kept frames are handOver()'s.
  OnlineCalibrationOptions with_hand_over = oc;
  with_hand_over.hand_over = true;
  OnlineShapeCalibration pending(with_hand_over);
  addTruth(pending, f);
  Tracker handed(HandModel(pending.calibrate().description), to);
  EXPECT_NE(messageOf([&] { pending.takeOver(handed, last, observe); }).find("handOver()"),
            std::string::npos);
}

TEST(OnlineShapeCalibration, BadUseGetsAClearError) {
  OnlineCalibrationOptions oc;
  oc.frames = 0;
  EXPECT_NE(messageOf([&] {
              OnlineShapeCalibration{oc};
            }).find("OnlineCalibrationOptions::frames must be >= 1, got 0"),
            std::string::npos);
  EXPECT_THROW(OnlineShapeCalibration{oc}, InvalidArgument);
  oc.frames = 6;
  oc.calibrator = quick();
  oc.calibrator.rounds = 0;
  EXPECT_NE(messageOf([&] { OnlineShapeCalibration{oc}; }).find("ShapeCalibratorOptions::rounds"),
            std::string::npos);
  oc.calibrator = quick();
  OnlineShapeCalibration online(oc);
  EXPECT_NE(messageOf([&] { online.calibrate(); }).find("no frame was added"), std::string::npos);
  // Six frames without a hand: the calibrator's error, and nothing changes.
  const Frames f = renderFrames(HandDescription::defaultRight(), 120, 6, 2);
  TrackResult none;
  none.state = TrackerState::kNoHand;
  for (const Observation& o : f.observations) online.add(o, none);
  EXPECT_TRUE(online.due());
  const std::string m = messageOf([&] { online.calibrate(); });
  EXPECT_NE(m.find("0 of 6 frames"), std::string::npos) << m;
  EXPECT_TRUE(online.due());
  EXPECT_EQ(online.kept(), 6);
  EXPECT_FALSE(online.calibrated());
  // Without the hand-over the frames go at once, and handOver() does nothing.
  oc.hand_over = false;
  OnlineShapeCalibration no_hand_over(oc);
  for (std::size_t i = 0; i < f.observations.size(); ++i) {
    TrackResult r;
    r.state = TrackerState::kTracking;
    r.pose = f.truth[i];
    r.confidence = 0.8;
    no_hand_over.add(f.observations[i], r);
  }
  const CalibrationResult fit = no_hand_over.calibrate();
  EXPECT_FALSE(no_hand_over.handOverPending());
  Tracker tracker(HandModel(fit.description));
  EXPECT_EQ(no_hand_over.handOver(tracker), 0);
}

}  // namespace
}  // namespace handtrack
