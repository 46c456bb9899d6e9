// HandModel: the immutable kinematic and geometric hand model of the paper's Sec. 2.2 and its
// forward kinematics.
//
// A HandModel is built once from a HandDescription (validated on construction) and never
// changes; it may be shared freely between threads. Forward kinematics are const member
// functions that write into caller-owned buffers and allocate nothing, so a tracker can pose
// the 64 particles of a PSO generation per call without touching the heap.
//
// Geometry (37 primitives, see primitive.hpp for the two unit shapes):
//   0..2    palm: elliptic cylinder, wrist-side cap ellipsoid, knuckle-side cap ellipsoid
//   3..8    thumb: metacarpal ellipsoid, spheres at MCP, IP, tip, cones MCP→IP, IP→tip
//   9..36   index, middle, ring, pinky (7 each): spheres at MCP, PIP, DIP, tip, then cones
//           MCP→PIP, PIP→DIP, DIP→tip
//
// Keypoints: the 21 MediaPipe hand landmarks in MediaPipe order (0 wrist; 1–4 thumb CMC, MCP,
// IP, tip; 5–8 index MCP, PIP, DIP, tip; 9–12 middle; 13–16 ring; 17–20 pinky), in mm in the
// camera frame. Joint keypoints are joint centres; a tip keypoint is the centre of the tip
// sphere.
//
// Phalanx end points (the paper's error metric Δ, Sec. 3): both ends of the three segments of
// every finger, i.e. keypoints 1..20 (the thumb's metacarpal counts as its first segment, as
// in the model).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <handtrack/export.hpp>
#include <handtrack/hand_description.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/primitive.hpp>

namespace handtrack {

/// Threads: immutable after construction; one model may be shared by any number of threads (every
/// member is const and writes only the caller's buffers).
class HANDTRACK_EXPORT HandModel {
 public:
  static constexpr int kNumPrimitives = 37;
  static constexpr int kNumKeypoints = 21;
  static constexpr int kNumPhalanxEndpoints = 20;

  /// Builds the model; throws InvalidArgument (from HandDescription::validate) if the
  /// description is inconsistent.
  explicit HandModel(HandDescription description = HandDescription::defaultRight());

  const HandDescription& description() const { return description_; }
  Handedness handedness() const { return description_.handedness; }
  const PoseBounds& bounds() const { return description_.bounds; }

  /// A copy of this model with other global position bounds (mm, camera frame).
  HandModel withPositionBounds(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) const;

  /// An open hand, palm toward the camera, fingers up, 500 mm in front of the camera, fingers
  /// at their neutral spread and slightly flexed. Lies inside bounds().
  HandPose defaultPose() const;

  /// True if every parameter lies within bounds(); otherwise false and, if `why` is given, the
  /// name, value and range of the first parameter outside. Non-finite values are outside.
  bool contains(const HandPose& pose, std::string* why = nullptr) const;
  /// The pose with every parameter clamped into bounds().
  HandPose clamp(const HandPose& pose) const;

  /// Forward kinematics for a batch of `count` poses. `primitives` receives
  /// count × kNumPrimitives instances (pose i at [i·kNumPrimitives, ...)), `keypoints`
  /// count × kNumKeypoints points; either may be null to skip it. Quaternions are normalised;
  /// throws InvalidArgument for a zero or non-finite quaternion or a non-finite parameter.
  void forwardKinematics(const HandPose* poses, std::size_t count, PrimitiveInstance* primitives,
                         Eigen::Vector3f* keypoints) const;

  /// count × kNumPrimitives instances; see forwardKinematics().
  void computePrimitives(const HandPose* poses, std::size_t count, PrimitiveInstance* out) const {
    forwardKinematics(poses, count, out, nullptr);
  }
  /// count × kNumKeypoints keypoints; see forwardKinematics().
  void computeKeypoints(const HandPose* poses, std::size_t count, Eigen::Vector3f* out) const {
    forwardKinematics(poses, count, nullptr, out);
  }
  /// count × kNumPhalanxEndpoints points (keypoints 1..20 of each pose).
  void computePhalanxEndpoints(const HandPose* poses, std::size_t count,
                               Eigen::Vector3f* out) const;

  /// Single-pose conveniences (these allocate the returned vector).
  std::vector<PrimitiveInstance> primitives(const HandPose& pose) const;
  std::vector<Eigen::Vector3f> keypoints(const HandPose& pose) const;

  /// MediaPipe name of keypoint i ("wrist", "thumb_cmc", ..., "pinky_tip"); throws for i
  /// outside [0, 21).
  static const std::string& keypointName(int i);
  /// Keypoint index of phalanx end point i (i + 1).
  static constexpr int phalanxEndpointKeypoint(int i) { return i + 1; }
  /// The 21 bones of the MediaPipe hand skeleton as keypoint index pairs (for overlays).
  static const std::array<std::array<int, 2>, 21>& skeletonEdges();

 private:
  struct Chain {
    Eigen::Matrix3f rest;
    Eigen::Vector3f base;
    float lengths[3];
    float radii[4];
  };

  HandDescription description_;
  // Scaled, float copies of the description used by the kinematics hot loop.
  std::array<Chain, kNumFingers> chains_{};
  Eigen::Vector3f wrist_ = Eigen::Vector3f::Zero();
  float palm_half_width_ = 0.0F;
  float palm_half_thickness_ = 0.0F;
  float palm_length_ = 0.0F;
  float palm_cap_ = 0.0F;
};

}  // namespace handtrack
