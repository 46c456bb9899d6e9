// The hint that handtrack_calibrate and handtrack_track --calibrate print when a calibration
// without the thickness looks like a hand thicker for its length than the model: the scale
// grows to give the radii and the lengths end on their lower bounds (docs/calibration.md, "On
// the real frames").
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

#include <handtrack/shape_calibrator.hpp>

namespace handtrack::examples {

/// How many of the length factors (the palm's length, the five fingers') the calibration
/// reports on a bound (CalibrationResult::at_bound) and below 1, i.e. on their lower bound (the
/// bounds contain 1).
inline int lengthsOnTheLowerBound(const CalibrationResult& result) {
  const ShapeParameters& shape = result.shape;
  const std::pair<const char*, double> lengths[] = {
      {"palm_length", shape.palm_length},       {"thumb_length", shape.finger_length[0]},
      {"index_length", shape.finger_length[1]}, {"middle_length", shape.finger_length[2]},
      {"ring_length", shape.finger_length[3]},  {"pinky_length", shape.finger_length[4]}};
  int n = 0;
  for (const auto& [name, factor] : lengths) {
    n += factor < 1.0 &&
         std::find(result.at_bound.begin(), result.at_bound.end(), name) != result.at_bound.end();
  }
  return n;
}

/// The hint line (with its newline) for a calibration run without the thickness
/// (`fitted_thickness` false) whose lengths ended on their lower bound with the scale above 1,
/// naming `flag` (the option that turns the thickness on); "" otherwise.
inline std::string thicknessHint(const CalibrationResult& result, bool fitted_thickness,
                                 const std::string& flag) {
  const int short_lengths = lengthsOnTheLowerBound(result);
  if (fitted_thickness || short_lengths == 0 || result.shape.scale <= 1.0) return "";
  char text[320];
  std::snprintf(text, sizeof text,
                "hint: %d of the 6 lengths (palm, fingers) ended on their lower bound with the "
                "scale at %.3f: a hand thicker for its length than the model reads as a larger "
                "hand with shorter lengths; try %s (docs/calibration.md, \"On the real "
                "frames\")\n",
                short_lengths, result.shape.scale, flag.c_str());
  return text;
}

}  // namespace handtrack::examples
