// Tests of the pose-error metrics (eval/metrics.hpp): the paper's Δ and its summaries.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/hand_model.hpp>

namespace handtrack {
namespace {

TEST(MetricDelta, ZeroForIdenticalPoses) {
  const HandModel model;
  const HandPose p = model.defaultPose();
  EXPECT_EQ(eval::phalanxEndpointError(model, p, p), 0.0);
  EXPECT_EQ(eval::keypointError(model, p, p), 0.0);
}

TEST(MetricDelta, PureTranslationGivesItsLength) {
  const HandModel model;
  for (const Eigen::Vector3d& v :
       {Eigen::Vector3d(3.0, -4.0, 12.0), Eigen::Vector3d(0.0, 0.0, 40.0),
        Eigen::Vector3d(-7.5, 2.5, 0.0)}) {
    const HandPose a = model.defaultPose();
    HandPose b = a;
    b.setPosition(a.position() + v);
    EXPECT_NEAR(eval::phalanxEndpointError(model, b, a), v.norm(), 1e-4);
    EXPECT_NEAR(eval::keypointError(model, b, a), v.norm(), 1e-4);
  }
}

TEST(MetricDelta, SymmetricAndPositive) {
  const HandModel model;
  const HandPose a = model.defaultPose();
  HandPose b = a;
  b.setAngle(Finger::kIndex, FingerAngle::kBaseFlexion, 1.0);
  b.setAngle(Finger::kThumb, FingerAngle::kBaseAbduction, 0.4);
  b.setOrientation(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())));
  const double ab = eval::phalanxEndpointError(model, a, b);
  EXPECT_GT(ab, 1.0);
  EXPECT_EQ(ab, eval::phalanxEndpointError(model, b, a));
  EXPECT_EQ(eval::keypointError(model, a, b), eval::keypointError(model, b, a));
}

// Flexing only the pinky's distal joint moves only the pinky tip, along a chord of the circle
// of radius L (its last segment): Δ = chord / 20 over the end points, chord / 21 over all
// keypoints.
TEST(MetricDelta, OneMovedEndPointIsAveraged) {
  const HandModel model;
  const HandPose a = model.defaultPose();
  HandPose b = a;
  const double from = a.angle(Finger::kPinky, FingerAngle::kDistalFlexion);
  b.setAngle(Finger::kPinky, FingerAngle::kDistalFlexion, from + 0.8);
  const double length = model.description().fingers[4].lengths[2] * model.description().scale;
  const double chord = 2.0 * length * std::sin(0.4);
  EXPECT_NEAR(eval::phalanxEndpointError(model, a, b), chord / 20.0, 1e-4);
  EXPECT_NEAR(eval::keypointError(model, a, b), chord / 21.0, 1e-4);
}

TEST(MetricDelta, RejectsInvalidPoses) {
  const HandModel model;
  HandPose bad = model.defaultPose();
  bad[HandPose::kPositionX] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(eval::phalanxEndpointError(model, bad, model.defaultPose()), InvalidArgument);
}

TEST(MetricSummary, KnownVector) {
  const std::vector<double> v = {10.0, 1.0, 9.0, 2.0, 8.0, 3.0, 7.0, 4.0, 6.0, 5.0};
  const eval::SequenceError s = eval::summarize(v);
  EXPECT_EQ(s.per_frame, v);
  EXPECT_DOUBLE_EQ(s.mean, 5.5);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.p90, 9.1);  // 1 + 0.9 · 9, linear between the sorted values
  EXPECT_DOUBLE_EQ(s.max, 10.0);

  const eval::SequenceError odd = eval::summarize({3.0, 1.0, 2.0});
  EXPECT_DOUBLE_EQ(odd.median, 2.0);
  EXPECT_DOUBLE_EQ(odd.mean, 2.0);
  EXPECT_DOUBLE_EQ(odd.p90, 2.8);

  const eval::SequenceError one = eval::summarize({4.25});
  EXPECT_DOUBLE_EQ(one.mean, 4.25);
  EXPECT_DOUBLE_EQ(one.median, 4.25);
  EXPECT_DOUBLE_EQ(one.p90, 4.25);
  EXPECT_DOUBLE_EQ(one.max, 4.25);
}

TEST(MetricSummary, RejectsEmptyAndInvalidValues) {
  EXPECT_THROW(eval::summarize({}), InvalidArgument);
  EXPECT_THROW(eval::summarize({1.0, -0.5}), InvalidArgument);
  try {
    eval::summarize({1.0, std::numeric_limits<double>::infinity()});
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("per_frame[1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handtrack

namespace handtrack::eval {
namespace {

TEST(Metrics, PercentileInterpolatesLikeNumPy) {
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile({0.0, 10.0}, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(percentile({7.0}, 0.9), 7.0);
  EXPECT_THROW(percentile({}, 0.5), InvalidArgument);
  EXPECT_THROW(percentile({1.0}, 1.5), InvalidArgument);
}

}  // namespace
}  // namespace handtrack::eval

namespace handtrack::eval {
namespace {

// Across models: a hand 0.9 × the default in the same pose is the default's keypoints pulled
// toward the palm centre by 10 %, so the error is 0.1 × the mean distance of the keypoints
// from the palm centre; with one model the four-model forms equal the two-model ones.
TEST(Metrics, ErrorsAcrossModelsMeasureTheSizeDifference) {
  const HandModel def;
  HandDescription small = HandDescription::defaultRight();
  small.scale = 0.9;
  const HandModel sm(small);
  const HandPose pose = def.defaultPose();
  const auto k = def.keypoints(pose);
  double all = 0.0, ends = 0.0;
  for (int i = 0; i < HandModel::kNumKeypoints; ++i) {
    const double d = 0.1 * (k[static_cast<std::size_t>(i)].cast<double>() - pose.position()).norm();
    all += d;
    if (i >= 1) ends += d;
  }
  EXPECT_NEAR(keypointError(def, pose, sm, pose), all / 21.0, 1e-3);
  EXPECT_NEAR(phalanxEndpointError(sm, pose, def, pose), ends / 20.0, 1e-3);
  HandPose other = pose;
  other[2] += 7.0;
  EXPECT_DOUBLE_EQ(keypointError(def, other, def, pose), keypointError(def, other, pose));
  EXPECT_DOUBLE_EQ(phalanxEndpointError(def, other, def, pose),
                   phalanxEndpointError(def, other, pose));
  EXPECT_NEAR(keypointError(def, other, def, pose), 7.0, 1e-4);
}

}  // namespace
}  // namespace handtrack::eval
