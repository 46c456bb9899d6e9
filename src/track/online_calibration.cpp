// OnlineShapeCalibration: the frames kept while tracking, their calibration, and the hand-over
// to a tracker with the fit (shape_calibrator.hpp; docs/calibration.md, "The hand-over after
// --calibrate").
#include <handtrack/errors.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/tracker.hpp>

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
  std::optional<HandDescription> fit;  // set by calibrate()
  bool pending = false;                // a hand-over is due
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
  if (s.fit || s.observations.size() >= static_cast<std::size_t>(s.options.frames)) return false;
  s.observations.push_back(observation);
  s.poses.push_back(result.pose);
  s.confidences.push_back(result.state == TrackerState::kNoHand ? -1.0 : result.confidence);
  return s.observations.size() == static_cast<std::size_t>(s.options.frames);
}

bool OnlineShapeCalibration::due() const {
  return !impl_->fit &&
         impl_->observations.size() == static_cast<std::size_t>(impl_->options.frames);
}

bool OnlineShapeCalibration::calibrated() const { return impl_->fit.has_value(); }

int OnlineShapeCalibration::kept() const {
  return impl_->fit ? 0 : static_cast<int>(impl_->observations.size());
}

CalibrationResult OnlineShapeCalibration::calibrate() {
  Impl& s = *impl_;
  if (s.fit) throw RuntimeError("OnlineShapeCalibration::calibrate: the calibration already ran");
  if (s.observations.empty())
    throw RuntimeError("OnlineShapeCalibration::calibrate: no frame was added");
  ShapeCalibrator calibrator(s.options.calibrator);
  CalibrationResult result = calibrator.calibrate(s.observations, s.poses, s.confidences);
  s.fit = result.description;
  s.poses.clear();
  s.confidences.clear();
  s.pending = s.options.hand_over;
  if (!s.pending) s.release();
  return result;
}

bool OnlineShapeCalibration::handOverPending() const { return impl_->pending; }

int OnlineShapeCalibration::handOver(Tracker& tracker, const std::optional<HandPose>& start) {
  Impl& s = *impl_;
  if (!s.pending) return 0;
  if (!(tracker.model().description() == *s.fit))
    throw InvalidArgument(
        "OnlineShapeCalibration::handOver: the tracker's model is not the calibrated one; make "
        "the Tracker with the CalibrationResult's description");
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
