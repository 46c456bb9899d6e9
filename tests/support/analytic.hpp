// Independent closed forms for the renderer tests: single primitive instances built by hand,
// double-precision ray casting of an instance (the analytic depth every backend must
// reproduce), the small camera those scenes are seen by, and expectAnalytic(), the one check of
// a rendered depth map against them. Shared by tests/test_renderer.cpp and
// tests/test_renderer_conformance.cpp.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <handtrack/camera.hpp>
#include <handtrack/primitive.hpp>
#include <handtrack/renderer.hpp>

namespace handtrack::test {

using Eigen::Vector3d;

inline PrimitiveInstance makeInstance(PrimitiveType type, const Eigen::Matrix3d& r,
                                      const Vector3d& t, float d0, float d1, float d2, float d3) {
  PrimitiveInstance p{};
  Eigen::Map<Eigen::Matrix3f>(p.rotation) = r.cast<float>();
  for (int i = 0; i < 3; ++i) p.translation[i] = static_cast<float>(t[i]);
  p.dims[0] = d0;
  p.dims[1] = d1;
  p.dims[2] = d2;
  p.dims[3] = d3;
  p.type = type;
  return p;
}

inline Eigen::Matrix3d someRotation(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Vector3d::UnitZ()) * Eigen::AngleAxisd(b, Vector3d::UnitX()) *
          Eigen::AngleAxisd(c, Vector3d::UnitY()))
      .toRotationMatrix();
}

// Independent double-precision ray casting of one instance: the nearest positive depth at
// pixel centre (x, y), NaN if the ray misses.
inline double analyticDepth(const PrimitiveInstance& p, const CameraIntrinsics& cam, int x, int y) {
  const Eigen::Matrix3d r = Eigen::Map<const Eigen::Matrix3f>(p.rotation).cast<double>();
  const Vector3d t =
      Eigen::Vector3f(p.translation[0], p.translation[1], p.translation[2]).cast<double>();
  const Vector3d d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
  const Vector3d o = r.transpose() * (-t);  // local ray o + z·v
  const Vector3d v = r.transpose() * d;
  double best = std::numeric_limits<double>::quiet_NaN();
  auto consider = [&](double z, bool ok) {
    if (ok && z > 0 && (std::isnan(best) || z < best)) best = z;
  };
  if (p.type == PrimitiveType::kEllipsoid) {
    const Vector3d s = Eigen::Vector3f(p.dims[0], p.dims[1], p.dims[2]).cast<double>();
    const Vector3d os = o.cwiseQuotient(s), vs = v.cwiseQuotient(s);
    const double a = vs.squaredNorm(), b = os.dot(vs), c = os.squaredNorm() - 1;
    const double disc = b * b - a * c;
    if (disc >= 0) consider((-b - std::sqrt(disc)) / a, true);
    return best;
  }
  const double rx = static_cast<double>(p.dims[0]), ry = static_cast<double>(p.dims[1]),
               len = static_cast<double>(p.dims[2]), taper = static_cast<double>(p.dims[3]);
  const double k = (taper - 1) / len;
  const double oxs = o.x() / rx, vxs = v.x() / rx, oys = o.y() / ry, vys = v.y() / ry;
  const double g = 1 + k * o.z(), h = k * v.z();
  const double a = vxs * vxs + vys * vys - h * h;
  const double b = oxs * vxs + oys * vys - g * h;
  const double c = oxs * oxs + oys * oys - g * g;
  if (b * b - a * c >= 0 && std::fabs(a) > 1e-14) {
    for (double z : {(-b - std::sqrt(b * b - a * c)) / a, (-b + std::sqrt(b * b - a * c)) / a}) {
      const double lz = o.z() + z * v.z();
      consider(z, lz >= 0 && lz <= len);
    }
  }
  if ((p.flags & kPrimitiveCapsInside) == 0) {
    for (int cap = 0; cap < 2; ++cap) {
      const double plane = cap == 0 ? 0.0 : len;
      const double z = (plane - o.z()) / v.z();
      const Vector3d q = o + z * v;
      const double rr = cap == 0 ? 1.0 : taper;
      consider(z, (q.x() / rx) * (q.x() / rx) + (q.y() / ry) * (q.y() / ry) <= rr * rr);
    }
  }
  return best;
}

/// The 160×120 camera the analytic scenes are seen by.
inline CameraIntrinsics smallCamera() {
  CameraIntrinsics c;
  c.fx = 300.0;
  c.fy = 310.0;
  c.cx = 79.3;
  c.cy = 61.7;
  c.width = 160;
  c.height = 120;
  return c;
}

/// Renders `prims` with `r` and smallCamera() and checks every pixel against the analytic depth:
/// covered pixels within `tolerance_mm` (and all of them within 0.05 mm of it: the scenes are
/// simple), more than 100 of them, and coverage differing only on a few silhouette pixels (at
/// most 2 + 1 per 1000 covered) where the ray grazes the surface.
inline void expectAnalytic(Renderer& r, const std::vector<PrimitiveInstance>& prims,
                           double tolerance_mm) {
  const CameraIntrinsics cam = smallCamera();
  std::vector<float> depth(static_cast<std::size_t>(cam.width) *
                           static_cast<std::size_t>(cam.height));
  r.renderDepth(cam, prims.data(), prims.size(), depth.data());
  int covered = 0, disagree = 0;
  double worst = 0.0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      double truth = std::numeric_limits<double>::quiet_NaN();
      int which = -1;
      for (std::size_t i = 0; i < prims.size(); ++i) {
        const double z = analyticDepth(prims[i], cam, x, y);
        if (!std::isnan(z) && (std::isnan(truth) || z < truth)) {
          truth = z;
          which = static_cast<int>(i);
        }
      }
      const float got = depth[static_cast<std::size_t>(y * cam.width + x)];
      if (std::isnan(truth) || got == 0.0F) {
        disagree += (std::isnan(truth) != (got == 0.0F)) ? 1 : 0;
        continue;
      }
      ++covered;
      worst = std::max(worst, std::fabs(static_cast<double>(got) - truth));
      ASSERT_NEAR(got, truth, tolerance_mm)
          << r.info() << " pixel " << x << "," << y << " primitive " << which;
    }
  }
  EXPECT_GT(covered, 100) << r.info();
  EXPECT_LE(disagree, 2 + covered / 1000) << r.info();
  EXPECT_LT(worst, 0.05) << r.info() << ": far inside the tolerance on these simple scenes";
}

}  // namespace handtrack::test
