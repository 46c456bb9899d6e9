// online_calibration.hpp: --calibrate N of handtrack_track and the live programs, on the
// library's OnlineShapeCalibration. The first N tracked frames are kept (their observations, the
// tracker's poses and confidences); after the N-th is written and drawn, the shape is fitted on
// them (default calibrator options) and written to DIR/hand_calibrated.json, and the caller
// tracks the rest with the fit. handtrack_track waits for the fit (a progress line on a
// terminal), and before the next frame the fit's tracker tracks the N frames again, in order,
// from where the first tracker started, so that it goes on from a pose of its own
// (docs/calibration.md, "The hand-over after --calibrate"): the last pose tracked with the old
// model is no such start. The live programs
// fit in the background instead: the sensor's frames go on during the fit (seconds), the old
// model tracks them, and the fit takes over from its pose of the last one or from its own
// initialisation, whichever fits the next frame better (takeOver(); "Live since session 22").
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <handtrack/handtrack.hpp>

#include "calibration_hint.hpp"
#include "calibration_progress.hpp"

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
  // summary() then ends with the thickness hint (calibration_hint.hpp). With `progress` (stderr
  // is a terminal) a progress line is drawn while it runs: the same fit on a thread of its own,
  // polled here (errors as calibrate()'s).
  HandDescription calibrate(bool progress) {
    const int kept = online_->kept();
    if (!progress) return written(online_->calibrate(), kept);
    online_->startCalibration();
    {
      const ProgressLineEnd end_line{true};
      while (!online_->finished()) {
        drawCalibrationProgress(program_, online_->progress(), "");
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      drawCalibrationProgress(program_, online_->progress(), "");
    }
    return written(online_->wait(), kept);
  }

  // The live programs: the fit on a thread of its own, while the caller goes on tracking with
  // the model it has (the sensor's frames go on; docs/calibration.md, "Live"). Poll finished()
  // between frames, then wait().
  void start() {
    started_kept_ = online_->kept();
    online_->startCalibration();
    std::cerr << program_ << ": fitting the hand on " << started_kept_
              << " frames in the background; the model it has tracks meanwhile\n";
  }
  bool finished() const { return online_ && online_->finished(); }
  bool calibrating() const { return online_ && online_->calibrating(); }
  // The share of the fit under way that is done (OnlineShapeCalibration::progress()).
  double progress() const { return online_ ? online_->progress() : 0.0; }
  // Waits for start()'s fit: as calibrate() (the file, the lines, the hint), or, when it failed
  // (too few frames showed a hand), a line on stderr and nothing: the kept frames are freed,
  // the caller goes on with the model it has, and summary() says why nothing was fitted.
  std::optional<HandDescription> wait() {
    std::optional<CalibrationResult> result;
    try {
      result = online_->wait();
    } catch (const RuntimeError& e) {
      std::cerr << program_ << ": the calibration failed: " << e.what()
                << "; tracking goes on with the model it has\n";
      failure_ = "--calibrate " + std::to_string(online_->options().frames) +
                 ": not calibrated: " + e.what() + "\n";
      online_.reset();  // the frames' images go
      return std::nullopt;
    }
    return written(*result, started_kept_);
  }

  // The fit's first frame after wait() (the live programs): OnlineShapeCalibration::takeOver.
  FrameTrack takeOver(Tracker& tracker, const std::optional<HandPose>& from,
                      const std::function<const Observation&(const Tracker&)>& observe) {
    return online_->takeOver(tracker, from, observe);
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
    if (!failure_.empty()) {
      s += failure_;
    } else if (enabled() && !calibrated()) {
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
  int started_kept_ = 0;  // the frames start() fitted on
  std::string failure_;   // summary()'s line after wait()'s calibration error

  // Writes the fit to DIR/hand_calibrated.json, says so on stderr, keeps the thickness hint.
  HandDescription written(const CalibrationResult& result, int kept) {
    const std::string path = (std::filesystem::path(output_) / "hand_calibrated.json").string();
    result.description.save(path);
    std::cerr << program_ << ": calibrated the hand on " << kept << " frames; wrote " << path
              << "\n"
              << result.briefReport() << "\n";
    hint_ =
        thicknessHint(result, online_->options().calibrator.fit_thickness, "--calibrate-thickness");
    return result.description;
  }
};

}  // namespace handtrack::examples
