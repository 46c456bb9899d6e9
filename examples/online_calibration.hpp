// online_calibration.hpp: --calibrate N of handtrack_track and the live programs, on the
// library's OnlineShapeCalibration. The first N tracked frames are kept (their observations, the
// tracker's poses and confidences); after the N-th is written and drawn, the shape is fitted on
// them (default calibrator options) and written to DIR/hand_calibrated.json, and the caller
// tracks the rest with the fit. Before the next frame the fit's tracker tracks the N frames
// again, in order, from where the first tracker started, so that it goes on from a pose of its
// own (docs/calibration.md, "The hand-over after --calibrate"): the last pose tracked with the
// old model is no such start. The live programs do not: the sensor's frames go on during the
// fit, and the next frame comes seconds after the N-th ("Live").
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

// The programs' side of OnlineShapeCalibration (shape_calibrator.hpp): the file, the lines on
// stderr, the thickness hint and the summary.
class OnlineCalibration {
 public:
  // frames: N (0 = off); thickness: also fit the thickness (--calibrate-thickness); retrack:
  // keep the frames for handOver() (false when each frame initialises by itself, --init every);
  // base: the description of the model the frames are tracked with; output: the folder of
  // hand_calibrated.json; program: the name that starts each line on stderr.
  OnlineCalibration(int frames, bool thickness, bool retrack, const HandDescription& base,
                    int threads, std::string output, std::string program)
      : output_(std::move(output)), program_(std::move(program)) {
    if (frames <= 0) return;
    OnlineCalibrationOptions o;
    o.frames = frames;
    o.hand_over = retrack;
    o.calibrator.base = base;
    o.calibrator.fit_thickness = thickness;
    o.calibrator.renderer.threads = threads;
    online_.emplace(o);
  }

  // Keeps a tracked frame while the calibration waits for its frames. True when it was the
  // N-th: calibrate() is then due, after the frame is written and drawn.
  bool add(const Observation& observation, const TrackResult& r) {
    return online_ && online_->add(observation, r);
  }

  // Fits the shape on the kept frames, writes DIR/hand_calibrated.json and returns the fit;
  // summary() then ends with the thickness hint (calibration_hint.hpp).
  HandDescription calibrate() {
    const int kept = online_->kept();
    const CalibrationResult result = online_->calibrate();
    const std::string path = (std::filesystem::path(output_) / "hand_calibrated.json").string();
    result.description.save(path);
    std::cerr << program_ << ": calibrated the hand on " << kept << " frames; wrote " << path
              << "\n"
              << result.briefReport() << "\n";
    hint_ =
        thicknessHint(result, online_->options().calibrator.fit_thickness, "--calibrate-thickness");
    return result.description;
  }

  // Before the first frame after the calibration: `tracker` (the fit's) tracks the kept frames
  // again from `start` (--init's pose; none: the tracker initialises itself as the first one
  // did). Nothing when no hand-over is pending.
  void handOver(Tracker& tracker, const std::optional<HandPose>& start) {
    if (!online_ || !online_->handOverPending()) return;
    const auto t0 = std::chrono::steady_clock::now();
    const int frames = online_->handOver(tracker, start);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "%s: tracked the %d calibration frames again with the fit (%.2f s); the frames "
                 "after them start from there\n",
                 program_.c_str(), frames, seconds);
  }

  bool enabled() const { return online_.has_value(); }
  bool calibrated() const { return online_ && online_->calibrated(); }
  // The lines the run's summary ends with (stdout): the thickness hint after a calibration, or,
  // when the `source` ("recording", "run") ended before the N frames, that nothing was fitted.
  std::string summary(const char* source) const {
    std::string s = hint_;
    if (enabled() && !calibrated()) {
      s += "--calibrate " + std::to_string(online_->options().frames) + ": the " + source +
           " ended after " + std::to_string(online_->kept()) + " frames; not calibrated\n";
    }
    return s;
  }

 private:
  std::string output_;
  std::string program_;
  std::optional<OnlineShapeCalibration> online_;  // when --calibrate N, N > 0
  std::string hint_;
};

}  // namespace handtrack::examples
