// HandDescription: the dimensions, kinematic layout and joint limits from which a HandModel is
// built. Plain data with documented defaults, validated by HandModel's constructor, and
// round-tripped exactly through JSON (toJson / fromJson / load / save).
//
// Frames and units. Every length is in millimetres *before* `scale` is applied; the model
// multiplies all lengths and radii by `scale` (1 = the default adult hand). Positions are given
// in the hand frame of a right hand:
//   origin  the palm centre (the point that HandPose's position places),
//   -y      from the wrist toward the middle finger (distal),
//   +x      toward the thumb (radial side),
//   -z      out of the palm (palmar side).
// With the identity orientation this frame coincides with the camera frame's axes, i.e. the
// palm faces the camera and the fingers point up in the image. A left hand is the right hand
// reflected through the hand frame's y–z plane (x → −x), parameters unchanged.
//
// The defaults and their anatomical sources are listed in docs/model.md.
#pragma once

#include <array>
#include <string>

#include <handtrack/export.hpp>
#include <handtrack/hand_pose.hpp>

namespace handtrack {

enum class Handedness : int { kRight = 0, kLeft = 1 };

/// One finger's chain: base joint, three segments, four radii.
struct FingerDescription {
  /// Base joint centre (MCP for fingers, CMC for the thumb) in the hand frame, mm.
  std::array<double, 3> base = {0.0, 0.0, 0.0};
  /// Fixed orientation of the base joint frame relative to the hand frame, as angles (radians)
  /// of R = Rz(rest[0]) · Rx(rest[1]) · Ry(rest[2]). All zero for a finger lying along −y in
  /// the palm plane. The abduction parameter then rotates about the frame's z, flexions about
  /// its x.
  std::array<double, 3> rest = {0.0, 0.0, 0.0};
  /// Segment lengths between joint centres, proximal to distal, mm.
  std::array<double, 3> lengths = {0.0, 0.0, 0.0};
  /// Radii at the four joint centres (base, middle, distal, tip), mm. For the thumb radii[0] is
  /// the cross-section semi-axis of the metacarpal ellipsoid.
  std::array<double, 4> radii = {0.0, 0.0, 0.0, 0.0};
};

/// The palm: an elliptic cylinder along the hand frame's y axis, capped by two ellipsoids.
struct PalmDescription {
  double half_width = 0.0;      ///< semi-axis along x, mm
  double half_thickness = 0.0;  ///< semi-axis along z, mm
  double length = 0.0;          ///< cylinder length along y, centred on the origin, mm
  double cap_length = 0.0;      ///< semi-axis of each cap ellipsoid along y, mm
  /// Wrist keypoint (MediaPipe landmark 0) in the hand frame, mm.
  std::array<double, 3> wrist = {0.0, 0.0, 0.0};
};

/// Lower and upper limits of every parameter (position in mm, quaternion components, angles in
/// radians), in HandPose's layout.
struct PoseBounds {
  HandPose::Vector lower = HandPose::Vector::Zero();
  HandPose::Vector upper = HandPose::Vector::Zero();
};

/// Threads: a plain value, as HandPose (load()/save() touch only their own file).
struct HANDTRACK_EXPORT HandDescription {
  Handedness handedness = Handedness::kRight;
  double scale = 1.0;
  PalmDescription palm;
  /// Thumb, index, middle, ring, pinky.
  std::array<FingerDescription, kNumFingers> fingers;
  /// Anatomical joint limits and position/quaternion limits.
  PoseBounds bounds;

  /// The default adult right hand (docs/model.md gives the sources).
  static HandDescription defaultRight();
  /// The default hand mirrored to a left hand (same dimensions).
  static HandDescription defaultLeft();

  /// JSON text holding every field (round-trips exactly: fromJson(toJson()) == *this).
  std::string toJson() const;
  /// Parses JSON as written by toJson(); throws InvalidArgument naming the missing or malformed
  /// field. The result is not validated here; HandModel's constructor validates.
  static HandDescription fromJson(const std::string& text);
  /// Reads/writes a JSON file; throws RuntimeError if the file cannot be read or written.
  static HandDescription load(const std::string& path);
  void save(const std::string& path) const;

  /// Throws InvalidArgument naming the first inconsistent field (non-positive length or radius,
  /// non-finite value, bounds not ordered, ...).
  void validate() const;

  friend HANDTRACK_EXPORT bool operator==(const HandDescription& a, const HandDescription& b);
  friend bool operator!=(const HandDescription& a, const HandDescription& b) { return !(a == b); }
};

}  // namespace handtrack
