#include <handtrack/errors.hpp>
#include <handtrack/hand_pose.hpp>

#include <array>
#include <cmath>
#include <sstream>

namespace handtrack {

namespace {

std::array<std::string, HandPose::kNumParameters> makeParameterNames() {
  std::array<std::string, HandPose::kNumParameters> names;
  names[0] = "position_x";
  names[1] = "position_y";
  names[2] = "position_z";
  names[3] = "quaternion_x";
  names[4] = "quaternion_y";
  names[5] = "quaternion_z";
  names[6] = "quaternion_w";
  const char* fingers[kNumFingers] = {"thumb", "index", "middle", "ring", "pinky"};
  const char* angles[kAnglesPerFinger] = {"base_flexion", "base_abduction", "middle_flexion",
                                          "distal_flexion"};
  for (int f = 0; f < kNumFingers; ++f) {
    for (int a = 0; a < kAnglesPerFinger; ++a) {
      names[HandPose::kFirstFingerAngle + kAnglesPerFinger * f + a] =
          std::string(fingers[f]) + "_" + angles[a];
    }
  }
  return names;
}

}  // namespace

HandPose::HandPose() : params_(Vector::Zero()) { params_[kQuaternionW] = 1.0; }

// NOLINTNEXTLINE(modernize-pass-by-value): Eigen objects go by reference (Eigen's own rule).
HandPose::HandPose(const Vector& parameters) : params_(parameters) {}

HandPose HandPose::fromData(const double* data, std::size_t count) {
  if (count != static_cast<std::size_t>(kNumParameters)) {
    throw InvalidArgument("HandPose::fromData: count must be 27, got " + std::to_string(count));
  }
  if (data == nullptr) {
    throw InvalidArgument("HandPose::fromData: data is null");
  }
  HandPose pose;
  for (int i = 0; i < kNumParameters; ++i) pose.params_[i] = data[i];
  return pose;
}

const std::string& HandPose::parameterName(int i) {
  static const auto names = makeParameterNames();
  if (i < 0 || i >= kNumParameters) {
    throw InvalidArgument("HandPose::parameterName: index must be in [0, 27), got " +
                          std::to_string(i));
  }
  return names[static_cast<std::size_t>(i)];
}

void HandPose::setOrientation(const Eigen::Quaterniond& q) {
  params_[kQuaternionX] = q.x();
  params_[kQuaternionY] = q.y();
  params_[kQuaternionZ] = q.z();
  params_[kQuaternionW] = q.w();
}

Eigen::Quaterniond HandPose::orientation() const {
  const Eigen::Quaterniond q = quaternion();
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-12) {
    std::ostringstream msg;
    msg << "HandPose: quaternion (x, y, z, w) = (" << q.x() << ", " << q.y() << ", " << q.z()
        << ", " << q.w() << ") cannot be normalised (norm " << n << ")";
    throw InvalidArgument(msg.str());
  }
  return Eigen::Quaterniond(q.coeffs() / n);
}

void HandPose::validate() const {
  for (int i = 0; i < kNumParameters; ++i) {
    if (!std::isfinite(params_[i])) {
      std::ostringstream msg;
      msg << "HandPose: parameter " << i << " (" << parameterName(i)
          << ") is not finite: " << params_[i];
      throw InvalidArgument(msg.str());
    }
  }
  (void)orientation();
}

}  // namespace handtrack
