#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>

namespace handtrack {
namespace {

using Vec3 = Eigen::Vector3f;
constexpr int kP = HandModel::kNumPrimitives;
constexpr int kK = HandModel::kNumKeypoints;

double u01(std::mt19937& rng) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }

HandPose randomPose(const HandModel& model, std::mt19937& rng) {
  HandPose p;
  const PoseBounds& b = model.bounds();
  for (int i = 0; i < HandPose::kNumParameters; ++i) {
    std::uniform_real_distribution<double> u(b.lower[i], b.upper[i]);
    p[i] = u(rng);
  }
  std::normal_distribution<double> n(0.0, 1.0);
  p.setOrientation(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized());
  p.setPosition(Eigen::Vector3d(u01(rng) * 400 - 200, u01(rng) * 400 - 200, 300 + 900 * u01(rng)));
  return p;
}

Eigen::Map<const Eigen::Matrix3f> rotationOf(const PrimitiveInstance& p) {
  return Eigen::Map<const Eigen::Matrix3f>(p.rotation);
}
Vec3 originOf(const PrimitiveInstance& p) {
  return {p.translation[0], p.translation[1], p.translation[2]};
}

// Distance between consecutive joint keypoints of every finger (5 × 3 values).
std::vector<float> boneLengths(const std::vector<Vec3>& kp) {
  std::vector<float> out;
  for (int f = 0; f < 5; ++f) {
    for (int k = 0; k < 3; ++k) out.push_back((kp[1 + 4 * f + k + 1] - kp[1 + 4 * f + k]).norm());
  }
  return out;
}

}  // namespace

TEST(HandModel, BoundsAreOrderedAndContainTheDefaultPose) {
  for (const HandModel& model : {HandModel(), HandModel(HandDescription::defaultLeft())}) {
    const PoseBounds& b = model.bounds();
    for (int i = 0; i < HandPose::kNumParameters; ++i) {
      EXPECT_LT(b.lower[i], b.upper[i]) << HandPose::parameterName(i);
    }
    std::string why;
    EXPECT_TRUE(model.contains(model.defaultPose(), &why)) << why;
    HandPose bad = model.defaultPose();
    bad.setAngle(Finger::kMiddle, FingerAngle::kMiddleFlexion, 3.0);
    EXPECT_FALSE(model.contains(bad, &why));
    EXPECT_NE(why.find("middle_middle_flexion"), std::string::npos) << why;
    EXPECT_NE(why.find("3"), std::string::npos) << why;
    EXPECT_TRUE(model.contains(model.clamp(bad)));
    bad[0] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(model.contains(bad));
  }
}

TEST(HandModel, PositionBoundsAreSettable) {
  const HandModel m =
      HandModel().withPositionBounds(Eigen::Vector3d(-10, -20, 300), Eigen::Vector3d(10, 20, 700));
  EXPECT_EQ(m.bounds().lower[2], 300.0);
  EXPECT_EQ(m.bounds().upper[1], 20.0);
  EXPECT_TRUE(m.contains(m.defaultPose()));
  EXPECT_THROW(HandModel().withPositionBounds(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 0)),
               InvalidArgument);
}

TEST(HandModel, KeypointNamesAreMediaPipes) {
  const char* expected[kK] = {"wrist",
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
  for (int i = 0; i < kK; ++i) EXPECT_EQ(HandModel::keypointName(i), expected[i]);
  EXPECT_THROW(HandModel::keypointName(21), InvalidArgument);
  for (const auto& e : HandModel::skeletonEdges()) {
    EXPECT_GE(e[0], 0);
    EXPECT_LT(e[1], kK);
  }
}

TEST(HandModel, PrimitiveLayoutMatchesThePaper) {
  const HandModel model;
  const auto prims = model.primitives(model.defaultPose());
  ASSERT_EQ(prims.size(), 37U);
  int palm_cyl = 0, palm_ell = 0, spheres = 0, cones = 0, ellipsoids = 0;
  for (int i = 0; i < kP; ++i) {
    const PrimitiveInstance& p = prims[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.index, i);
    const bool round = p.dims[0] == p.dims[1] && p.dims[1] == p.dims[2];
    if (p.part == HandPart::kPalm) {
      (p.type == PrimitiveType::kCylinder ? palm_cyl : palm_ell)++;
      if (p.type == PrimitiveType::kCylinder) {
        EXPECT_EQ(p.dims[3], 1.0F);
      }
    } else if (p.type == PrimitiveType::kCylinder) {
      ++cones;
      EXPECT_LT(p.dims[3], 1.0F);  // fingers taper
    } else {
      (round ? spheres : ellipsoids)++;
    }
  }
  EXPECT_EQ(palm_cyl, 1);
  EXPECT_EQ(palm_ell, 2);
  EXPECT_EQ(spheres, 4 * 4 + 3);
  EXPECT_EQ(cones, 4 * 3 + 2);
  EXPECT_EQ(ellipsoids, 1);
}

TEST(HandModel, ShapesAreInvariantUnderPose) {
  for (const auto& desc : {HandDescription::defaultRight(), HandDescription::defaultLeft()}) {
    const HandModel model(desc);
    std::mt19937 rng(1234);
    const auto ref_prims = model.primitives(model.defaultPose());
    const auto ref_bones = boneLengths(model.keypoints(model.defaultPose()));
    for (int trial = 0; trial < 500; ++trial) {
      const HandPose pose = randomPose(model, rng);
      ASSERT_TRUE(model.contains(pose));
      const auto prims = model.primitives(pose);
      const auto kp = model.keypoints(pose);
      for (const Vec3& k : kp) ASSERT_TRUE(k.allFinite());
      const auto bones = boneLengths(kp);
      for (std::size_t i = 0; i < bones.size(); ++i) ASSERT_NEAR(bones[i], ref_bones[i], 1e-3);
      for (int i = 0; i < kP; ++i) {
        const auto& p = prims[static_cast<std::size_t>(i)];
        const auto& r = ref_prims[static_cast<std::size_t>(i)];
        for (int d = 0; d < 4; ++d) ASSERT_EQ(p.dims[d], r.dims[d]) << "primitive " << i;
        ASSERT_EQ(p.type, r.type);
        const Eigen::Matrix3f rot = rotationOf(p);
        ASSERT_TRUE(rot.allFinite() && originOf(p).allFinite());
        ASSERT_TRUE((rot.transpose() * rot).isApprox(Eigen::Matrix3f::Identity(), 1e-5F));
        ASSERT_NEAR(rot.determinant(), 1.0F, 1e-5F);
      }
      // Cones join the spheres at both of their ends.
      for (int i = 0; i < kP; ++i) {
        const auto& c = prims[static_cast<std::size_t>(i)];
        if (c.type != PrimitiveType::kCylinder || c.part == HandPart::kPalm) continue;
        const Vec3 end = originOf(c) + c.dims[2] * rotationOf(c).col(2);
        const auto& next =
            prims[static_cast<std::size_t>(c.part == HandPart::kThumb ? i - 2 : i - 3)];
        ASSERT_LT((end - originOf(next)).norm(), 1e-3F) << "cone " << i;
      }
    }
  }
}

TEST(HandModel, StraightFingersHaveTheDocumentedLengths) {
  HandDescription desc = HandDescription::defaultRight();
  desc.scale = 1.1;
  const HandModel model(desc);
  HandPose pose = model.defaultPose();
  for (int i = HandPose::kFirstFingerAngle; i < HandPose::kNumParameters; ++i) pose[i] = 0.0;
  const auto kp = model.keypoints(pose);
  for (int f = 0; f < 5; ++f) {
    const auto& fd = desc.fingers[static_cast<std::size_t>(f)];
    const Vec3 dir = (kp[1 + 4 * f + 1] - kp[1 + 4 * f]).normalized();
    for (int k = 0; k < 3; ++k) {
      const Vec3 seg = kp[1 + 4 * f + k + 1] - kp[1 + 4 * f + k];
      EXPECT_NEAR(seg.norm(), fd.lengths[static_cast<std::size_t>(k)] * 1.1, 1e-3) << f << k;
      EXPECT_NEAR(seg.normalized().dot(dir), 1.0F, 1e-6F) << "finger " << f << " is not straight";
    }
    if (f > 0) {
      // Non-thumb fingers with zero angles point straight up the image (−y) in the palm plane.
      EXPECT_NEAR(dir.y(), -1.0F, 1e-6F);
      EXPECT_NEAR((kp[1 + 4 * f] - pose.position().cast<float>()).x(), fd.base[0] * 1.1, 1e-3);
    }
  }
}

TEST(HandModel, FlexingAFingerMovesOnlyItsDescendants) {
  const HandModel model;
  const HandPose base = model.defaultPose();
  const auto kp0 = model.keypoints(base);
  const auto pr0 = model.primitives(base);
  for (int f = 0; f < 5; ++f) {
    for (int a = 0; a < 4; ++a) {
      HandPose moved = base;
      const auto finger = static_cast<Finger>(f);
      const auto angle = static_cast<FingerAngle>(a);
      moved.setAngle(finger, angle, base.angle(finger, angle) + 0.3);
      const auto kp = model.keypoints(moved);
      // The joint a angle acts at: base joint for angles 0 and 1, then middle, then distal.
      const int joint = a <= 1 ? 0 : a - 1;
      for (int i = 0; i < kK; ++i) {
        const bool descendant = i >= 1 + 4 * f + joint + 1 && i <= 4 + 4 * f;
        const float d = (kp[static_cast<std::size_t>(i)] - kp0[static_cast<std::size_t>(i)]).norm();
        if (descendant) {
          EXPECT_GT(d, 0.5F) << "finger " << f << " angle " << a << " keypoint " << i;
        } else {
          EXPECT_EQ(d, 0.0F) << "finger " << f << " angle " << a << " keypoint " << i;
        }
      }
      const auto pr = model.primitives(moved);
      for (int i = 0; i < kP; ++i) {
        if (static_cast<int>(pr[static_cast<std::size_t>(i)].part) == f + 1) continue;
        EXPECT_EQ(originOf(pr[static_cast<std::size_t>(i)]),
                  originOf(pr0[static_cast<std::size_t>(i)]));
      }
    }
  }
}

TEST(HandModel, LeftHandIsTheRightHandMirrored) {
  // Mirror plane: the hand frame's y–z plane, i.e. the plane through the pose's position with
  // normal R·x in the camera frame.
  const HandModel right;
  const HandModel left(HandDescription::defaultLeft());
  std::mt19937 rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    const HandPose pose = randomPose(right, rng);
    const Vec3 c = pose.position().cast<float>();
    const Vec3 n = (pose.orientation().toRotationMatrix().col(0)).cast<float>();
    const auto reflect = [&](const Vec3& p) -> Vec3 { return p - 2.0F * n.dot(p - c) * n; };
    const auto kr = right.keypoints(pose);
    const auto kl = left.keypoints(pose);
    for (int i = 0; i < kK; ++i) {
      ASSERT_LT((reflect(kr[static_cast<std::size_t>(i)]) - kl[static_cast<std::size_t>(i)]).norm(),
                1e-3F);
    }
    const auto pr = right.primitives(pose);
    const auto pl = left.primitives(pose);
    for (int i = 0; i < kP; ++i) {
      const auto& a = pr[static_cast<std::size_t>(i)];
      const auto& b = pl[static_cast<std::size_t>(i)];
      ASSERT_LT((reflect(originOf(a)) - originOf(b)).norm(), 1e-3F);
      // Local y and z axes are reflected, local x is reflected and negated (kept proper).
      const Eigen::Matrix3f ra = rotationOf(a), rb = rotationOf(b);
      const auto reflectDir = [&](const Vec3& d) -> Vec3 { return d - 2.0F * n.dot(d) * n; };
      ASSERT_LT((reflectDir(ra.col(1)) - rb.col(1)).norm(), 1e-5F);
      ASSERT_LT((reflectDir(ra.col(2)) - rb.col(2)).norm(), 1e-5F);
      ASSERT_LT((reflectDir(ra.col(0)) + rb.col(0)).norm(), 1e-5F);
      for (int d = 0; d < 4; ++d) ASSERT_EQ(a.dims[d], b.dims[d]);
    }
  }
  // The thumb is on +x for a right hand seen palm-on, on −x for a left one.
  EXPECT_GT(right.keypoints(right.defaultPose())[4].x(), 0.0F);
  EXPECT_LT(left.keypoints(left.defaultPose())[4].x(), 0.0F);
}

TEST(HandModel, ScaledQuaternionGivesTheSameOutput) {
  const HandModel model;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const HandPose pose = randomPose(model, rng);
    const auto kp = model.keypoints(pose);
    const auto pr = model.primitives(pose);
    for (double k : {2.0, 0.25, 3.7, 1e-3, 1e3}) {
      HandPose scaled = pose;
      for (int i = HandPose::kQuaternionX; i <= HandPose::kQuaternionW; ++i) scaled[i] *= k;
      const auto kps = model.keypoints(scaled);
      const auto prs = model.primitives(scaled);
      for (int i = 0; i < kK; ++i) {
        if (k == 2.0 || k == 0.25) {
          ASSERT_EQ(kps[static_cast<std::size_t>(i)], kp[static_cast<std::size_t>(i)]);  // exact
        } else {
          ASSERT_LT((kps[static_cast<std::size_t>(i)] - kp[static_cast<std::size_t>(i)]).norm(),
                    1e-4F);
        }
      }
      for (int i = 0; i < kP; ++i) {
        ASSERT_LT(
            (originOf(prs[static_cast<std::size_t>(i)]) - originOf(pr[static_cast<std::size_t>(i)]))
                .norm(),
            1e-4F);
      }
    }
  }
}

TEST(HandModel, BadPosesThrowClearErrors) {
  const HandModel model;
  HandPose zero = model.defaultPose();
  for (int i = HandPose::kQuaternionX; i <= HandPose::kQuaternionW; ++i) zero[i] = 0.0;
  try {
    (void)model.keypoints(zero);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("quaternion"), std::string::npos) << e.what();
  }
  HandPose nan = model.defaultPose();
  nan[HandPose::index(Finger::kThumb, FingerAngle::kBaseAbduction)] =
      std::numeric_limits<double>::infinity();
  try {
    (void)model.primitives(nan);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("thumb_base_abduction"), std::string::npos) << e.what();
  }
  EXPECT_THROW(model.forwardKinematics(nullptr, 3, nullptr, nullptr), InvalidArgument);
  EXPECT_NO_THROW(model.forwardKinematics(nullptr, 0, nullptr, nullptr));
}

TEST(HandModel, BatchEqualsSinglePoseAndPhalanxEndpointsAreKeypoints) {
  const HandModel model;
  std::mt19937 rng(5);
  std::vector<HandPose> poses;
  for (int i = 0; i < 64; ++i) poses.push_back(randomPose(model, rng));
  std::vector<PrimitiveInstance> prims(poses.size() * kP);
  std::vector<Vec3> kps(poses.size() * kK);
  std::vector<Vec3> ends(poses.size() * HandModel::kNumPhalanxEndpoints);
  model.forwardKinematics(poses.data(), poses.size(), prims.data(), kps.data());
  model.computePhalanxEndpoints(poses.data(), poses.size(), ends.data());
  for (std::size_t n = 0; n < poses.size(); ++n) {
    const auto kp = model.keypoints(poses[n]);
    const auto pr = model.primitives(poses[n]);
    for (int i = 0; i < kK; ++i)
      ASSERT_EQ(kps[n * kK + static_cast<std::size_t>(i)], kp[static_cast<std::size_t>(i)]);
    for (int i = 0; i < kP; ++i)
      ASSERT_EQ(originOf(prims[n * kP + static_cast<std::size_t>(i)]),
                originOf(pr[static_cast<std::size_t>(i)]));
    for (int i = 0; i < HandModel::kNumPhalanxEndpoints; ++i) {
      ASSERT_EQ(ends[n * 20 + static_cast<std::size_t>(i)], kp[static_cast<std::size_t>(i + 1)]);
    }
    // Joint spheres sit on the joint keypoints.
    ASSERT_LT((originOf(pr[9]) - kp[5]).norm(), 1e-4F);        // index MCP
    ASSERT_LT((originOf(pr[36 - 3]) - kp[20]).norm(), 1e-4F);  // pinky tip
  }
}

}  // namespace handtrack
