// The renderer conformance suite: one set of tests that every renderer configuration of
// tests/support/renderer_configs.hpp must pass (the CPU backend with each instruction set this
// machine runs, "portable" included; "reference"; "gl" where it starts here), with the CPU
// backend as the yardstick where no closed form exists.
//
//  - depths at covered pixels within 0.5 mm of double-precision analytic ray casting (spheres,
//    ellipsoids, cylinders, cones, caps, occlusion, hands), tile and full 640×480 frames; the
//    exact backends (all but GL) within 1e-3 mm;
//  - coverage agreeing with the CPU backend on >= 99.5 % of tile pixels;
//  - the three sums of Eq. 2 within 1 % of the CPU backend's on seeded random poses (tile
//    sizes 32, 64, 128), and the same ranking of hypotheses whose energies differ clearly;
//  - batches larger than one GL pass, empty batches, hypotheses partly outside the tile or
//    behind the camera, several renderers in one process, use from another thread, thread
//    bindings (Renderer::bindThread);
//  - the argument checks of the Renderer base, the same for every backend;
//  - HANDTRACK_DISABLE_EGL=1: "gl" fails clearly and "auto" gives a working CPU renderer.
//
// Kept small enough to run in well under a minute on llvmpipe with 2 cores (it runs in CI on
// every commit); renderers are created once per backend and shared by the tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/tracker.hpp>

#include "support/analytic.hpp"
#include "support/renderer_configs.hpp"
#include "support/test_support.hpp"

namespace handtrack {
namespace {

using Eigen::Vector3d;
using test::analyticDepth;
using test::makeInstance;
using test::RendererConfig;
using test::smallCamera;
using test::someRotation;

constexpr double kDepthTolerance = 0.5;       // mm, against the analytic depth
constexpr double kCoverageAgreement = 0.995;  // fraction of tile pixels
constexpr double kSumTolerance = 0.01;        // relative, against the CPU backend

bool glBuilt() {
  const auto names = availableRenderers();
  return std::find(names.begin(), names.end(), "gl") != names.end();
}

std::unique_ptr<Renderer> make(const RendererOptions& options, int per_pass = 64) {
  RendererOptions o = options;
  o.gl_hypotheses_per_pass = per_pass;
  return createRenderer(o);
}

std::unique_ptr<Renderer> make(RendererBackend backend) {
  RendererOptions o;
  o.backend = backend;
  return make(o);
}

// One renderer per configuration for the whole suite (a GL context and its shaders are not free
// on llvmpipe).
Renderer& shared(const RendererConfig& config) {
  static std::map<std::string, std::unique_ptr<Renderer>> renderers;
  auto& r = renderers[config.label];
  if (!r) r = make(config.options);
  return *r;
}

// The yardstick: the CPU backend with its default (widest) kernels.
Renderer& cpu() {
  static const std::unique_ptr<Renderer> r = make(RendererBackend::kCpu);
  return *r;
}

std::vector<float> depthOf(Renderer& r, const CameraIntrinsics& cam,
                           const std::vector<PrimitiveInstance>& prims) {
  std::vector<float> depth(static_cast<std::size_t>(cam.width) *
                           static_cast<std::size_t>(cam.height));
  r.renderDepth(cam, prims.data(), prims.size(), depth.data());
  return depth;
}

class Conformance : public ::testing::TestWithParam<RendererConfig> {
 protected:
  Renderer& renderer() { return shared(GetParam()); }
  bool slow() const { return GetParam().is(RendererBackend::kReference); }  // naive: small batches
  bool gl() const { return GetParam().is(RendererBackend::kGl); }
  void expectAnalytic(const std::vector<PrimitiveInstance>& prims) {
    test::expectAnalytic(renderer(), prims, GetParam().analyticTolerance());
  }
};

TEST_P(Conformance, SphereAndEllipsoidDepthsAreAnalytic) {
  expectAnalytic({makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                               Vector3d(12, -7, 480), 25, 25, 25, 0)});
  expectAnalytic({makeInstance(PrimitiveType::kEllipsoid, someRotation(0.3, 0.9, -0.4),
                               Vector3d(-15, 10, 520), 40, 15, 25, 0)});
}

TEST_P(Conformance, CylinderAndConeDepthsAreAnalytic) {
  // Side view, oblique view and looking down the axis (a cap visible); with and without caps.
  for (const auto& rot : {someRotation(0.0, 1.5708, 0.0), someRotation(0.4, 0.7, 0.2),
                          someRotation(0.1, 0.15, 0.0)}) {
    for (float taper : {1.0F, 0.6F}) {
      auto c = makeInstance(PrimitiveType::kCylinder, rot, Vector3d(5, 3, 450), 18, 12, 60, taper);
      expectAnalytic({c});
    }
  }
  // Caps inside other primitives (as in the hand model): a cone capped by its end spheres.
  auto cone = makeInstance(PrimitiveType::kCylinder, someRotation(0.4, 0.7, 0.2),
                           Vector3d(5, 3, 450), 12, 12, 50, 0.7F);
  cone.flags = kPrimitiveCapsInside;
  const Eigen::Matrix3d r = someRotation(0.4, 0.7, 0.2);
  const Vector3d end = Vector3d(5, 3, 450) + 50.0 * r.col(2);
  expectAnalytic({cone,
                  makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                               Vector3d(5, 3, 450), 12, 12, 12, 0),
                  makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(), end, 8.4F,
                               8.4F, 8.4F, 0)});
}

TEST_P(Conformance, CapAndOcclusionAreExact) {
  // Axis pointing away from the camera: the near cap is a flat disc at 400 mm.
  const auto c = makeInstance(PrimitiveType::kCylinder, Eigen::Matrix3d::Identity(),
                              Vector3d(0, 0, 400), 20, 20, 50, 0.5F);
  const CameraIntrinsics cam = smallCamera();
  const std::vector<float> depth = depthOf(renderer(), cam, {c});
  const int x = static_cast<int>(std::round(cam.cx)), y = static_cast<int>(std::round(cam.cy));
  EXPECT_NEAR(depth[static_cast<std::size_t>(y * cam.width + x)], 400.0F, 1e-3F);
  const auto far = makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                                Vector3d(0, 0, 600), 60, 60, 60, 0);
  const auto near = makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                                 Vector3d(10, 5, 450), 20, 20, 20, 0);
  expectAnalytic({far, near});  // order must not matter
  expectAnalytic({near, far});
}

TEST_P(Conformance, HandDepthIsAnalyticForRandomPoses) {
  const HandModel model;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    HandPose pose = test::randomPose(model, rng, 0.0);
    pose.setPosition(Eigen::Vector3d(0, 0, 700));
    expectAnalytic(model.primitives(pose));
  }
}

TEST_P(Conformance, HandDepthIsAnalyticOnAFullVgaFrame) {
  const HandModel model;
  std::mt19937 rng(11);
  const CameraIntrinsics cam = test::vgaCamera();
  for (int trial = 0; trial < 2; ++trial) {
    const auto prims = model.primitives(test::randomPose(model, rng, 450.0));
    const std::vector<float> got = depthOf(renderer(), cam, prims);
    const std::vector<float> ref = depthOf(cpu(), cam, prims);
    std::int64_t covered = 0, disagree = 0;
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y * cam.width + x);
        if ((got[i] > 0.0F) != (ref[i] > 0.0F)) ++disagree;
        if (got[i] == 0.0F || ref[i] == 0.0F) continue;
        ++covered;
        if (covered % 7 != 0) continue;  // the analytic check is slow; sample the pixels
        double truth = std::numeric_limits<double>::quiet_NaN();
        for (const auto& p : prims) {
          const double z = analyticDepth(p, cam, x, y);
          if (!std::isnan(z) && (std::isnan(truth) || z < truth)) truth = z;
        }
        ASSERT_FALSE(std::isnan(truth)) << x << "," << y;
        ASSERT_NEAR(got[i], truth, kDepthTolerance) << renderer().info() << " " << x << "," << y;
      }
    }
    EXPECT_GT(covered, 2000);
    EXPECT_LE(static_cast<double>(disagree),
              (1.0 - kCoverageAgreement) * static_cast<double>(covered));
  }
}

// Σ-sums of every hypothesis against the CPU backend: within 1 % (at least one pixel or mm).
void expectSumsNear(const std::vector<HypothesisSums>& got, const std::vector<HypothesisSums>& ref,
                    const std::string& what) {
  ASSERT_EQ(got.size(), ref.size());
  for (std::size_t h = 0; h < got.size(); ++h) {
    const auto near = [](double a, double b) {
      return std::fabs(a - b) <= std::max(kSumTolerance * std::fabs(b), 1.0);
    };
    EXPECT_TRUE(near(got[h].depth_difference, ref[h].depth_difference))
        << what << " hypothesis " << h << ": " << got[h].depth_difference << " vs "
        << ref[h].depth_difference;
    EXPECT_TRUE(near(static_cast<double>(got[h].skin_and_match),
                     static_cast<double>(ref[h].skin_and_match)))
        << what << " hypothesis " << h << ": " << got[h].skin_and_match << " vs "
        << ref[h].skin_and_match;
    EXPECT_TRUE(
        near(static_cast<double>(got[h].skin_or_match), static_cast<double>(ref[h].skin_or_match)))
        << what << " hypothesis " << h << ": " << got[h].skin_or_match << " vs "
        << ref[h].skin_or_match;
  }
}

std::vector<HypothesisSums> scoreWith(Renderer& r, const ObservationTile& tile,
                                      const std::vector<PrimitiveInstance>& prims,
                                      std::size_t count) {
  r.setObservation(tile, {});
  std::vector<HypothesisSums> sums(count);
  r.score(prims.data(), HandModel::kNumPrimitives, count, sums.data());
  return sums;
}

std::vector<PrimitiveInstance> posed(const HandModel& model, const std::vector<HandPose>& poses) {
  std::vector<PrimitiveInstance> prims(poses.size() * HandModel::kNumPrimitives);
  model.computePrimitives(poses.data(), poses.size(), prims.data());
  return prims;
}

TEST_P(Conformance, TileCoverageAndSumsAgreeWithTheCpuBackend) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  std::mt19937 rng(2024);
  const int frames = slow() ? 2 : 6, hypotheses = slow() ? 4 : 12;
  std::int64_t pixels = 0, disagree = 0;
  for (int frame = 0; frame < frames; ++frame) {
    const HandPose gt = test::randomPose(model, rng, 450.0 + 100.0 * frame);
    for (int size : {32, 64, 128}) {
      ObservationTile tile = test::renderedTile(cpu(), model, gt, cam, size);
      // Holes in the depth and flipped skin labels so every branch of the compare runs.
      for (std::size_t i = 0; i < tile.depth.size(); i += 7) tile.depth[i] = 0.0F;
      for (std::size_t i = 3; i < tile.skin.size(); i += 11) tile.skin[i] ^= 1;
      std::vector<HandPose> hyps;
      for (int h = 0; h < hypotheses; ++h) {
        hyps.push_back(test::perturb(model, gt, rng, 15.0, 0.1, 0.3));
      }
      const auto prims = posed(model, hyps);
      expectSumsNear(scoreWith(renderer(), tile, prims, hyps.size()),
                     scoreWith(cpu(), tile, prims, hyps.size()),
                     renderer().name() + " tile " + std::to_string(size));
      // Coverage of the first hypothesis' tile render.
      const std::vector<PrimitiveInstance> first(prims.begin(),
                                                 prims.begin() + HandModel::kNumPrimitives);
      const auto got = depthOf(renderer(), tile.camera, first);
      const auto ref = depthOf(cpu(), tile.camera, first);
      for (std::size_t i = 0; i < got.size(); ++i) disagree += (got[i] > 0) != (ref[i] > 0);
      pixels += static_cast<std::int64_t>(got.size());
    }
  }
  EXPECT_GE(1.0 - static_cast<double>(disagree) / static_cast<double>(pixels), kCoverageAgreement)
      << disagree << " of " << pixels << " pixels";
}

// E = D of Eq. 2 from the sums (λ = 20, ε = 1e-6), for ranking.
double energy(const HypothesisSums& s) {
  const auto both = static_cast<double>(s.skin_and_match);
  const auto either = static_cast<double>(s.skin_or_match);
  return s.depth_difference / (either + 1e-6) + 20.0 * (1.0 - 2.0 * both / (both + either + 1e-6));
}

TEST_P(Conformance, HypothesesRankAsOnTheCpuBackend) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  std::mt19937 rng(5);
  for (int frame = 0; frame < 3; ++frame) {
    const HandPose gt = test::randomPose(model, rng);
    const ObservationTile tile = test::renderedTile(cpu(), model, gt, cam, 64);
    std::vector<HandPose> hyps{gt};
    for (double sigma : {2.0, 5.0, 10.0, 20.0, 40.0}) {
      hyps.push_back(test::perturb(model, gt, rng, sigma, 0.01 * sigma, 0.02 * sigma));
    }
    const auto prims = posed(model, hyps);
    const auto got = scoreWith(renderer(), tile, prims, hyps.size());
    const auto ref = scoreWith(cpu(), tile, prims, hyps.size());
    for (std::size_t a = 0; a < hyps.size(); ++a) {
      for (std::size_t b = 0; b < hyps.size(); ++b) {
        const double ea = energy(ref[a]), eb = energy(ref[b]);
        if (ea < eb - 0.05 * std::max(std::fabs(ea), std::fabs(eb)) - 0.1) {
          EXPECT_LT(energy(got[a]), energy(got[b]))
              << renderer().name() << " frame " << frame << ": " << a << " vs " << b;
        }
      }
    }
  }
}

TEST_P(Conformance, BatchesLargerThanOnePassMatchSingleHypotheses) {
  // The GL backend with 8 hypotheses per pass: 21 hypotheses take 3 passes, the last partial.
  const auto r = make(GetParam().options, 8);
  const HandModel model;
  std::mt19937 rng(9);
  const HandPose gt = test::randomPose(model, rng);
  const ObservationTile tile = test::renderedTile(cpu(), model, gt, test::vgaCamera(), 32);
  std::vector<HandPose> hyps;
  for (int h = 0; h < (slow() ? 9 : 21); ++h) {
    hyps.push_back(test::perturb(model, gt, rng, 10.0, 0.1, 0.2));
  }
  const auto prims = posed(model, hyps);
  const auto batch = scoreWith(*r, tile, prims, hyps.size());
  for (std::size_t h = 0; h < hyps.size(); ++h) {
    HypothesisSums one;
    r->score(prims.data() + h * HandModel::kNumPrimitives, HandModel::kNumPrimitives, 1, &one);
    EXPECT_EQ(one.depth_difference, batch[h].depth_difference) << h;
    EXPECT_EQ(one.skin_and_match, batch[h].skin_and_match) << h;
    EXPECT_EQ(one.skin_or_match, batch[h].skin_or_match) << h;
  }
  expectSumsNear(batch, scoreWith(cpu(), tile, prims, hyps.size()), "multi-pass batch");
}

// Appends `pose` shifted by each of `shifts`, then `pose` moved to straddle the camera plane
// (centred 20 mm in front of the camera).
void appendMovedHands(std::vector<HandPose>& poses, const HandPose& pose,
                      std::initializer_list<Vector3d> shifts) {
  for (const Vector3d& shift : shifts) {
    HandPose p = pose;
    p.setPosition(pose.position() + shift);
    poses.push_back(p);
  }
  HandPose straddling = pose;
  straddling.setPosition(Vector3d(0, 0, 20));
  poses.push_back(straddling);
}

TEST_P(Conformance, EmptyBatchesAndHypothesesPartlyOutsideTheTile) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  Renderer& r = renderer();
  std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height), 7.0F);
  r.renderDepth(cam, nullptr, 0, depth.data());
  for (float d : depth) ASSERT_EQ(d, 0.0F);

  const HandPose gt = model.defaultPose();
  const ObservationTile tile = test::renderedTile(cpu(), model, gt, cam, 64);
  r.setObservation(tile, {});
  r.score(nullptr, HandModel::kNumPrimitives, 0, nullptr);  // empty batch: nothing to do

  // Shifted across the tile's edges, beside the view, behind and straddling the camera plane.
  std::vector<HandPose> poses;
  appendMovedHands(poses, gt,
                   {Vector3d(60, 0, 0), Vector3d(-70, 20, 0), Vector3d(0, 80, 0),
                    Vector3d(-50, -60, 0), Vector3d(3000, 0, 0), Vector3d(0, 0, -1000)});
  const auto prims = posed(model, poses);
  const auto got = scoreWith(r, tile, prims, poses.size());
  expectSumsNear(got, scoreWith(cpu(), tile, prims, poses.size()), r.name() + " outside");
  std::int64_t skin = 0;
  double base = 0.0;  // Σ min(o_d, d_M): the depth sum of an empty render
  for (std::size_t i = 0; i < tile.skin.size(); ++i) {
    skin += tile.skin[i];
    base += static_cast<double>(std::min(tile.depth[i], CompareThresholds{}.d_M));
  }
  for (std::size_t i : {4U, 5U}) {  // nothing of the hand in the tile
    EXPECT_EQ(got[i].skin_and_match, 0);
    EXPECT_EQ(got[i].skin_or_match, skin);
    EXPECT_NEAR(got[i].depth_difference, base, 1e-6 * base);
  }
}

// A 32×32 tile of a seeded random pose and `count` hypotheses around it, posed.
struct SmallBatch {
  ObservationTile tile;
  std::vector<PrimitiveInstance> prims;
  std::size_t count = 0;
};
SmallBatch smallBatch(unsigned seed, int count) {
  const HandModel model;
  std::mt19937 rng(seed);
  const HandPose gt = test::randomPose(model, rng);
  SmallBatch b;
  b.tile = test::renderedTile(cpu(), model, gt, test::vgaCamera(), 32);
  std::vector<HandPose> hyps;
  for (int h = 0; h < count; ++h) hyps.push_back(test::perturb(model, gt, rng, 10.0, 0.1, 0.2));
  b.prims = posed(model, hyps);
  b.count = hyps.size();
  return b;
}

TEST_P(Conformance, RenderersMayMoveBetweenThreadsAndCoexist) {
  const SmallBatch batch = smallBatch(3, 4);
  const ObservationTile& tile = batch.tile;
  const auto& prims = batch.prims;
  const std::size_t n = batch.count;
  const auto expected = scoreWith(renderer(), tile, prims, n);
  // A second renderer of the same backend, created and used on another thread, then the first
  // one used there too.
  std::vector<HypothesisSums> other, moved;
  std::thread worker([&] {
    const auto second = make(GetParam().options);
    other = scoreWith(*second, tile, prims, n);
    moved = scoreWith(renderer(), tile, prims, n);
  });
  worker.join();
  for (std::size_t h = 0; h < n; ++h) {
    EXPECT_EQ(other[h].depth_difference, expected[h].depth_difference);
    EXPECT_EQ(other[h].skin_or_match, expected[h].skin_or_match);
    EXPECT_EQ(moved[h].depth_difference, expected[h].depth_difference);
    EXPECT_EQ(moved[h].skin_and_match, expected[h].skin_and_match);
  }
}

// Renderer::bindThread(): results are the same with a binding, bindings nest, a bound GL
// renderer refuses another thread with a clear error, and once released it moves again.
TEST_P(Conformance, ThreadBindingsKeepResultsNestAndOwnTheRenderer) {
  const SmallBatch batch = smallBatch(5, 3);
  const ObservationTile& tile = batch.tile;
  const auto& prims = batch.prims;
  const std::size_t n = batch.count;
  Renderer& r = renderer();
  const auto unbound = scoreWith(r, tile, prims, n);
  std::vector<HypothesisSums> bound, nested, moved;
  {
    RendererBinding outer = r.bindThread();
    EXPECT_EQ(outer.active(), gl()) << r.info();
    bound = scoreWith(r, tile, prims, n);
    {
      const RendererBinding inner = r.bindThread();
      nested = scoreWith(r, tile, prims, n);
    }
    {
      // Moving a binding keeps it bound; the moved-from one holds nothing.
      RendererBinding first = r.bindThread();
      const bool held = first.active();
      const RendererBinding second(std::move(first));
      EXPECT_FALSE(first.active());  // NOLINT(bugprone-use-after-move): defined as empty
      EXPECT_EQ(second.active(), held);
      static_assert(!std::is_move_assignable_v<RendererBinding>,
                    "assigning over a held binding would release out of order");
    }
    bool threw = false;
    std::string error;
    std::thread other([&] {
      try {
        static_cast<void>(scoreWith(r, tile, prims, n));
      } catch (const RuntimeError& e) {
        threw = true;
        error = e.what();
      }
    });
    other.join();
    if (outer.active()) {
      EXPECT_TRUE(threw) << "a GL renderer bound to this thread was used from another one";
      EXPECT_NE(error.find("another thread"), std::string::npos) << error;
    } else {
      EXPECT_FALSE(threw) << error;
    }
    outer.reset();
    EXPECT_FALSE(outer.active());
  }
  std::thread worker([&] { moved = scoreWith(r, tile, prims, n); });
  worker.join();
  ASSERT_EQ(moved.size(), n);
  for (std::size_t h = 0; h < n; ++h) {
    for (const auto* got : {&bound, &nested, &moved}) {
      EXPECT_EQ((*got)[h].depth_difference, unbound[h].depth_difference) << r.info();
      EXPECT_EQ((*got)[h].skin_and_match, unbound[h].skin_and_match) << r.info();
      EXPECT_EQ((*got)[h].skin_or_match, unbound[h].skin_or_match) << r.info();
    }
  }
}

// An InstanceSource over a vector of instances (HandModel layout).
class VectorSource final : public InstanceSource {
 public:
  explicit VectorSource(const std::vector<PrimitiveInstance>& prims) : prims_(prims) {}
  void produce(std::size_t h, PrimitiveInstance* out) const override {
    std::copy_n(prims_.begin() + static_cast<std::ptrdiff_t>(h * HandModel::kNumPrimitives),
                HandModel::kNumPrimitives, out);
  }

 private:
  const std::vector<PrimitiveInstance>& prims_;
};

// The message of the InvalidArgument `call` throws ("" if it throws none, which fails).
template <typename Call>
std::string invalidArgument(Call&& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InvalidArgument";
  return "";
}

// The Renderer base checks the arguments once for every backend: the same errors, in the same
// order, through both score() overloads.
TEST_P(Conformance, InvalidInputsThrowClearErrors) {
  const auto r = make(GetParam().options);
  const HandModel model;
  auto prims = model.primitives(model.defaultPose());
  const VectorSource source(prims);
  HypothesisSums sums;
  // No observation yet: an error even for an empty batch.
  for (std::size_t count : {0U, 1U}) {
    EXPECT_NE(invalidArgument([&] {
                r->score(prims.data(), prims.size(), count, &sums);
              }).find("setObservation"),
              std::string::npos);
    EXPECT_NE(invalidArgument([&] {
                r->score(source, prims.size(), count, &sums);
              }).find("setObservation"),
              std::string::npos);
  }
  const ObservationTile tile =
      test::renderedTile(cpu(), model, model.defaultPose(), test::vgaCamera(), 32);
  ObservationTile bad = tile;
  bad.depth.pop_back();
  EXPECT_THROW(r->setObservation(bad, {}), InvalidArgument);
  EXPECT_NE(invalidArgument([&] {
              r->setObservation(tile, {0.0F, 40.0F});
            }).find("d_m"),
            std::string::npos);
  EXPECT_THROW(r->setObservation(tile, {10.0F, std::numeric_limits<float>::quiet_NaN()}),
               InvalidArgument);
  EXPECT_THROW(r->setObservation(tile, {10.0F, std::numeric_limits<float>::infinity()}),
               InvalidArgument);
  // A rejected observation is not one: score() still asks for setObservation().
  EXPECT_NE(invalidArgument([&] {
              r->score(prims.data(), prims.size(), 1, &sums);
            }).find("setObservation"),
            std::string::npos);
  r->setObservation(tile, {});
  // An empty batch is a no-op once an observation is set, whatever the pointers.
  r->score(nullptr, HandModel::kNumPrimitives, 0, nullptr);
  r->score(nullptr, 0, 0, nullptr);
  r->score(source, HandModel::kNumPrimitives, 0, nullptr);
  // Null pointers and an empty hypothesis, each named.
  EXPECT_NE(invalidArgument([&] {
              r->score(prims.data(), prims.size(), 1, nullptr);
            }).find("out is null"),
            std::string::npos);
  EXPECT_NE(
      invalidArgument([&] { r->score(source, prims.size(), 1, nullptr); }).find("out is null"),
      std::string::npos);
  EXPECT_NE(invalidArgument([&] {
              r->score(nullptr, prims.size(), 1, &sums);
            }).find("primitives is null"),
            std::string::npos);
  EXPECT_NE(invalidArgument([&] {
              r->score(prims.data(), 0, 1, &sums);
            }).find("primitives_per_hypothesis"),
            std::string::npos);
  EXPECT_NE(
      invalidArgument([&] { r->score(source, 0, 1, &sums); }).find("primitives_per_hypothesis"),
      std::string::npos);
  // Invalid instances, named by index, from the array and from a source.
  prims[5].dims[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(
      invalidArgument([&] { r->score(prims.data(), prims.size(), 1, &sums); }).find("instance 5"),
      std::string::npos);
  prims = model.primitives(model.defaultPose());
  prims[3].translation[2] = std::numeric_limits<float>::infinity();
  EXPECT_NE(
      invalidArgument([&] { r->score(prims.data(), prims.size(), 1, &sums); }).find("instance 3"),
      std::string::npos);
  EXPECT_NE(invalidArgument([&] { r->score(source, prims.size(), 1, &sums); }).find("instance 3"),
            std::string::npos);
  // The renderer still works after the errors, and both overloads agree.
  prims = model.primitives(model.defaultPose());
  HypothesisSums from_array, from_source;
  r->score(prims.data(), prims.size(), 1, &from_array);
  r->score(source, prims.size(), 1, &from_source);
  EXPECT_EQ(from_array.depth_difference, from_source.depth_difference);
  EXPECT_EQ(from_array.skin_and_match, from_source.skin_and_match);
  EXPECT_GT(from_array.skin_and_match, 100);
  // renderDepth: camera, buffers and instances.
  CameraIntrinsics cam = test::vgaCamera();
  std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height));
  EXPECT_THROW(r->renderDepth(cam, nullptr, 1, depth.data()), InvalidArgument);
  EXPECT_THROW(r->renderDepth(cam, prims.data(), prims.size(), nullptr), InvalidArgument);
  cam.fx = 0;
  EXPECT_THROW(r->renderDepth(cam, prims.data(), prims.size(), depth.data()), InvalidArgument);
  cam = test::vgaCamera();
  prims[2].type = static_cast<PrimitiveType>(7);
  EXPECT_NE(invalidArgument([&] {
              r->renderDepth(cam, prims.data(), prims.size(), depth.data());
            }).find("instance 2"),
            std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::ValuesIn(test::rendererConfigs()),
                         [](const ::testing::TestParamInfo<RendererConfig>& p) {
                           return p.param.label;
                         });

// Tracker::track() holds one binding per frame and releases it on return: the next frame may
// come from another thread, also with the GL backend.
TEST(ConformanceTracker, FramesLeaveTheRendererFreeForAnotherThread) {
  if (!glBuilt()) GTEST_SKIP() << "no GL backend";
  const HandModel model;
  TrackerOptions o;
  o.renderer.backend = RendererBackend::kGl;
  o.tile_size = 32;
  o.particles = 8;
  o.generations = 3;
  o.auto_initialize = false;
  Tracker tracker(model, o);
  std::mt19937 rng(9);
  const HandPose gt = test::randomPose(model, rng);
  tracker.reset(gt);
  const Observation obs = test::renderedObservation(cpu(), model, gt, test::vgaCamera());
  const TrackResult first = tracker.track(obs);
  TrackResult second;
  std::string error;
  std::thread worker([&] {
    try {
      second = tracker.track(obs);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  worker.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(first.state, TrackerState::kTracking);
  EXPECT_EQ(second.state, TrackerState::kTracking);
  EXPECT_EQ(second.frame, 1);
}

// gl_geometry = "meshes" (the paper's instanced unit meshes, kept for measurement): the polygons
// are inscribed in the convex primitives, so they lie inside the true surfaces: every covered
// pixel is covered by the exact solid too and lies at or behind its depth, by at most the
// tessellation's sagitta where the surface faces the camera; hypotheses rank as on the CPU.
TEST(ConformanceGlMeshes, InscribedPolygonsLieInsideTheSurfacesAndRankAsTheCpu) {
  if (!glBuilt()) GTEST_SKIP() << "no GL backend";
  RendererOptions o;
  o.backend = RendererBackend::kGl;
  o.gl_geometry = GlGeometry::kMeshes;
  o.gl_mesh_segments = 32;
  const auto r = createRenderer(o);
  EXPECT_NE(r->info().find("instanced meshes (32 segments)"), std::string::npos) << r->info();
  const CameraIntrinsics cam = smallCamera();
  const Eigen::Matrix3d tilt = someRotation(0.4, 0.7, 0.2);
  const std::vector<std::vector<PrimitiveInstance>> scenes = {
      {makeInstance(PrimitiveType::kEllipsoid, someRotation(0.3, 0.9, -0.4), Vector3d(-15, 10, 520),
                    40, 15, 25, 0)},
      {makeInstance(PrimitiveType::kCylinder, tilt, Vector3d(5, 3, 450), 18, 12, 60, 0.6F)},
      {makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(), Vector3d(0, 0, 600), 60,
                    60, 60, 0),
       makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(), Vector3d(10, 5, 450),
                    20, 20, 20, 0)}};
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const std::vector<float> depth = depthOf(*r, cam, scenes[k]);
    int covered = 0, outside = 0, in_front = 0, missed = 0, truth_covered = 0;
    std::vector<double> errors;
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        double truth = std::numeric_limits<double>::quiet_NaN();
        for (const auto& p : scenes[k]) {
          const double z = analyticDepth(p, cam, x, y);
          if (!std::isnan(z) && (std::isnan(truth) || z < truth)) truth = z;
        }
        const float got = depth[static_cast<std::size_t>(y * cam.width + x)];
        truth_covered += std::isnan(truth) ? 0 : 1;
        if (got == 0.0F) {
          missed += std::isnan(truth) ? 0 : 1;
          continue;
        }
        ++covered;
        if (std::isnan(truth)) {
          ++outside;
          continue;
        }
        if (static_cast<double>(got) < truth - 0.01) ++in_front;
        errors.push_back(static_cast<double>(got) - truth);
      }
    }
    ASSERT_GT(covered, 200) << "scene " << k;
    // Rasterization snaps vertices to 1/256 pixel: a silhouette pixel may flip.
    EXPECT_LE(outside, 2) << "scene " << k << ": mesh pixels outside the exact silhouette";
    EXPECT_LE(in_front, 2) << "scene " << k << ": mesh pixels in front of the exact surface";
    EXPECT_LE(missed, truth_covered / 20) << "scene " << k << ": a sliver along the silhouette";
    std::sort(errors.begin(), errors.end());
    // A facet of the UV sphere spans π/16 in both angles: its centre lies r·(1 − cos²(π/32))
    // inside, ~1 % of the largest semi-axis r (0.58 mm at 60 mm); the median must be below.
    float largest = 0.0F;  // of the radii (a cylinder's dims[2] is its length)
    for (const auto& p : scenes[k]) {
      largest = std::max(
          {largest, p.dims[0], p.dims[1], p.type == PrimitiveType::kEllipsoid ? p.dims[2] : 0.0F});
    }
    const double sagitta =
        static_cast<double>(largest) * (1.0 - std::pow(std::cos(3.14159265358979 / 32), 2));
    EXPECT_LT(errors[errors.size() / 2], sagitta) << "scene " << k << ": median depth error";
  }

  const HandModel model;
  std::mt19937 rng(5);
  const HandPose gt = test::randomPose(model, rng);
  const ObservationTile tile = test::renderedTile(cpu(), model, gt, test::vgaCamera(), 64);
  std::vector<HandPose> hyps{gt};
  for (double sigma : {5.0, 20.0, 40.0}) {
    hyps.push_back(test::perturb(model, gt, rng, sigma, 0.01 * sigma, 0.02 * sigma));
  }
  const auto prims = posed(model, hyps);
  const auto got = scoreWith(*r, tile, prims, hyps.size());
  const auto ref = scoreWith(cpu(), tile, prims, hyps.size());
  for (std::size_t a = 0; a < hyps.size(); ++a) {
    for (std::size_t b = 0; b < hyps.size(); ++b) {
      const double ea = energy(ref[a]), eb = energy(ref[b]);
      if (ea < eb - 0.2 * std::max(std::fabs(ea), std::fabs(eb)) - 0.1) {
        EXPECT_LT(energy(got[a]), energy(got[b])) << a << " vs " << b;
      }
    }
  }

  // Several passes (8 hypotheses each) agree with one hypothesis at a time; hands beside the tile,
  // behind the camera and straddling its plane are clipped, not drawn elsewhere.
  o.gl_hypotheses_per_pass = 8;
  const auto small = createRenderer(o);
  std::vector<HandPose> batch;
  for (int h = 0; h < 17; ++h) batch.push_back(test::perturb(model, gt, rng, 10.0, 0.1, 0.2));
  appendMovedHands(batch, gt, {Vector3d(3000, 0, 0), Vector3d(0, 0, -1000)});
  const auto batch_prims = posed(model, batch);
  const auto sums = scoreWith(*small, tile, batch_prims, batch.size());
  std::int64_t skin = 0;
  for (auto v : tile.skin) skin += v;
  for (std::size_t h = 0; h < batch.size(); ++h) {
    const std::vector<PrimitiveInstance> one(
        batch_prims.begin() + static_cast<std::ptrdiff_t>(h * HandModel::kNumPrimitives),
        batch_prims.begin() + static_cast<std::ptrdiff_t>((h + 1) * HandModel::kNumPrimitives));
    // Not bit for bit: a vertex's window position depends on its tile's place in the grid,
    // which differs between the two renderers' grids, and so does its float rounding.
    const HypothesisSums alone = scoreWith(*r, tile, one, 1).front();
    EXPECT_NEAR(alone.depth_difference, sums[h].depth_difference,
                1e-5 * alone.depth_difference + 1e-3)
        << h;
    EXPECT_NEAR(static_cast<double>(alone.skin_and_match),
                static_cast<double>(sums[h].skin_and_match), 2.0)
        << h;
    EXPECT_NEAR(static_cast<double>(alone.skin_or_match),
                static_cast<double>(sums[h].skin_or_match), 2.0)
        << h;
    EXPECT_TRUE(std::isfinite(sums[h].depth_difference)) << h;
  }
  for (std::size_t h : {17U, 18U}) {  // nothing of the hand in the tile
    EXPECT_EQ(sums[h].skin_and_match, 0) << h;
    EXPECT_EQ(sums[h].skin_or_match, skin) << h;
  }
}

// Sets an environment variable for the scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    if (old != nullptr) old_ = old;
    had_ = old != nullptr;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(ConformanceFactory, WithoutEglGlFailsClearlyAndAutoFallsBackToCpu) {
  const ScopedEnv no_egl("HANDTRACK_DISABLE_EGL", "1");
  try {
    make(RendererBackend::kGl);
    FAIL() << "the gl backend was created with HANDTRACK_DISABLE_EGL=1";
  } catch (const RuntimeError& e) {
    const std::string what = e.what();
    // A build without the GL backend says so instead.
    EXPECT_NE(what.find(glBuilt() ? "HANDTRACK_DISABLE_EGL" : "HANDTRACK_WITH_GL"),
              std::string::npos)
        << what;
  }
  const auto r = make(RendererBackend::kAuto);
  EXPECT_EQ(r->name(), "cpu");
  EXPECT_NE(r->info().find("auto: cpu backend because"), std::string::npos) << r->info();
  const HandModel model;
  const ObservationTile tile =
      test::renderedTile(*r, model, model.defaultPose(), test::vgaCamera(), 32);
  const auto prims = model.primitives(model.defaultPose());
  const auto sums = scoreWith(*r, tile, prims, 1);
  EXPECT_GT(sums[0].skin_and_match, 100);  // the ground truth explains its own tile
  EXPECT_EQ(sums[0].skin_and_match, sums[0].skin_or_match);
}

// "auto" resolves to a concrete backend at creation; info() ends with the choice and its reason.
TEST(ConformanceFactory, AutoSaysWhatItChoseAndWhy) {
  const std::string no_gl_reason =
      glBuilt() ? "EGL is disabled by the environment (HANDTRACK_DISABLE_EGL is set)"
                : "this build has no GL backend (HANDTRACK_WITH_GL=OFF)";
  {
    const ScopedEnv no_egl("HANDTRACK_DISABLE_EGL", "1");
    const auto r = make(RendererBackend::kAuto);
    EXPECT_EQ(r->backend(), RendererBackend::kCpu);
    EXPECT_EQ(r->name(), "cpu");
    const std::string info = r->info();
    EXPECT_EQ(info.find("cpu: "), 0U) << info;
    const std::string suffix = " [auto: cpu backend because " + no_gl_reason + "]";
    ASSERT_GE(info.size(), suffix.size()) << info;
    EXPECT_EQ(info.substr(info.size() - suffix.size()), suffix) << info;
    EXPECT_FALSE(r->bindThread().active());
  }
  // A backend named explicitly says nothing about auto.
  EXPECT_EQ(make(RendererBackend::kCpu)->info().find("[auto"), std::string::npos);
  const auto r = make(RendererBackend::kAuto);
  EXPECT_NE(r->backend(), RendererBackend::kAuto);
  EXPECT_NE(r->info().find("[auto: " + r->name() + " backend because "), std::string::npos)
      << r->info();
  // A GL renderer chosen by auto binds its context as one created by name does.
  EXPECT_EQ(r->bindThread().active(), r->backend() == RendererBackend::kGl) << r->info();
  bool gl_runs = false;
  for (const RendererConfig& c : test::rendererConfigs()) {
    gl_runs = gl_runs || c.is(RendererBackend::kGl);
  }
  if (!gl_runs) {
    // No GL here (not built, or EGL unavailable): the CPU backend, saying why.
    EXPECT_EQ(r->backend(), RendererBackend::kCpu) << r->info();
    return;
  }
  const auto gl = make(RendererBackend::kGl);
  EXPECT_NE(gl->info().find("OpenGL"), std::string::npos) << gl->info();
  if (gl->info().find("software rasterizer") != std::string::npos) {
    // A software rasterizer only (llvmpipe): auto must not pick it, and says so.
    EXPECT_EQ(r->backend(), RendererBackend::kCpu) << r->info();
    const std::string info = r->info();
    EXPECT_TRUE(info.find("because no hardware GPU: EGL lists only") != std::string::npos ||
                info.find("because the GL renderer is a software rasterizer") != std::string::npos)
        << info;
  } else {
    EXPECT_EQ(r->backend(), RendererBackend::kGl) << r->info();
    EXPECT_NE(r->info().find("hardware GPU"), std::string::npos) << r->info();
    EXPECT_NE(r->info().find("is a hardware device]"), std::string::npos) << r->info();
  }
}

}  // namespace
}  // namespace handtrack
