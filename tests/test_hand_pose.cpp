#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include <handtrack/errors.hpp>
#include <handtrack/hand_pose.hpp>

namespace handtrack {
namespace {

TEST(HandPose, DefaultIsIdentityAtOrigin) {
  const HandPose p;
  EXPECT_EQ(p.position(), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(p[HandPose::kQuaternionW], 1.0);
  EXPECT_TRUE(p.orientation().isApprox(Eigen::Quaterniond::Identity()));
}

TEST(HandPose, IndicesFollowTheDocumentedLayout) {
  EXPECT_EQ(HandPose::index(Finger::kThumb, FingerAngle::kBaseFlexion), 7);
  EXPECT_EQ(HandPose::index(Finger::kThumb, FingerAngle::kDistalFlexion), 10);
  EXPECT_EQ(HandPose::index(Finger::kIndex, FingerAngle::kBaseAbduction), 12);
  EXPECT_EQ(HandPose::index(Finger::kPinky, FingerAngle::kDistalFlexion), 26);
  EXPECT_EQ(HandPose::parameterName(0), "position_x");
  EXPECT_EQ(HandPose::parameterName(6), "quaternion_w");
  EXPECT_EQ(HandPose::parameterName(12), "index_base_abduction");
  EXPECT_EQ(HandPose::parameterName(26), "pinky_distal_flexion");
  std::set<std::string> names;
  for (int i = 0; i < HandPose::kNumParameters; ++i) names.insert(HandPose::parameterName(i));
  EXPECT_EQ(names.size(), 27U);
  EXPECT_THROW(HandPose::parameterName(27), std::invalid_argument);
  EXPECT_THROW(HandPose::parameterName(-1), std::invalid_argument);
}

TEST(HandPose, FromDataChecksTheSize) {
  double data[28] = {};
  data[6] = 1.0;
  EXPECT_NO_THROW(HandPose::fromData(data, 27));
  try {
    HandPose::fromData(data, 28);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("28"), std::string::npos) << e.what();
  }
}

TEST(HandPose, ValidateNamesTheBadParameter) {
  HandPose p;
  p.setAngle(Finger::kRing, FingerAngle::kMiddleFlexion, std::numeric_limits<double>::quiet_NaN());
  try {
    p.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ring_middle_flexion"), std::string::npos) << e.what();
  }
  HandPose zero;
  zero[HandPose::kQuaternionW] = 0.0;
  EXPECT_THROW(zero.validate(), std::invalid_argument);
  EXPECT_THROW(zero.orientation(), InvalidArgument);
}

TEST(HandPose, OrientationIsNormalised) {
  HandPose p;
  p.setOrientation(Eigen::Quaterniond(2.0, 0.5, -1.0, 0.25));
  EXPECT_NEAR(p.orientation().norm(), 1.0, 1e-15);
  EXPECT_NEAR(p.quaternion().w(), 2.0, 0.0);
}

}  // namespace
}  // namespace handtrack
