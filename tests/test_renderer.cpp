// Renderer tests that are not conformance (tests/test_renderer_conformance.cpp runs the scenes
// over every backend and instruction set): the factory and options, the enums' names, and the
// CPU backend against the naive reference (exact sums, grazing primitives, thread counts), over
// each instruction set of tests/support/renderer_configs.hpp.
#include <gtest/gtest.h>

#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/renderer.hpp>

#include "support/analytic.hpp"
#include "support/renderer_configs.hpp"
#include "support/test_support.hpp"

namespace handtrack {
namespace {

using Eigen::Vector3d;
using test::makeInstance;
using test::someRotation;

std::unique_ptr<Renderer> cpuRenderer(int threads = 0) {
  RendererOptions o;
  o.backend = RendererBackend::kCpu;
  o.threads = threads;
  return createRenderer(o);
}

std::unique_ptr<Renderer> referenceRenderer() {
  RendererOptions o;
  o.backend = RendererBackend::kReference;
  return createRenderer(o);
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
  // The registry's backends, in its order.
  const std::vector<std::string> names = availableRenderers();
  ASSERT_GE(names.size(), 2U);
  EXPECT_EQ(names.front(), "cpu");
  EXPECT_EQ(names.back(), "reference");
  RendererOptions o;
  o.backend = static_cast<RendererBackend>(17);
  EXPECT_THROW(createRenderer(o), InvalidArgument);
  // Without EGL (simulated) "gl" is a clear RuntimeError.
  ::setenv("HANDTRACK_DISABLE_EGL", "1", 1);
  o.backend = RendererBackend::kGl;
  try {
    createRenderer(o);
    ADD_FAILURE() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("gl"), std::string::npos);
  }
  ::unsetenv("HANDTRACK_DISABLE_EGL");
  o.backend = RendererBackend::kCpu;
  EXPECT_EQ(createRenderer(o)->backend(), RendererBackend::kCpu);
  o.threads = -1;
  EXPECT_THROW(createRenderer(o), InvalidArgument);
  o.threads = 0;
  o.cpu_isa = static_cast<CpuIsa>(-1);
  EXPECT_THROW(createRenderer(o), InvalidArgument);
  o.cpu_isa = CpuIsa::kAuto;
  // The GL options are checked whatever the backend, each error naming its option.
  for (auto bad : {+[](RendererOptions& x) { x.gl_geometry = static_cast<GlGeometry>(2); },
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
  const std::vector<test::RendererConfig> cpus = test::cpuConfigs();
  ASSERT_FALSE(cpus.empty());
  EXPECT_EQ(cpus.back().options.cpu_isa, CpuIsa::kPortable);
#if defined(__x86_64__)
  ASSERT_GE(cpus.size(), 2U);
  EXPECT_EQ(cpus[cpus.size() - 2].options.cpu_isa, CpuIsa::kSse2);
#endif
}

// The names the CLIs and JSON outputs use, both ways; a bad name lists the valid ones.
TEST(Renderer, EnumNamesRoundTripAndBadNamesListTheValidOnes) {
  const std::vector<std::pair<RendererBackend, std::string>> backends = {
      {RendererBackend::kAuto, "auto"},
      {RendererBackend::kCpu, "cpu"},
      {RendererBackend::kGl, "gl"},
      {RendererBackend::kReference, "reference"}};
  for (const auto& [value, name] : backends) {
    EXPECT_EQ(toString(value), name);
    EXPECT_EQ(parseRendererBackend(name), value);
  }
  const std::vector<std::pair<CpuIsa, std::string>> isas = {{CpuIsa::kAuto, "auto"},
                                                            {CpuIsa::kAvx512, "avx512"},
                                                            {CpuIsa::kAvx2, "avx2"},
                                                            {CpuIsa::kSse2, "sse2"},
                                                            {CpuIsa::kPortable, "portable"}};
  for (const auto& [value, name] : isas) {
    EXPECT_EQ(toString(value), name);
    EXPECT_EQ(parseCpuIsa(name), value);
  }
  EXPECT_EQ(toString(GlGeometry::kImpostors), "impostors");
  EXPECT_EQ(toString(GlGeometry::kMeshes), "meshes");
  EXPECT_EQ(parseGlGeometry("meshes"), GlGeometry::kMeshes);
  const auto message = [](auto&& parse) -> std::string {
    try {
      parse();
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message([] { parseRendererBackend("vulkan"); }),
            "renderer backend must be auto, cpu, gl or reference, got 'vulkan'");
  EXPECT_EQ(message([] { parseCpuIsa("neon"); }),
            "cpu_isa must be auto, avx512, avx2, sse2 or portable, got 'neon'");
  EXPECT_EQ(message([] { parseGlGeometry("voxels"); }),
            "gl_geometry must be impostors or meshes, got 'voxels'");
  EXPECT_THROW(parseRendererBackend("CPU"), InvalidArgument);  // names are exact
  EXPECT_THROW(toString(static_cast<CpuIsa>(9)), InvalidArgument);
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
  for (const auto& config : test::cpuConfigs()) {
    auto r = createRenderer(config.options);
    std::vector<float> got(expect.size());
    r->renderDepth(cam, &c, 1, got.data());
    std::int64_t covered = 0;
    for (float d : got) covered += d > 0.0F ? 1 : 0;
    // Before the fix the CPU backend drew nothing here; every instruction set must now agree
    // with the reference exactly, even for surfaces within 1e-6 mm of the camera plane.
    EXPECT_EQ(covered, expected) << config.label;
  }
}

TEST(Renderer, SumsEqualTheNaiveReference) {
  const HandModel model;
  const CameraIntrinsics cam = test::vgaCamera();
  std::mt19937 rng(2024);
  auto ref = referenceRenderer();
  std::vector<std::unique_ptr<Renderer>> cpus;
  for (const auto& config : test::cpuConfigs()) cpus.push_back(createRenderer(config.options));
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
  auto one = cpuRenderer(1);
  const ObservationTile tile = test::renderedTile(*one, model, gt, cam, 64);
  std::vector<std::vector<HypothesisSums>> results;
  std::vector<std::vector<float>> depths;
  for (int threads : {1, 2, 4}) {
    auto r = cpuRenderer(threads);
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

}  // namespace handtrack
