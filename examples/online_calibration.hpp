// online_calibration.hpp: --calibrate N of handtrack_track and the live programs. The first N
// tracked frames are kept (their observations, the tracker's poses and confidences); after the
// N-th is written and drawn, the shape is fitted on them (ShapeCalibrator, default options) and
// written to DIR/hand_calibrated.json, and the caller tracks the rest with the fit. Before the
// next frame the fit's tracker tracks the N frames again, in order, from where the first tracker
// started, so that it goes on from a pose of its own (docs/calibration.md, "The hand-over after
// --calibrate"): the last pose tracked with the old model is no such start.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <handtrack/handtrack.hpp>

#include "calibration_hint.hpp"

namespace handtrack::examples {

class OnlineCalibration {
 public:
  // frames: N (0 = off); thickness: also fit the thickness (--calibrate-thickness); output: the
  // folder of hand_calibrated.json; program: the name that starts each line on stderr.
  OnlineCalibration(int frames, bool thickness, int threads, std::string output,
                    std::string program)
      : frames_(frames),
        thickness_(thickness),
        threads_(threads),
        output_(std::move(output)),
        program_(std::move(program)) {}

  // Keeps a tracked frame while the calibration waits for its frames. True when it was the
  // N-th: calibrate() is then due, after the frame is written and drawn.
  bool add(const Observation& observation, const TrackResult& r) {
    if (frames_ <= 0 || calibrated_) return false;
    observations_.push_back(observation);
    poses_.push_back(r.pose);
    confidences_.push_back(r.state == TrackerState::kNoHand ? -1.0 : r.confidence);
    return observations_.size() == static_cast<std::size_t>(frames_);
  }

  // Fits the shape on the kept frames (relative to `base`), writes DIR/hand_calibrated.json and
  // returns the fit; summary() then ends with the thickness hint (calibration_hint.hpp). With
  // `retrack` the kept frames stay for handOver(); without (each frame initialises by itself)
  // they are dropped.
  HandDescription calibrate(const HandDescription& base, bool retrack) {
    ShapeCalibratorOptions co;
    co.base = base;
    co.fit_thickness = thickness_;
    co.renderer.threads = threads_;
    ShapeCalibrator calibrator(co);
    const CalibrationResult result = calibrator.calibrate(observations_, poses_, confidences_);
    const std::string path = (std::filesystem::path(output_) / "hand_calibrated.json").string();
    result.description.save(path);
    std::cerr << program_ << ": calibrated the hand on " << observations_.size()
              << " frames; wrote " << path << "\n"
              << result.briefReport() << "\n";
    hint_ = thicknessHint(result, thickness_, "--calibrate-thickness");
    calibrated_ = true;
    pending_ = retrack;
    poses_.clear();
    confidences_.clear();
    if (!pending_) release();
    return result.description;
  }

  // Before the first frame after the calibration: `tracker` (the fit's) tracks the kept frames
  // again from `start` (--init's pose; none: the tracker initialises itself as the first one
  // did). Nothing when no hand-over is pending.
  void handOver(Tracker& tracker, const std::optional<HandPose>& start) {
    if (!pending_) return;
    const auto t0 = std::chrono::steady_clock::now();
    if (start) tracker.reset(*start);
    TrackResult r;
    for (const Observation& o : observations_) tracker.track(o, r);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "%s: tracked the %zu calibration frames again with the fit (%.2f s); the frames "
                 "after them start from there\n",
                 program_.c_str(), observations_.size(), seconds);
    release();
    pending_ = false;
  }

  bool enabled() const { return frames_ > 0; }
  bool calibrated() const { return calibrated_; }
  // Frames kept so far (before the calibration).
  std::size_t kept() const { return calibrated_ ? 0 : observations_.size(); }
  // The lines the run's summary ends with (stdout): the thickness hint after a calibration, or,
  // when the `source` ("recording", "run") ended before the N frames, that nothing was fitted.
  std::string summary(const char* source) const {
    std::string s = hint_;
    if (enabled() && !calibrated()) {
      s += "--calibrate " + std::to_string(frames_) + ": the " + source + " ended after " +
           std::to_string(kept()) + " frames; not calibrated\n";
    }
    return s;
  }

 private:
  void release() {
    observations_.clear();
    observations_.shrink_to_fit();
  }

  int frames_;
  bool thickness_;
  int threads_;
  std::string output_;
  std::string program_;
  std::vector<Observation> observations_;
  std::vector<HandPose> poses_;
  std::vector<double> confidences_;
  std::string hint_;
  bool calibrated_ = false;
  bool pending_ = false;
};

}  // namespace handtrack::examples
