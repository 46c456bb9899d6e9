// Pose-error metrics of the paper's quantitative evaluation (Oikonomidis et al., BMVC 2011,
// Sec. 3) and their per-sequence summaries.
//
// Δ (phalanxEndpointError) is the paper's figure of merit: the mean Euclidean distance between
// the 20 corresponding phalanx end points (keypoints 1..20, see hand_model.hpp) of an estimated
// and a ground-truth hand, in mm. The paper averages it over all frames of a sequence; the
// tracker experiments report its median over repetitions. keypointError is the same mean over
// all 21 MediaPipe keypoints (the wrist included), for comparison with keypoint-based work.
//
// The two-model forms take both poses with the same HandModel, so they measure pose error only,
// never a difference in hand size. The four-model forms pose the estimate with its own model
// and the truth with the true hand's (e.g. a default or calibrated model tracking a hand of
// another shape): they measure what a user sees, keypoints against keypoints, hand size
// included.
#pragma once

#include <vector>

#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>

namespace handtrack::eval {

// Threads: the metrics are pure functions of their arguments; they may be called concurrently.

/// The paper's Δ for one frame: mean distance (mm) between the 20 phalanx end points of
/// `estimate` and `truth`. Symmetric, 0 for identical poses. Throws InvalidArgument (from the
/// forward kinematics) for a non-finite parameter or a zero quaternion.
HANDTRACK_EXPORT double phalanxEndpointError(const HandModel& model, const HandPose& estimate,
                                             const HandPose& truth);

/// Mean distance (mm) between all 21 keypoints of `estimate` and `truth`.
HANDTRACK_EXPORT double keypointError(const HandModel& model, const HandPose& estimate,
                                      const HandPose& truth);

/// Δ across models: mean distance (mm) between the 20 phalanx end points of `estimate` posed
/// with `estimate_model` and of `truth` posed with `truth_model`. Equals the one-model form
/// when both models are the same. Throws InvalidArgument as the one-model form.
HANDTRACK_EXPORT double phalanxEndpointError(const HandModel& estimate_model,
                                             const HandPose& estimate, const HandModel& truth_model,
                                             const HandPose& truth);

/// Mean distance (mm) between the 21 keypoints of `estimate` posed with `estimate_model` and
/// of `truth` posed with `truth_model`.
HANDTRACK_EXPORT double keypointError(const HandModel& estimate_model, const HandPose& estimate,
                                      const HandModel& truth_model, const HandPose& truth);

/// Summary of per-frame errors of one sequence (all in the unit of the inputs, mm for Δ).
struct HANDTRACK_EXPORT SequenceError {
  std::vector<double> per_frame;  ///< the inputs, in frame order
  double mean = 0.0;              ///< arithmetic mean (the paper's Δ of a sequence)
  double median = 0.0;            ///< 50th percentile
  double p90 = 0.0;               ///< 90th percentile
  double max = 0.0;               ///< largest value
};

/// The q-quantile (q in [0, 1]) of `values` (any order), interpolating linearly between the
/// sorted values at position q·(n − 1), as NumPy's default; percentile(v, 0.5) is the median.
/// Throws InvalidArgument for an empty vector or q outside [0, 1].
HANDTRACK_EXPORT double percentile(std::vector<double> values, double q);

/// Summarises per-frame errors. Percentiles interpolate linearly between the sorted values
/// (position q·(n − 1), as NumPy's default), so the median of an even count is the mean of the
/// middle two. Throws InvalidArgument for an empty vector or a non-finite or negative value.
HANDTRACK_EXPORT SequenceError summarize(const std::vector<double>& per_frame);

}  // namespace handtrack::eval
