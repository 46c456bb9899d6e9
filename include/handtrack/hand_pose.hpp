// HandPose: the 27 parameters of the paper's hand model (Oikonomidis et al., BMVC 2011, Sec. 2.2).
//
// Layout (indices are available as constants so no caller writes magic numbers):
//
//   0..2   global position of the palm centre (mm, camera frame: x right, y down, z forward)
//   3..6   global orientation as a quaternion stored x, y, z, w (normalised before use;
//          the identity shows the hand's palm facing the camera, fingers pointing up)
//   7..26  five fingers × four angles (radians), fingers in the order
//          thumb, index, middle, ring, pinky, and per finger:
//            base flexion, base abduction, middle flexion, distal flexion
//          For the thumb the "base" is the carpometacarpal joint, "middle" the
//          metacarpophalangeal joint and "distal" the interphalangeal joint; for the other
//          fingers they are the MCP, PIP and DIP joints.
//
// Angle conventions (see docs/model.md): flexion > 0 bends toward the palm; abduction is the
// angle of the finger in the palm plane measured from the palm's long axis, positive toward
// the thumb, so the difference of two neighbours' abductions is negative exactly when they
// cross (the paper's k_c term).
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <handtrack/export.hpp>

namespace handtrack {

/// The five fingers in parameter order.
enum class Finger : int { kThumb = 0, kIndex = 1, kMiddle = 2, kRing = 3, kPinky = 4 };

/// The four angles of a finger, in parameter order.
enum class FingerAngle : int {
  kBaseFlexion = 0,
  kBaseAbduction = 1,
  kMiddleFlexion = 2,
  kDistalFlexion = 3,
};

inline constexpr int kNumFingers = 5;
inline constexpr int kAnglesPerFinger = 4;

/// A full hand configuration: 3 position + 4 quaternion + 20 finger angles = 27 parameters.
/// Threads: a plain value; distinct objects may be used concurrently, const members concurrently on
/// one object.
class HANDTRACK_EXPORT HandPose {
 public:
  static constexpr int kNumParameters = 27;
  static constexpr int kPositionX = 0;
  static constexpr int kPositionY = 1;
  static constexpr int kPositionZ = 2;
  static constexpr int kQuaternionX = 3;
  static constexpr int kQuaternionY = 4;
  static constexpr int kQuaternionZ = 5;
  static constexpr int kQuaternionW = 6;
  static constexpr int kFirstFingerAngle = 7;

  using Vector = Eigen::Matrix<double, kNumParameters, 1>;

  /// All zeros except the quaternion, which is the identity: the hand at the camera centre,
  /// flat, palm toward the camera. Use HandModel::defaultPose() for a useful starting pose.
  HandPose();

  /// From a parameter vector in the layout above; nothing is validated (see validate()).
  explicit HandPose(const Vector& parameters);

  /// From any contiguous sequence; throws InvalidArgument unless `count == 27`.
  static HandPose fromData(const double* data, std::size_t count);

  /// Index of one finger angle in the parameter vector.
  static constexpr int index(Finger finger, FingerAngle angle) {
    return kFirstFingerAngle + kAnglesPerFinger * static_cast<int>(finger) +
           static_cast<int>(angle);
  }

  /// lower_snake_case name of parameter `i` ("position_x", "quaternion_w", "index_base_flexion").
  /// Throws InvalidArgument for i outside [0, 27).
  static const std::string& parameterName(int i);

  double& operator[](int i) { return params_[i]; }
  double operator[](int i) const { return params_[i]; }

  double angle(Finger finger, FingerAngle which) const { return params_[index(finger, which)]; }
  void setAngle(Finger finger, FingerAngle which, double radians) {
    params_[index(finger, which)] = radians;
  }

  /// Palm-centre position in mm (camera frame).
  Eigen::Vector3d position() const { return params_.segment<3>(kPositionX); }
  void setPosition(const Eigen::Vector3d& mm) { params_.segment<3>(kPositionX) = mm; }

  /// The stored (possibly non-unit) quaternion.
  Eigen::Quaterniond quaternion() const {
    return {params_[kQuaternionW], params_[kQuaternionX], params_[kQuaternionY],
            params_[kQuaternionZ]};
  }
  void setOrientation(const Eigen::Quaterniond& q);

  /// The orientation as a unit quaternion; throws InvalidArgument for a zero (or non-finite)
  /// quaternion.
  Eigen::Quaterniond orientation() const;

  const Vector& vector() const { return params_; }
  Vector& vector() { return params_; }
  const double* data() const { return params_.data(); }
  double* data() { return params_.data(); }

  /// Throws InvalidArgument naming the first non-finite parameter, or a zero quaternion.
  void validate() const;

  friend bool operator==(const HandPose& a, const HandPose& b) { return a.params_ == b.params_; }
  friend bool operator!=(const HandPose& a, const HandPose& b) { return !(a == b); }

 private:
  Vector params_;
};

}  // namespace handtrack
