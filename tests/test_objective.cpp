#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <handtrack/errors.hpp>
#include <handtrack/objective.hpp>

#include "support/test_support.hpp"

namespace handtrack {
namespace {

TEST(Objective, OptionsValidation) {
  EXPECT_NO_THROW(ObjectiveOptions{}.validate());
  ObjectiveOptions p;
  p.lambda = -1;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p = {};
  p.thresholds.d_m = 50;  // > d_M
  EXPECT_THROW(p.validate(), InvalidArgument);
  p = {};
  p.epsilon = 0;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p = {};
  p.thresholds.d_M = std::numeric_limits<float>::infinity();
  try {
    p.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "ObjectiveOptions::thresholds.d_M must be finite and > 0, got inf");
  }
}

TEST(Objective, DefaultsAreThePapers) {
  const ObjectiveOptions p;
  EXPECT_EQ(p.lambda, 20.0);
  EXPECT_EQ(p.lambda_collision, 10.0);
  EXPECT_EQ(p.thresholds.d_m, 10.0F);
  EXPECT_EQ(p.thresholds.d_M, 40.0F);
}

TEST(Objective, CollisionPenaltyIsZeroApartAndLinearWhenCrossing) {
  const HandModel model;
  HandPose pose = model.defaultPose();
  EXPECT_EQ(Objective::collisionPenalty(pose), 0.0);
  // Index and middle parallel: touching, not crossing.
  pose.setAngle(Finger::kIndex, FingerAngle::kBaseAbduction, 0.0);
  pose.setAngle(Finger::kMiddle, FingerAngle::kBaseAbduction, 0.0);
  EXPECT_EQ(Objective::collisionPenalty(pose), 0.0);
  for (double x : {0.05, 0.1, 0.2, 0.4}) {
    pose.setAngle(Finger::kMiddle, FingerAngle::kBaseAbduction, x);  // middle crosses over index
    EXPECT_NEAR(Objective::collisionPenalty(pose), x, 1e-15);
  }
  // Two crossings add up; the thumb is not part of k_c.
  pose.setAngle(Finger::kPinky, FingerAngle::kBaseAbduction, 0.1);  // pinky crosses ring (-0.1)
  EXPECT_NEAR(Objective::collisionPenalty(pose), 0.4 + 0.2, 1e-15);
  pose.setAngle(Finger::kThumb, FingerAngle::kBaseAbduction, -0.3);
  EXPECT_NEAR(Objective::collisionPenalty(pose), 0.6, 1e-15);
}

TEST(Objective, EnergyFromSumsIsEquation2) {
  const HandModel model;
  auto r = test::cpuRenderer();
  Objective objective(model, *r);
  HypothesisSums s;
  s.depth_difference = 1200.0;
  s.skin_and_match = 300;
  s.skin_or_match = 400;
  const EnergyTerms e = objective.energyFromSums(s, model.defaultPose());
  EXPECT_NEAR(e.depth, 1200.0 / (400.0 + 1e-6), 1e-12);
  EXPECT_NEAR(e.skin, 20.0 * (1.0 - 600.0 / 700.0), 1e-12);
  EXPECT_EQ(e.collision, 0.0);
  s = {};
  EXPECT_EQ(objective.energyFromSums(s, model.defaultPose()).total(),
            0.0);  // empty agrees with empty
}

class ObjectiveAtGroundTruth : public ::testing::TestWithParam<int> {};

TEST_P(ObjectiveAtGroundTruth, IsMinimalAgainstPerturbations) {
  const HandModel model;
  auto r = test::cpuRenderer();
  std::mt19937 rng(static_cast<unsigned>(GetParam()));
  HandPose gt = test::randomPose(model, rng, 550.0);
  // Make k_c(gt) > 0 in some cases: E(gt) must then be exactly λ_k·k_c(gt).
  if (GetParam() % 2 == 1) {
    gt.setAngle(Finger::kRing, FingerAngle::kBaseAbduction,
                gt.angle(Finger::kMiddle, FingerAngle::kBaseAbduction) + 0.05);
    gt = model.clamp(gt);
  }
  const CameraIntrinsics cam = test::vgaCamera();
  Objective objective(model, *r);
  objective.setObservation(test::renderedTile(*r, model, gt, cam, 64));
  double e_gt = 0;
  objective.evaluate(&gt, 1, &e_gt);
  EXPECT_NEAR(e_gt, 10.0 * Objective::collisionPenalty(gt), 1e-9);

  std::vector<HandPose> perturbed;
  for (int i = 0; i < 300; ++i) {
    const double scale = 0.2 + 0.8 * (i % 5) / 4.0;
    perturbed.push_back(test::perturb(model, gt, rng, 8.0 * scale, 0.05 * scale, 0.15 * scale));
  }
  std::vector<double> e(perturbed.size());
  objective.evaluate(perturbed.data(), perturbed.size(), e.data());
  int strictly_worse = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    EXPECT_GE(e[i], e_gt) << "perturbation " << i;
    strictly_worse += e[i] > e_gt ? 1 : 0;
  }
  // Only perturbations of invisible parts can tie.
  EXPECT_GE(strictly_worse, 285);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ObjectiveAtGroundTruth, ::testing::Values(1, 2, 3, 4));

TEST(Objective, EnergyGrowsWithDisplacement) {
  const HandModel model;
  auto r = test::cpuRenderer();
  const HandPose gt = model.defaultPose();
  Objective objective(model, *r);
  objective.setObservation(test::renderedTile(*r, model, gt, test::vgaCamera(), 64));
  double last = -1;
  for (double dx : {0.0, 2.0, 5.0, 10.0, 20.0, 40.0}) {
    HandPose p = gt;
    p[HandPose::kPositionX] += dx;
    double e = 0;
    objective.evaluate(&p, 1, &e);
    EXPECT_GT(e, last) << dx;
    last = e;
  }
}

TEST(Objective, TermsAddUpAndBadInputsThrow) {
  const HandModel model;
  auto r = test::cpuRenderer();
  Objective objective(model, *r);
  HandPose p = model.defaultPose();
  double e = 0;
  EXPECT_THROW(objective.evaluate(&p, 1, &e), InvalidArgument);  // no observation yet
  objective.setObservation(test::renderedTile(*r, model, p, test::vgaCamera(), 64));
  p[HandPose::kPositionX] += 7.0;
  EnergyTerms t;
  objective.evaluateTerms(&p, 1, &t);
  objective.evaluate(&p, 1, &e);
  EXPECT_DOUBLE_EQ(t.total(), e);
  EXPECT_GT(t.depth, 0.0);
  EXPECT_GT(t.skin, 0.0);
  p[HandPose::kQuaternionW] = std::numeric_limits<double>::quiet_NaN();
  try {
    objective.evaluate(&p, 1, &e);
    FAIL();
  } catch (const InvalidArgument& ex) {
    EXPECT_NE(std::string(ex.what()).find("quaternion_w"), std::string::npos) << ex.what();
  }
  ObjectiveOptions bad;
  bad.lambda = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Objective(model, *r, bad), InvalidArgument);
}

}  // namespace
}  // namespace handtrack
