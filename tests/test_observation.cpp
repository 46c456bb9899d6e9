#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <handtrack/camera.hpp>
#include <handtrack/errors.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>

#include "support/test_support.hpp"

namespace handtrack {
namespace {

Observation blankObservation(int w, int h) {
  Observation o;
  o.camera = test::vgaCamera();
  o.camera.width = w;
  o.camera.height = h;
  o.depth.assign(static_cast<std::size_t>(w * h), 0.0F);
  o.skin.assign(static_cast<std::size_t>(w * h), 0);
  o.roi = {0, 0, w, h};
  return o;
}

TEST(Camera, ValidationNamesTheField) {
  CameraIntrinsics c = test::vgaCamera();
  EXPECT_NO_THROW(c.validate());
  c.fy = -1;
  try {
    c.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("fy"), std::string::npos);
  }
  c = test::vgaCamera();
  c.width = 0;
  EXPECT_THROW(c.validate(), InvalidArgument);
  c = test::vgaCamera();
  c.cx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(c.validate(), InvalidArgument);
  EXPECT_THROW(test::vgaCamera().tileCamera({0, 0, 0, 10}, 64, 64), InvalidArgument);
  EXPECT_THROW(test::vgaCamera().tileCamera({0, 0, 10, 10}, 0, 64), InvalidArgument);
}

TEST(Camera, ProjectionAndBackProjectionRoundTrip) {
  const CameraIntrinsics c = test::vgaCamera();
  const Eigen::Vector3d p(31.0, -12.5, 640.0);
  const Eigen::Vector2d uv = c.project(p);
  EXPECT_LT((c.backProject(uv.x(), uv.y(), p.z()) - p).norm(), 1e-9);
  EXPECT_NEAR(c.project(Eigen::Vector3d(0, 0, 500)).x(), c.cx, 1e-12);
}

TEST(Camera, TileCameraAndFullFrameProjectionAgree) {
  const CameraIntrinsics full = test::vgaCamera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-150, 150), z(300, 2500);
  for (const RegionOfInterest roi :
       {RegionOfInterest{200, 120, 160, 160}, RegionOfInterest{-20, 300, 90, 200},
        RegionOfInterest{500, -10, 64, 64}}) {
    for (int size : {32, 64, 128}) {
      const CameraIntrinsics tile = full.tileCamera(roi, size, size);
      EXPECT_EQ(tile.width, size);
      const double sx = static_cast<double>(size) / roi.width,
                   sy = static_cast<double>(size) / roi.height;
      for (int i = 0; i < 50; ++i) {
        const Eigen::Vector3d p(u(rng), u(rng), z(rng));
        const Eigen::Vector2d a = full.project(p), b = tile.project(p);
        // Tile pixel i spans source [x + i·s, x + (i+1)·s) in pixel-edge coordinates.
        EXPECT_NEAR(b.x(), (a.x() + 0.5 - roi.x) * sx - 0.5, 1e-9);
        EXPECT_NEAR(b.y(), (a.y() + 0.5 - roi.y) * sy - 0.5, 1e-9);
      }
      // The ROI's corners map to the tile's corners.
      const Eigen::Vector3d corner = full.backProject(roi.x - 0.5, roi.y - 0.5, 700.0);
      EXPECT_NEAR(tile.project(corner).x(), -0.5, 1e-9);
      EXPECT_NEAR(tile.project(corner).y(), -0.5, 1e-9);
    }
  }
}

TEST(Camera, RenderingWithTheTileCameraMatchesTheCroppedFullFrame) {
  // With a 1:1 tile (ROI as large as the tile) the tile camera is a pure crop: its depth must
  // equal the full-frame depth pixel for pixel.
  const HandModel model;
  RendererOptions opts;
  opts.backend = RendererBackend::kCpu;
  auto r = createRenderer(opts);
  const CameraIntrinsics full = test::vgaCamera();
  const HandPose pose = model.defaultPose();
  const auto prims = model.primitives(pose);
  std::vector<float> fd(static_cast<std::size_t>(full.width * full.height));
  r->renderDepth(full, prims.data(), prims.size(), fd.data());
  const RegionOfInterest roi{250, 150, 128, 128};
  const CameraIntrinsics tile = full.tileCamera(roi, 128, 128);
  std::vector<float> td(128 * 128);
  r->renderDepth(tile, prims.data(), prims.size(), td.data());
  int covered = 0, disagree = 0;
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const float a = fd[static_cast<std::size_t>((y + roi.y) * full.width + x + roi.x)];
      const float b = td[static_cast<std::size_t>(y * 128 + x)];
      if ((a > 0) != (b > 0)) {
        ++disagree;
        continue;
      }
      if (a > 0) {
        ++covered;
        EXPECT_NEAR(a, b, 1e-3F);
      }
    }
  }
  EXPECT_GT(covered, 2000);
  EXPECT_LE(disagree, 2);  // only pixel centres grazing a silhouette may differ
}

TEST(Observation, ValidationNamesTheProblem) {
  Observation o = blankObservation(64, 48);
  EXPECT_NO_THROW(o.validate());
  o.depth.pop_back();
  try {
    o.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos);
  }
  o = blankObservation(64, 48);
  o.skin.resize(10);
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = blankObservation(64, 48);
  o.roi = {70, 0, 10, 10};
  EXPECT_THROW(o.validate(), InvalidArgument);
  o.roi = {0, 0, 0, 10};
  EXPECT_THROW(o.validate(), InvalidArgument);
  EXPECT_THROW(makeTile(blankObservation(64, 48), 0, 64), InvalidArgument);
}

TEST(Observation, TileAtUnitScaleIsACrop) {
  Observation o = blankObservation(80, 60);
  for (int i = 0; i < 80 * 60; ++i) {
    o.depth[static_cast<std::size_t>(i)] =
        (i % 5 == 0) ? 0.0F : 400.0F + static_cast<float>(i % 97);
    o.skin[static_cast<std::size_t>(i)] = (i % 3 == 0) ? 1 : 0;
  }
  o.roi = {10, 7, 32, 32};
  const ObservationTile t = makeTile(o, 32, 32);
  EXPECT_NO_THROW(t.validate());
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      const std::size_t src = static_cast<std::size_t>((y + 7) * 80 + x + 10);
      EXPECT_EQ(t.depth[static_cast<std::size_t>(y * 32 + x)], o.depth[src]);
      EXPECT_EQ(t.skin[static_cast<std::size_t>(y * 32 + x)], o.skin[src]);
    }
  }
}

TEST(Observation, MissingDepthIsNeverAveragedIn) {
  // 2×2 source blocks per tile pixel: values 500/0/0/0 → missing (only 1 of 4 valid);
  // 500/600/0/0 → a reading (2 of 4 valid), and the value is one of the readings, never 275
  // or 550-ish blends with zeros; a depth edge 500/500/900/900 gives a real surface.
  Observation o = blankObservation(8, 2);
  o.roi = {0, 0, 8, 2};
  const float blocks[4][4] = {{500, 0, 0, 0}, {500, 600, 0, 0}, {500, 500, 900, 900}, {0, 0, 0, 0}};
  for (int b = 0; b < 4; ++b) {
    o.depth[static_cast<std::size_t>(2 * b)] = blocks[b][0];
    o.depth[static_cast<std::size_t>(2 * b + 1)] = blocks[b][1];
    o.depth[static_cast<std::size_t>(8 + 2 * b)] = blocks[b][2];
    o.depth[static_cast<std::size_t>(8 + 2 * b + 1)] = blocks[b][3];
  }
  o.skin = {1, 1, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0};
  const ObservationTile t = makeTile(o, 4, 1);
  EXPECT_EQ(t.depth[0], 0.0F);
  EXPECT_TRUE(t.depth[1] == 500.0F || t.depth[1] == 600.0F) << t.depth[1];
  EXPECT_TRUE(t.depth[2] == 500.0F || t.depth[2] == 900.0F) << t.depth[2];
  EXPECT_EQ(t.depth[3], 0.0F);
  // Skin: at least half of the block.
  EXPECT_EQ(t.skin[0], 1);  // 3 of 4
  EXPECT_EQ(t.skin[1], 1);  // 2 of 4
  EXPECT_EQ(t.skin[2], 0);  // 0 of 4
}

TEST(Observation, RoiOutsideTheImageCountsAsMissing) {
  Observation o = blankObservation(16, 16);
  std::fill(o.depth.begin(), o.depth.end(), 700.0F);
  std::fill(o.skin.begin(), o.skin.end(), 1);
  o.roi = {8, 8, 16, 16};  // the bottom-right quarter lies in the image
  const ObservationTile t = makeTile(o, 8, 8);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      const bool inside = x < 4 && y < 4;
      EXPECT_EQ(t.depth[static_cast<std::size_t>(y * 8 + x)], inside ? 700.0F : 0.0F)
          << x << "," << y;
      EXPECT_EQ(t.skin[static_cast<std::size_t>(y * 8 + x)], inside ? 1 : 0);
    }
  }
}

TEST(Observation, UpsamplingTakesThePixelUnderTheCentre) {
  Observation o = blankObservation(4, 4);
  for (int i = 0; i < 16; ++i)
    o.depth[static_cast<std::size_t>(i)] = 100.0F + static_cast<float>(i);
  o.roi = {0, 0, 4, 4};
  const ObservationTile t = makeTile(o, 8, 8);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(t.depth[static_cast<std::size_t>(y * 8 + x)],
                100.0F + static_cast<float>((y / 2) * 4 + x / 2));
    }
  }
}

// A disc of radius r source pixels centred at (cx, cy), depth 600 mm.
Observation discObservation(int w, int h, double cx, double cy, double r) {
  Observation o = blankObservation(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) {
        o.skin[static_cast<std::size_t>(y * w + x)] = 1;
        o.depth[static_cast<std::size_t>(y * w + x)] = 600.0F;
      }
  return o;
}

long long count(const std::vector<std::uint8_t>& v) {
  long long n = 0;
  for (std::uint8_t b : v) n += b != 0 ? 1 : 0;
  return n;
}

TEST(Observation, CoverageTileKeepsTheSilhouettesArea) {
  // The disc's area in tile pixels is π r² / (sx · sy); at 1.9, 2 and 2.9 source pixels per
  // tile pixel the area-weighted tile keeps it within 1 %, where makeTile()'s tie rule (half of
  // the centres counts as covered) widens the outline.
  for (const int roi : {123, 128, 183}) {
    const Observation o = discObservation(200, 200, 100.3, 99.6, 50.0);
    Observation cropped = o;
    cropped.roi = {100 - roi / 2, 100 - roi / 2, roi, roi};
    const ObservationTile t = makeCoverageTile(cropped, 64, 64);
    EXPECT_NO_THROW(t.validate());
    const double s = static_cast<double>(roi) / 64.0;
    // The source mask's own area (pixel count), in tile pixels.
    const double want = static_cast<double>(count(o.skin)) / (s * s);
    EXPECT_NEAR(static_cast<double>(count(t.skin)), want, 0.01 * want) << "roi " << roi;
    long long depth = 0;
    for (float d : t.depth) {
      EXPECT_TRUE(d == 0.0F || d == 600.0F) << d;
      depth += d > 0.0F ? 1 : 0;
    }
    EXPECT_NEAR(static_cast<double>(depth), want, 0.01 * want) << "roi " << roi;
    const ObservationTile m = makeTile(cropped, 64, 64);
    EXPECT_GE(count(m.skin), count(t.skin)) << "roi " << roi;
  }
}

TEST(Observation, CoverageTileSplitsExactHalvesEvenly) {
  // Skin on the left 7 columns, 2 × 2 source pixels per tile pixel: tile column 3 is exactly
  // half covered in every row, and goes to alternate sides (a checkerboard), not all to skin.
  Observation o = blankObservation(16, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 7; ++x) o.skin[static_cast<std::size_t>(y * 16 + x)] = 1;
  const ObservationTile t = makeCoverageTile(o, 8, 8);
  int half = 0;
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 3; ++x) EXPECT_EQ(t.skin[static_cast<std::size_t>(y * 8 + x)], 1);
    for (int x = 4; x < 8; ++x) EXPECT_EQ(t.skin[static_cast<std::size_t>(y * 8 + x)], 0);
    half += t.skin[static_cast<std::size_t>(y * 8 + 3)];
    EXPECT_NE(t.skin[static_cast<std::size_t>(y * 8 + 3)],
              y > 0 ? t.skin[static_cast<std::size_t>((y - 1) * 8 + 3)] : 2);
  }
  EXPECT_EQ(half, 4);
  EXPECT_EQ(count(makeTile(o, 8, 8).skin), 8 * 4);  // makeTile: every half counts
}

TEST(Observation, CoverageTileMatchesMakeTileOnWholePixels) {
  // One source pixel per tile pixel: both rules take that pixel.
  Observation o = blankObservation(40, 30);
  for (int i = 0; i < 40 * 30; ++i) {
    o.depth[static_cast<std::size_t>(i)] = (i % 7 == 0) ? 0.0F : 300.0F + static_cast<float>(i);
    o.skin[static_cast<std::size_t>(i)] = (i % 3 == 0) ? 1 : 0;
  }
  o.roi = {5, 3, 20, 20};
  const ObservationTile a = makeCoverageTile(o, 20, 20), b = makeTile(o, 20, 20);
  EXPECT_EQ(a.skin, b.skin);
  EXPECT_EQ(a.depth, b.depth);
  try {
    (void)makeCoverageTile(o, 0, 20);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("makeCoverageTile: tile size"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace handtrack
