// OnlineShapeCalibration: the frames kept while tracking, their calibration, and the hand-over
// to a tracker with the fit (shape_calibrator.hpp; docs/calibration.md, "The hand-over after
// --calibrate").
#include <handtrack/errors.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/tracker.hpp>

#include <atomic>
#include <chrono>
#include <future>
#include <string>
#include <utility>
#include <vector>

#include "core/option_error.hpp"

namespace handtrack {

void OnlineCalibrationOptions::validate() const {
  if (frames < 1) detail::failOption("OnlineCalibrationOptions", "frames", ">= 1", frames);
  calibrator.validate();
}

struct OnlineShapeCalibration::Impl {
  explicit Impl(const OnlineCalibrationOptions& o) : options((o.validate(), o)) {}

  void release() {
    observations.clear();
    observations.shrink_to_fit();
  }

  OnlineCalibrationOptions options;
  std::vector<Observation> observations;
  std::vector<HandPose> poses;
  std::vector<double> confidences;
  std::optional<HandDescription> fit;  // set by calibrate() or wait()
  bool pending = false;                // a hand-over is due
  // startCalibration()'s calibration, until wait() takes it. While it runs it reads the three
  // vectors and the options, which nothing else writes then: add() and calibrate() refuse.
  std::future<CalibrationResult> background;
  // progress(): the calibration's CalibrationProgress::fraction, written by the thread that
  // runs it and read by any.
  mutable std::atomic<double> fraction{0.0};

  // Waits for a calibration still running before the frames it reads go.
  ~Impl() {
    if (background.valid()) background.wait();
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // The calibration, reading the kept frames only (any thread).
  CalibrationResult run() const {
    ShapeCalibrator calibrator(options.calibrator);
    calibrator.setProgress([this](const CalibrationProgress& p) { fraction.store(p.fraction); });
    return calibrator.calibrate(observations, poses, confidences);
  }
  // After a calibration succeeded (the caller's thread).
  void succeeded(const CalibrationResult& result) {
    fit = result.description;
    poses.clear();
    confidences.clear();
    pending = options.hand_over;
    if (!pending) release();
  }
  void requireFit(const Tracker& tracker, const char* what) const {
    if (!(tracker.model().description() == *fit))
      throw InvalidArgument(std::string("OnlineShapeCalibration::") + what +
                            ": the tracker's model is not the calibrated one; make the Tracker "
                            "with the CalibrationResult's description");
  }
  void refuseWhileRunning(const char* what) const {
    if (background.valid())
      throw RuntimeError(std::string("OnlineShapeCalibration::") + what +
                         ": a calibration started by startCalibration() has not been waited for");
  }
};

OnlineShapeCalibration::OnlineShapeCalibration(const OnlineCalibrationOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
OnlineShapeCalibration::~OnlineShapeCalibration() = default;
OnlineShapeCalibration::OnlineShapeCalibration(OnlineShapeCalibration&&) noexcept = default;
OnlineShapeCalibration& OnlineShapeCalibration::operator=(OnlineShapeCalibration&&) noexcept =
    default;

const OnlineCalibrationOptions& OnlineShapeCalibration::options() const { return impl_->options; }

bool OnlineShapeCalibration::add(const Observation& observation, const TrackResult& result) {
  Impl& s = *impl_;
  if (s.fit || s.background.valid() ||
      s.observations.size() >= static_cast<std::size_t>(s.options.frames))
    return false;
  s.observations.push_back(observation);
  s.poses.push_back(result.pose);
  s.confidences.push_back(result.state == TrackerState::kNoHand ? -1.0 : result.confidence);
  return s.observations.size() == static_cast<std::size_t>(s.options.frames);
}

bool OnlineShapeCalibration::due() const {
  return !impl_->fit && !impl_->background.valid() &&
         impl_->observations.size() == static_cast<std::size_t>(impl_->options.frames);
}

bool OnlineShapeCalibration::calibrated() const { return impl_->fit.has_value(); }

int OnlineShapeCalibration::kept() const {
  return impl_->fit ? 0 : static_cast<int>(impl_->observations.size());
}

CalibrationResult OnlineShapeCalibration::calibrate() {
  Impl& s = *impl_;
  s.refuseWhileRunning("calibrate");
  if (s.fit) throw RuntimeError("OnlineShapeCalibration::calibrate: the calibration already ran");
  if (s.observations.empty())
    throw RuntimeError("OnlineShapeCalibration::calibrate: no frame was added");
  s.fraction.store(0.0);
  CalibrationResult result = s.run();
  s.succeeded(result);
  return result;
}

void OnlineShapeCalibration::startCalibration() {
  Impl& s = *impl_;
  s.refuseWhileRunning("startCalibration");
  if (s.fit)
    throw RuntimeError("OnlineShapeCalibration::startCalibration: the calibration already ran");
  if (s.observations.empty())
    throw RuntimeError("OnlineShapeCalibration::startCalibration: no frame was added");
  s.fraction.store(0.0);
  const Impl* impl = &s;  // the Impl stays where it is when the OnlineShapeCalibration moves
  s.background = std::async(std::launch::async, [impl] { return impl->run(); });
}

bool OnlineShapeCalibration::calibrating() const { return impl_->background.valid(); }

double OnlineShapeCalibration::progress() const { return impl_->fraction.load(); }

bool OnlineShapeCalibration::finished() const {
  return impl_->background.valid() &&
         impl_->background.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

CalibrationResult OnlineShapeCalibration::wait() {
  Impl& s = *impl_;
  if (!s.background.valid())
    throw RuntimeError(
        "OnlineShapeCalibration::wait: no calibration was started (startCalibration())");
  CalibrationResult result = s.background.get();  // rethrows the calibration's error; the
                                                  // future is then empty either way
  s.succeeded(result);
  return result;
}

FrameTrack OnlineShapeCalibration::takeOver(
    Tracker& tracker, const std::optional<HandPose>& from,
    const std::function<const Observation&(const Tracker&)>& observe) {
  const Impl& s = *impl_;
  if (!s.fit)
    throw RuntimeError(
        "OnlineShapeCalibration::takeOver: nothing was calibrated (calibrate() or "
        "startCalibration() and wait() first)");
  if (s.pending)
    throw RuntimeError(
        "OnlineShapeCalibration::takeOver: a hand-over is pending (hand_over is on): handOver() "
        "tracks the kept frames again instead");
  s.requireFit(tracker, "takeOver");
  // Each start in a tracker of its own, so that the one kept goes on exactly as it would have
  // alone (its frame count, the seeds drawn from it, its poor fits so far).
  FrameTrack t;
  tracker.reset();
  TrackResult fresh = tracker.track(observe(tracker));
  t.evaluations = fresh.evaluations;
  t.result = std::move(fresh);
  t.reinitialised = true;
  if (from) {
    Tracker followed_tracker(tracker.model(), tracker.options());
    followed_tracker.reset(*from);
    TrackResult followed = followed_tracker.track(observe(followed_tracker));
    t.evaluations += followed.evaluations;
    t.poor_followed_fit = followed.state != TrackerState::kNoHand &&
                          followed.confidence < tracker.options().lost_confidence;
    const bool fresh_better =
        t.result.state != TrackerState::kNoHand &&
        (followed.state == TrackerState::kNoHand || t.result.confidence > followed.confidence);
    if (!fresh_better) {
      t.result = std::move(followed);
      t.reinitialised = false;
      tracker = std::move(followed_tracker);
    }
  }
  return t;
}

bool OnlineShapeCalibration::handOverPending() const { return impl_->pending; }

int OnlineShapeCalibration::handOver(Tracker& tracker, const std::optional<HandPose>& start) {
  Impl& s = *impl_;
  if (!s.pending) return 0;
  s.requireFit(tracker, "handOver");
  if (start)
    tracker.reset(*start);
  else
    tracker.reset();
  TrackResult r;
  for (const Observation& o : s.observations) tracker.track(o, r);
  const int frames = static_cast<int>(s.observations.size());
  s.release();
  s.pending = false;
  return frames;
}

}  // namespace handtrack
