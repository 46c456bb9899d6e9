// TrackResult: what Tracker::track() gives for one frame (its state, confidence, pose, keypoints
// and energy), as a value of its own, so that code that only reads or writes results
// (io::ResultWriter, a caller's logger) needs neither the tracker nor its renderer, optimiser
// and initialiser. <handtrack/tracker.hpp> includes it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <handtrack/export.hpp>
#include <handtrack/hand_pose.hpp>

namespace handtrack {

/// What a frame's result is.
enum class TrackerState {
  kNoHand,        ///< no hand in the observation; pose is the last one, confidence 0
  kInitialising,  ///< the pose was estimated from this frame alone
  kTracking,      ///< tracked from the previous frame
  kLost,          ///< tracked, but the fit stayed poor: the next frame re-initialises
};

/// "no_hand", "initialising", "tracking", "lost".
HANDTRACK_EXPORT const char* toString(TrackerState state);

struct HANDTRACK_EXPORT TrackResult {
  std::int64_t frame = 0;  ///< 0-based count of track() calls since construction or reset()
  TrackerState state = TrackerState::kNoHand;
  double confidence = 0.0;  ///< Objective::confidence of the solution, 0 without a hand
  HandPose pose;            ///< the solution (unit quaternion)
  std::vector<Eigen::Vector3f> keypoints;  ///< 21 MediaPipe keypoints, mm, camera frame
  double energy = 0.0;                     ///< E(h, O) of the solution (0 without a hand)
  /// Hypotheses the PSO (or the initialiser) scored for this frame.
  std::int64_t evaluations = 0;
  double seconds = 0.0;  ///< wall time of track()

  /// One line: frame, state, confidence, energy, evaluations, time.
  std::string briefReport() const;
};

}  // namespace handtrack
