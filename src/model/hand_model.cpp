#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>

#include <cmath>
#include <sstream>
#include <utility>

#include <Eigen/Geometry>

namespace handtrack {

namespace {

using Mat3 = Eigen::Matrix3f;
using Vec3 = Eigen::Vector3f;

// Rz(a) · Rx(b): abduction about the joint frame's z, then flexion about the rotated x.
Mat3 rotZX(float a, float b) {
  const float ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  Mat3 m;
  m << ca, -sa * cb, sa * sb,  //
      sa, ca * cb, -ca * sb,   //
      0.0F, sb, cb;
  return m;
}

Mat3 rotX(float b) {
  const float cb = std::cos(b), sb = std::sin(b);
  Mat3 m;
  m << 1.0F, 0.0F, 0.0F,  //
      0.0F, cb, -sb,      //
      0.0F, sb, cb;
  return m;
}

// Writes one instance from its camera-frame rotation and origin.
void write(PrimitiveInstance& out, const Mat3& rotation, const Vec3& origin, PrimitiveType type,
           HandPart part, int index, float d0, float d1, float d2, float d3) {
  Eigen::Map<Mat3>(out.rotation) = rotation;
  out.translation[0] = origin.x();
  out.translation[1] = origin.y();
  out.translation[2] = origin.z();
  out.dims[0] = d0;
  out.dims[1] = d1;
  out.dims[2] = d2;
  out.dims[3] = d3;
  out.type = type;
  out.part = part;
  out.index = static_cast<std::uint8_t>(index);
  // Every cylinder of the model ends inside spheres or cap ellipsoids of its end sections.
  out.flags = type == PrimitiveType::kCylinder ? kPrimitiveCapsInside : 0;
}

// The pose's global transform. For a left hand `g` is the rotation times diag(−1, 1, 1) (the
// mirror through the hand frame's y–z plane), and a posed frame's local x axis is negated so
// the instance keeps a proper rotation.
struct Global {
  Mat3 g;
  Vec3 t;
  bool mirror;

  Mat3 frame(const Mat3& hand_frame) const {
    Mat3 rw = g * hand_frame;
    if (mirror) rw.col(0) = -rw.col(0);
    return rw;
  }
  Vec3 point(const Vec3& hand_point) const { return g * hand_point + t; }
};

// Cylinder frame along a finger segment: local z along the bone (−y of the joint frame),
// local x = joint x, local y = joint z, a proper rotation. (A column permutation, so it commutes
// with the global rotation.)
Mat3 boneFrame(const Mat3& joint) {
  Mat3 m;
  m.col(0) = joint.col(0);
  m.col(1) = joint.col(2);
  m.col(2) = -joint.col(1);
  return m;
}

void throwBadParameter(const HandPose& pose, int i) {
  std::ostringstream msg;
  msg << "HandModel::forwardKinematics: parameter " << i << " (" << HandPose::parameterName(i)
      << ") is not finite: " << pose[i];
  throw InvalidArgument(msg.str());
}

}  // namespace

HandModel::HandModel(HandDescription description) : description_(std::move(description)) {
  description_.validate();
  const auto s = static_cast<float>(description_.scale);
  for (int f = 0; f < kNumFingers; ++f) {
    const FingerDescription& fd = description_.fingers[static_cast<std::size_t>(f)];
    Chain& c = chains_[static_cast<std::size_t>(f)];
    const Eigen::Matrix3d rest = (Eigen::AngleAxisd(fd.rest[0], Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(fd.rest[1], Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(fd.rest[2], Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
    c.rest = rest.cast<float>();
    c.base = Eigen::Vector3d(fd.base[0], fd.base[1], fd.base[2]).cast<float>() * s;
    for (int k = 0; k < 3; ++k)
      c.lengths[k] = static_cast<float>(fd.lengths[static_cast<std::size_t>(k)]) * s;
    for (int k = 0; k < 4; ++k)
      c.radii[k] = static_cast<float>(fd.radii[static_cast<std::size_t>(k)]) * s;
  }
  const PalmDescription& p = description_.palm;
  wrist_ = Eigen::Vector3d(p.wrist[0], p.wrist[1], p.wrist[2]).cast<float>() * s;
  palm_half_width_ = static_cast<float>(p.half_width) * s;
  palm_half_thickness_ = static_cast<float>(p.half_thickness) * s;
  palm_length_ = static_cast<float>(p.length) * s;
  palm_cap_ = static_cast<float>(p.cap_length) * s;
}

HandModel HandModel::withPositionBounds(const Eigen::Vector3d& lower,
                                        const Eigen::Vector3d& upper) const {
  HandDescription d = description_;
  d.bounds.lower.segment<3>(HandPose::kPositionX) = lower;
  d.bounds.upper.segment<3>(HandPose::kPositionX) = upper;
  return HandModel(d);
}

HandPose HandModel::defaultPose() const {
  HandPose pose;
  pose.setPosition(Eigen::Vector3d(0.0, 0.0, 500.0));
  pose.setOrientation(Eigen::Quaterniond::Identity());
  constexpr double kNeutralSpread[kNumFingers] = {0.0, 0.10, 0.0, -0.10, -0.22};
  for (int f = 0; f < kNumFingers; ++f) {
    const auto finger = static_cast<Finger>(f);
    pose.setAngle(finger, FingerAngle::kBaseFlexion, 0.1);
    pose.setAngle(finger, FingerAngle::kBaseAbduction, kNeutralSpread[f]);
    pose.setAngle(finger, FingerAngle::kMiddleFlexion, 0.1);
    pose.setAngle(finger, FingerAngle::kDistalFlexion, 0.1);
  }
  return clamp(pose);
}

bool HandModel::contains(const HandPose& pose, std::string* why) const {
  const PoseBounds& b = bounds();
  for (int i = 0; i < HandPose::kNumParameters; ++i) {
    const double v = pose[i];
    if (!(v >= b.lower[i] && v <= b.upper[i])) {
      if (why != nullptr) {
        std::ostringstream msg;
        msg << "parameter " << i << " (" << HandPose::parameterName(i) << ") = " << v
            << " lies outside [" << b.lower[i] << ", " << b.upper[i] << "]";
        *why = msg.str();
      }
      return false;
    }
  }
  return true;
}

HandPose HandModel::clamp(const HandPose& pose) const {
  HandPose out = pose;
  out.vector() = pose.vector().cwiseMax(bounds().lower).cwiseMin(bounds().upper);
  return out;
}

void HandModel::forwardKinematics(const HandPose* poses, std::size_t count,
                                  PrimitiveInstance* primitives, Eigen::Vector3f* keypoints) const {
  if (count > 0 && poses == nullptr) {
    throw InvalidArgument("HandModel::forwardKinematics: poses is null for count " +
                          std::to_string(count));
  }
  const bool mirror = description_.handedness == Handedness::kLeft;
  for (std::size_t n = 0; n < count; ++n) {
    const HandPose& pose = poses[n];
    for (int i = 0; i < HandPose::kNumParameters; ++i) {
      if (!std::isfinite(pose[i])) throwBadParameter(pose, i);
    }
    const Eigen::Quaterniond q = pose.orientation();  // throws for a zero quaternion

    Global global{q.toRotationMatrix().cast<float>(), pose.position().cast<float>(), mirror};
    if (mirror) global.g.col(0) = -global.g.col(0);

    PrimitiveInstance* prim = primitives != nullptr ? primitives + n * kNumPrimitives : nullptr;
    Vec3* kp = keypoints != nullptr ? keypoints + n * kNumKeypoints : nullptr;

    if (prim != nullptr) {
      const float half = 0.5F * palm_length_;
      // The palm cylinder runs along the hand frame's −y: its frame is boneFrame(identity).
      const Mat3 palm = global.frame(Mat3::Identity());
      const Vec3 wrist_end = global.point(Vec3(0.0F, half, 0.0F));
      write(prim[0], boneFrame(palm), wrist_end, PrimitiveType::kCylinder, HandPart::kPalm, 0,
            palm_half_width_, palm_half_thickness_, palm_length_, 1.0F);
      write(prim[1], palm, wrist_end, PrimitiveType::kEllipsoid, HandPart::kPalm, 1,
            palm_half_width_, palm_cap_, palm_half_thickness_, 0.0F);
      write(prim[2], palm, global.point(Vec3(0.0F, -half, 0.0F)), PrimitiveType::kEllipsoid,
            HandPart::kPalm, 2, palm_half_width_, palm_cap_, palm_half_thickness_, 0.0F);
    }
    if (kp != nullptr) kp[0] = global.point(wrist_);

    for (int f = 0; f < kNumFingers; ++f) {
      const Chain& c = chains_[static_cast<std::size_t>(f)];
      const auto finger = static_cast<Finger>(f);
      const auto a0 = static_cast<float>(pose.angle(finger, FingerAngle::kBaseFlexion));
      const auto ab = static_cast<float>(pose.angle(finger, FingerAngle::kBaseAbduction));
      const auto a1 = static_cast<float>(pose.angle(finger, FingerAngle::kMiddleFlexion));
      const auto a2 = static_cast<float>(pose.angle(finger, FingerAngle::kDistalFlexion));
      Mat3 r[3];
      r[0] = c.rest * rotZX(ab, a0);
      r[1] = r[0] * rotX(a1);
      r[2] = r[1] * rotX(a2);
      Vec3 p[4];
      p[0] = c.base;
      for (int k = 0; k < 3; ++k) p[k + 1] = p[k] - c.lengths[k] * r[k].col(1);
      // Camera-frame joints and segment frames, each computed once and shared by the keypoints,
      // the joint spheres and the cones.
      Vec3 pw[4];
      for (int k = 0; k < 4; ++k) pw[k] = global.point(p[k]);
      if (kp != nullptr) {
        for (int k = 0; k < 4; ++k) kp[1 + 4 * f + k] = pw[k];
      }
      if (prim == nullptr) continue;
      Mat3 rw[3];
      for (int k = 0; k < 3; ++k) rw[k] = global.frame(r[k]);

      const auto part = static_cast<HandPart>(f + 1);
      if (finger == Finger::kThumb) {
        // Metacarpal ellipsoid spanning CMC → MCP, then spheres at MCP, IP, tip and two cones.
        const float half = 0.5F * c.lengths[0];
        write(prim[3], rw[0], global.point(p[0] - half * r[0].col(1)), PrimitiveType::kEllipsoid,
              part, 3, c.radii[0], half, c.radii[0], 0.0F);
        for (int k = 1; k < 4; ++k) {
          write(prim[3 + k], rw[k < 3 ? k : 2], pw[k], PrimitiveType::kEllipsoid, part, 3 + k,
                c.radii[k], c.radii[k], c.radii[k], 0.0F);
        }
        for (int k = 1; k < 3; ++k) {
          write(prim[6 + k], boneFrame(rw[k]), pw[k], PrimitiveType::kCylinder, part, 6 + k,
                c.radii[k], c.radii[k], c.lengths[k], c.radii[k + 1] / c.radii[k]);
        }
      } else {
        const int first = 9 + 7 * (f - 1);
        for (int k = 0; k < 4; ++k) {
          write(prim[first + k], rw[k < 3 ? k : 2], pw[k], PrimitiveType::kEllipsoid, part,
                first + k, c.radii[k], c.radii[k], c.radii[k], 0.0F);
        }
        for (int k = 0; k < 3; ++k) {
          write(prim[first + 4 + k], boneFrame(rw[k]), pw[k], PrimitiveType::kCylinder, part,
                first + 4 + k, c.radii[k], c.radii[k], c.lengths[k], c.radii[k + 1] / c.radii[k]);
        }
      }
    }
  }
}

void HandModel::computePhalanxEndpoints(const HandPose* poses, std::size_t count,
                                        Eigen::Vector3f* out) const {
  Vec3 kp[kNumKeypoints];
  for (std::size_t n = 0; n < count; ++n) {
    forwardKinematics(poses + n, 1, nullptr, kp);
    for (int i = 0; i < kNumPhalanxEndpoints; ++i) {
      out[n * kNumPhalanxEndpoints + static_cast<std::size_t>(i)] = kp[phalanxEndpointKeypoint(i)];
    }
  }
}

std::vector<PrimitiveInstance> HandModel::primitives(const HandPose& pose) const {
  std::vector<PrimitiveInstance> out(kNumPrimitives);
  forwardKinematics(&pose, 1, out.data(), nullptr);
  return out;
}

std::vector<Eigen::Vector3f> HandModel::keypoints(const HandPose& pose) const {
  std::vector<Eigen::Vector3f> out(kNumKeypoints);
  forwardKinematics(&pose, 1, nullptr, out.data());
  return out;
}

const std::string& HandModel::keypointName(int i) {
  static const std::array<std::string, kNumKeypoints> names = {"wrist",
                                                               "thumb_cmc",
                                                               "thumb_mcp",
                                                               "thumb_ip",
                                                               "thumb_tip",
                                                               "index_finger_mcp",
                                                               "index_finger_pip",
                                                               "index_finger_dip",
                                                               "index_finger_tip",
                                                               "middle_finger_mcp",
                                                               "middle_finger_pip",
                                                               "middle_finger_dip",
                                                               "middle_finger_tip",
                                                               "ring_finger_mcp",
                                                               "ring_finger_pip",
                                                               "ring_finger_dip",
                                                               "ring_finger_tip",
                                                               "pinky_mcp",
                                                               "pinky_pip",
                                                               "pinky_dip",
                                                               "pinky_tip"};
  if (i < 0 || i >= kNumKeypoints) {
    throw InvalidArgument("HandModel::keypointName: index must be in [0, 21), got " +
                          std::to_string(i));
  }
  return names[static_cast<std::size_t>(i)];
}

const std::array<std::array<int, 2>, 21>& HandModel::skeletonEdges() {
  // MediaPipe's HAND_CONNECTIONS.
  static const std::array<std::array<int, 2>, 21> edges = {
      {{0, 1},   {1, 2},   {2, 3},   {3, 4},   {0, 5},   {5, 6},   {6, 7},
       {7, 8},   {5, 9},   {9, 10},  {10, 11}, {11, 12}, {9, 13},  {13, 14},
       {14, 15}, {15, 16}, {13, 17}, {0, 17},  {17, 18}, {18, 19}, {19, 20}}};
  return edges;
}

}  // namespace handtrack
