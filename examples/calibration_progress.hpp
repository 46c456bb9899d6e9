// calibration_progress.hpp: the programs' progress line for a shape calibration, on stderr when
// it is a terminal, redrawn in place ('\r'): "PROGRAM: fitting the hand  57 % (pass 2 of 3,
// round 4 of 6, 3.1 s)". handtrack_calibrate draws ShapeCalibrator::setProgress()'s reports,
// handtrack_track polls OnlineShapeCalibration::progress() while the fit runs.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <handtrack/shape_calibrator.hpp>

namespace handtrack::examples {

// Where the calibration is: "pass 2 of 3, round 4 of 6, 3.1 s".
inline std::string progressDetail(const CalibrationProgress& p) {
  char stage[96];
  switch (p.stage) {
    case CalibrationProgress::Stage::kTracking:
      std::snprintf(stage, sizeof stage, "tracking frame %d of %d", p.step, p.steps);
      break;
    case CalibrationProgress::Stage::kRounds:
      std::snprintf(stage, sizeof stage, "round %d of %d", std::min(p.step + 1, p.steps), p.steps);
      break;
    case CalibrationProgress::Stage::kFinal:
      std::snprintf(stage, sizeof stage, "last pose searches");
      break;
  }
  char line[192];
  std::snprintf(line, sizeof line, "pass %d of %d, %s, %.1f s", p.pass, p.passes, stage, p.seconds);
  return line;
}

// Draws the line over the one before; `detail` (may be empty) goes in brackets.
inline void drawCalibrationProgress(const std::string& program, double fraction,
                                    const std::string& detail) {
  std::fprintf(stderr, "\r%s: fitting the hand %3d %%%s%s%s   ", program.c_str(),
               static_cast<int>(std::floor(100.0 * fraction)), detail.empty() ? "" : " (",
               detail.c_str(), detail.empty() ? "" : ")");
  std::fflush(stderr);
}

// Ends the progress line (a newline on stderr) when it goes out of scope, if `drawn`: after the
// fit, and before the error that leaves it.
struct ProgressLineEnd {
  explicit ProgressLineEnd(bool drawn_line) : drawn(drawn_line) {}
  bool drawn = false;
  ProgressLineEnd(const ProgressLineEnd&) = delete;
  ProgressLineEnd& operator=(const ProgressLineEnd&) = delete;
  ~ProgressLineEnd() {
    if (drawn) std::fputc('\n', stderr);
  }
};

}  // namespace handtrack::examples
