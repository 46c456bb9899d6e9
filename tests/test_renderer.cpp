#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/renderer.hpp>

#include "analytic.hpp"
#include "test_support.hpp"

namespace handtrack {
namespace {

using Eigen::Vector3d;
using test::analyticDepth;
using test::makeInstance;
using test::smallCamera;
using test::someRotation;

std::vector<std::string> isas() {
  std::vector<std::string> out;
  for (const char* isa : {"avx512", "avx2", "sse2", "portable"}) {
    RendererOptions o;
    o.backend = "cpu";
    o.cpu_isa = isa;
    try {
      (void)createRenderer(o);
      out.emplace_back(isa);
    } catch (const RuntimeError&) {
      // not on this CPU
    }
  }
  return out;
}

std::unique_ptr<Renderer> cpuRenderer(const std::string& isa = "auto", int threads = 0) {
  RendererOptions o;
  o.backend = "cpu";
  o.cpu_isa = isa;
  o.threads = threads;
  return createRenderer(o);
}

std::unique_ptr<Renderer> referenceRenderer() {
  RendererOptions o;
  o.backend = "reference";
  return createRenderer(o);
}

// Checks rendered depth against the double-precision analytic depth at every pixel: covered
// pixels agree within 1e-3 mm; coverage differs only where the ray grazes the silhouette.
void expectAnalytic(Renderer& r, const std::vector<PrimitiveInstance>& prims,
                    int* covered_out = nullptr) {
  const CameraIntrinsics cam = smallCamera();
  std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height));
  r.renderDepth(cam, prims.data(), prims.size(), depth.data());
  int covered = 0, grazing = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      double truth = std::numeric_limits<double>::quiet_NaN();
      for (const auto& p : prims) {
        const double z = analyticDepth(p, cam, x, y);
        if (!std::isnan(z) && (std::isnan(truth) || z < truth)) truth = z;
      }
      const float got = depth[static_cast<std::size_t>(y * cam.width + x)];
      if (std::isnan(truth)) {
        if (got != 0.0F) ++grazing;
        continue;
      }
      if (got == 0.0F) {
        ++grazing;
        continue;
      }
      ++covered;
      int which = -1;
      for (std::size_t i = 0; i < prims.size(); ++i) {
        if (analyticDepth(prims[i], cam, x, y) == truth) which = static_cast<int>(i);
      }
      ASSERT_NEAR(got, truth, 1e-3)
          << r.name() << " pixel " << x << "," << y << " primitive " << which;
    }
  }
  EXPECT_LE(grazing, 2) << r.name();
  EXPECT_GT(covered, 100) << r.name();
  if (covered_out != nullptr) *covered_out = covered;
}

std::vector<std::unique_ptr<Renderer>> allRenderers() {
  std::vector<std::unique_ptr<Renderer>> out;
  for (const auto& isa : isas()) out.push_back(cpuRenderer(isa));
  out.push_back(referenceRenderer());
  return out;
}

}  // namespace

TEST(Renderer, FactoryNamesBackendsAndRejectsBadOptions) {
  // "auto" is the CPU backend unless a hardware GPU is there (then GL, and info() says so).
  const auto chosen = createRenderer();
  if (chosen->name() == "cpu") {
    EXPECT_NE(chosen->info().find("thread"), std::string::npos);
  } else {
    EXPECT_EQ(chosen->name(), "gl");
  }
  RendererOptions o;
  o.backend = "vulkan";
  EXPECT_THROW(createRenderer(o), InvalidArgument);
  // Without EGL (simulated) "gl" is a clear RuntimeError.
  ::setenv("HANDTRACK_DISABLE_EGL", "1", 1);
  o.backend = "gl";
  try {
    createRenderer(o);
    ADD_FAILURE() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("gl"), std::string::npos);
  }
  ::unsetenv("HANDTRACK_DISABLE_EGL");
  o.backend = "cpu";
  o.threads = -1;
  EXPECT_THROW(createRenderer(o), InvalidArgument);
  o.threads = 0;
  o.cpu_isa = "neon";
  EXPECT_THROW(createRenderer(o), InvalidArgument);
  o.cpu_isa = "auto";
  // The GL options are checked whatever the backend, each error naming its option.
  for (auto bad : {+[](RendererOptions& x) { x.gl_geometry = "voxels"; },
                   +[](RendererOptions& x) { x.gl_mesh_segments = 3; },
                   +[](RendererOptions& x) { x.gl_mesh_segments = 257; },
                   +[](RendererOptions& x) { x.gl_hypotheses_per_pass = 0; }}) {
    RendererOptions b = o;
    bad(b);
    try {
      createRenderer(b);
      ADD_FAILURE() << "expected InvalidArgument";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("RendererOptions::gl_"), std::string::npos) << e.what();
    }
  }
  // The portable kernels run everywhere; every x86-64 CPU runs sse2.
  const std::vector<std::string> built = isas();
  ASSERT_FALSE(built.empty());
  EXPECT_EQ(built.back(), "portable");
#if defined(__x86_64__)
  ASSERT_GE(built.size(), 2U);
  EXPECT_EQ(built[built.size() - 2], "sse2");
#endif
}

TEST(Renderer, SphereDepthIsAnalytic) {
  const auto s = makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                              Vector3d(12, -7, 480), 25, 25, 25, 0);
  for (auto& r : allRenderers()) expectAnalytic(*r, {s});
}

TEST(Renderer, EllipsoidDepthIsAnalytic) {
  const auto e = makeInstance(PrimitiveType::kEllipsoid, someRotation(0.3, 0.9, -0.4),
                              Vector3d(-15, 10, 520), 40, 15, 25, 0);
  for (auto& r : allRenderers()) expectAnalytic(*r, {e});
}

TEST(Renderer, CylinderAndConeDepthsAreAnalytic) {
  // Side view, oblique view, and looking down the axis (cap visible).
  for (const auto& rot : {someRotation(0.0, 1.5708, 0.0), someRotation(0.4, 0.7, 0.2),
                          someRotation(0.1, 0.15, 0.0)}) {
    for (float taper : {1.0F, 0.6F}) {
      const auto c =
          makeInstance(PrimitiveType::kCylinder, rot, Vector3d(5, 3, 450), 18, 12, 60, taper);
      for (auto& r : allRenderers()) expectAnalytic(*r, {c});
    }
  }
}

TEST(Renderer, CapIsSeenWhenLookingDownTheAxis) {
  // Axis pointing away from the camera: the near cap (z' = 0, radius 20) is a flat disc at
  // depth 400 mm.
  const auto c = makeInstance(PrimitiveType::kCylinder, Eigen::Matrix3d::Identity(),
                              Vector3d(0, 0, 400), 20, 20, 50, 0.5F);
  const CameraIntrinsics cam = smallCamera();
  for (auto& r : allRenderers()) {
    std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height));
    r->renderDepth(cam, &c, 1, depth.data());
    const int x = static_cast<int>(std::round(cam.cx)), y = static_cast<int>(std::round(cam.cy));
    EXPECT_NEAR(depth[static_cast<std::size_t>(y * cam.width + x)], 400.0F, 1e-3F) << r->name();
  }
}

TEST(Renderer, OcclusionPicksTheNearestSurface) {
  const auto far = makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                                Vector3d(0, 0, 600), 60, 60, 60, 0);
  const auto near = makeInstance(PrimitiveType::kEllipsoid, Eigen::Matrix3d::Identity(),
                                 Vector3d(10, 5, 450), 20, 20, 20, 0);
  for (auto& r : allRenderers()) {
    // Order must not matter.
    expectAnalytic(*r, {far, near});
    expectAnalytic(*r, {near, far});
  }
}

TEST(Renderer, HandDepthIsAnalyticForRandomPoses) {
  const HandModel model;
  std::mt19937 rng(11);
  auto cpu = cpuRenderer();
  for (int trial = 0; trial < 5; ++trial) {
    HandPose pose = test::randomPose(model, rng, 0.0);
    pose.setPosition(Eigen::Vector3d(0, 0, 700));
    expectAnalytic(*cpu, model.primitives(pose));
  }
}

TEST(Renderer, EmptyBatchesAndHypothesesOutsideTheView) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  auto r = cpuRenderer();
  std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height), 7.0F);
  r->renderDepth(cam, nullptr, 0, depth.data());
  for (float d : depth) ASSERT_EQ(d, 0.0F);

  const HandPose gt = model.defaultPose();
  const ObservationTile tile = test::renderedTile(*r, model, gt, cam, 64);
  r->setObservation(tile, {});
  r->score(nullptr, 37, 0, nullptr);  // empty batch: nothing to do

  // Hypotheses beside, behind and straddling the camera plane.
  std::vector<HandPose> poses(3, gt);
  poses[0].setPosition(Eigen::Vector3d(3000, 0, 500));
  poses[1].setPosition(Eigen::Vector3d(0, 0, -500));
  poses[2].setPosition(Eigen::Vector3d(0, 0, 20));
  std::vector<PrimitiveInstance> prims(poses.size() * 37);
  model.computePrimitives(poses.data(), poses.size(), prims.data());
  std::vector<HypothesisSums> sums(poses.size());
  r->score(prims.data(), 37, poses.size(), sums.data());
  std::int64_t skin = 0;
  double base = 0;
  for (std::size_t i = 0; i < tile.skin.size(); ++i) {
    skin += tile.skin[i];
    base += static_cast<double>(std::min(tile.depth[i], 40.0F));
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(sums[static_cast<std::size_t>(i)].skin_and_match, 0);
    EXPECT_EQ(sums[static_cast<std::size_t>(i)].skin_or_match, skin);
    EXPECT_NEAR(sums[static_cast<std::size_t>(i)].depth_difference, base, 1e-6 * base);
  }
  // Straddling the camera: no crash, finite sums, agreeing with the reference.
  auto ref = referenceRenderer();
  ref->setObservation(tile, {});
  std::vector<HypothesisSums> expect(poses.size());
  ref->score(prims.data(), 37, poses.size(), expect.data());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(sums[i].skin_and_match, expect[i].skin_and_match) << i;
    EXPECT_EQ(sums[i].skin_or_match, expect[i].skin_or_match) << i;
    EXPECT_NEAR(sums[i].depth_difference, expect[i].depth_difference,
                1e-4 * expect[i].depth_difference + 1e-3);
  }
}

TEST(Renderer, PrimitivesGrazingTheCameraPlaneAreNotCulled) {
  // An end disc 1e-6 mm in front of the camera plane projects to ~1e10 px; culling must stay
  // conservative (found in review: the stadium overflowed int and dropped the cylinder).
  CameraIntrinsics cam;
  cam.fx = cam.fy = 1228.8;
  cam.cx = cam.cy = 511.5;
  cam.width = cam.height = 1024;
  auto c = makeInstance(PrimitiveType::kCylinder, someRotation(0.0, 0.0, 1.5707963),
                        Vector3d(-15, 0, 10.000001), 10, 10, 30, 1.0F);
  c.flags = kPrimitiveCapsInside;
  auto ref = referenceRenderer();
  std::vector<float> expect(static_cast<std::size_t>(cam.width * cam.height));
  ref->renderDepth(cam, &c, 1, expect.data());
  std::int64_t expected = 0;
  for (float d : expect) expected += d > 0.0F ? 1 : 0;
  ASSERT_GT(expected, 1000);
  for (const auto& isa : isas()) {
    auto r = cpuRenderer(isa);
    std::vector<float> got(expect.size());
    r->renderDepth(cam, &c, 1, got.data());
    std::int64_t covered = 0;
    for (float d : got) covered += d > 0.0F ? 1 : 0;
    // Before the fix the CPU backend drew nothing here; every instruction set must now agree
    // with the reference exactly, even for surfaces within 1e-6 mm of the camera plane.
    EXPECT_EQ(covered, expected) << isa;
  }
}

TEST(Renderer, SumsEqualTheNaiveReference) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  std::mt19937 rng(2024);
  auto ref = referenceRenderer();
  std::vector<std::unique_ptr<Renderer>> cpus;
  for (const auto& isa : isas()) cpus.push_back(cpuRenderer(isa));
  int compared = 0;
  for (int frame = 0; frame < 6; ++frame) {
    const HandPose gt = test::randomPose(model, rng, 450.0 + 100.0 * frame);
    for (int size : {32, 64, 128}) {
      ObservationTile tile = test::renderedTile(*ref, model, gt, cam, size);
      // Holes in the depth and flipped skin labels so every branch of the compare runs.
      for (std::size_t i = 0; i < tile.depth.size(); i += 7) tile.depth[i] = 0.0F;
      for (std::size_t i = 3; i < tile.skin.size(); i += 11) tile.skin[i] ^= 1;
      std::vector<HandPose> hyps;
      for (int h = 0; h < 24; ++h) hyps.push_back(test::perturb(model, gt, rng, 15.0, 0.1, 0.3));
      std::vector<PrimitiveInstance> prims(hyps.size() * 37);
      model.computePrimitives(hyps.data(), hyps.size(), prims.data());
      std::vector<HypothesisSums> expect(hyps.size()), got(hyps.size());
      ref->setObservation(tile, {});
      ref->score(prims.data(), 37, hyps.size(), expect.data());
      for (auto& cpu : cpus) {
        cpu->setObservation(tile, {});
        cpu->score(prims.data(), 37, hyps.size(), got.data());
        for (std::size_t h = 0; h < hyps.size(); ++h) {
          ASSERT_EQ(got[h].skin_and_match, expect[h].skin_and_match)
              << cpu->info() << " size " << size;
          ASSERT_EQ(got[h].skin_or_match, expect[h].skin_or_match)
              << cpu->info() << " size " << size;
          ASSERT_NEAR(got[h].depth_difference, expect[h].depth_difference,
                      1e-5 * expect[h].depth_difference)
              << cpu->info();
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 400);
}

TEST(Renderer, ResultsDoNotDependOnTheThreadCount) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  std::mt19937 rng(77);
  const HandPose gt = test::randomPose(model, rng);
  std::vector<HandPose> hyps;
  for (int h = 0; h < 64; ++h) hyps.push_back(test::perturb(model, gt, rng, 10.0, 0.1, 0.2));
  std::vector<PrimitiveInstance> prims(hyps.size() * 37);
  model.computePrimitives(hyps.data(), hyps.size(), prims.data());
  auto one = cpuRenderer("auto", 1);
  const ObservationTile tile = test::renderedTile(*one, model, gt, cam, 64);
  std::vector<std::vector<HypothesisSums>> results;
  std::vector<std::vector<float>> depths;
  for (int threads : {1, 2, 4}) {
    auto r = cpuRenderer("auto", threads);
    r->setObservation(tile, {});
    std::vector<HypothesisSums> sums(hyps.size());
    r->score(prims.data(), 37, hyps.size(), sums.data());
    results.push_back(sums);
    std::vector<float> depth(static_cast<std::size_t>(cam.width * cam.height));
    r->renderDepth(cam, prims.data(), 37, depth.data());
    depths.push_back(depth);
  }
  for (std::size_t t = 1; t < results.size(); ++t) {
    for (std::size_t h = 0; h < hyps.size(); ++h) {
      EXPECT_EQ(results[t][h].depth_difference, results[0][h].depth_difference);  // bit-identical
      EXPECT_EQ(results[t][h].skin_and_match, results[0][h].skin_and_match);
      EXPECT_EQ(results[t][h].skin_or_match, results[0][h].skin_or_match);
    }
    EXPECT_EQ(depths[t], depths[0]);
  }
}

TEST(Renderer, InvalidInputsThrowClearErrors) {
  auto r = cpuRenderer();
  const HandModel model;
  auto prims = model.primitives(model.defaultPose());
  HypothesisSums sums;
  try {
    r->score(prims.data(), 37, 1, &sums);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("setObservation"), std::string::npos);
  }
  ObservationTile tile = test::renderedTile(*r, model, model.defaultPose(), test::vgaCamera(), 64);
  ObservationTile bad = tile;
  bad.depth.pop_back();
  EXPECT_THROW(r->setObservation(bad, {}), InvalidArgument);
  EXPECT_THROW(r->setObservation(tile, {0.0F, 40.0F}), InvalidArgument);
  EXPECT_THROW(r->setObservation(tile, {10.0F, std::numeric_limits<float>::quiet_NaN()}),
               InvalidArgument);
  r->setObservation(tile, {});
  prims[5].dims[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(r->score(prims.data(), 37, 1, &sums), InvalidArgument);
  prims = model.primitives(model.defaultPose());
  prims[3].translation[2] = std::numeric_limits<float>::infinity();
  try {
    r->score(prims.data(), 37, 1, &sums);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("instance 3"), std::string::npos) << e.what();
  }
  CameraIntrinsics cam = test::vgaCamera();
  cam.fx = 0;
  std::vector<float> depth(640 * 480);
  EXPECT_THROW(r->renderDepth(cam, prims.data(), 37, depth.data()), InvalidArgument);
}

}  // namespace handtrack
