#include "render/prepare.hpp"

#include <handtrack/errors.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Core>

namespace handtrack::render {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

// Pixel range [lo, hi] along one image axis of the convex set {c + M·y : |y| <= 1} (an
// ellipsoid for 3 columns, a planar ellipse for 2): the planes through the camera centre that
// contain the image line u = const are tangent where (n·c)² = Σ_j (n·m_j)², n = (f, 0, p − u)
// (for v: (0, f, p − v)), a quadratic in u. Returns false if the set reaches behind the camera
// (then the caller uses the whole image).
bool axisRange(const Vec3& c, const Vec3* m, int columns, double f, double p, int axis,
               double& lo, double& hi) {
  const double alpha = f * c[axis] + p * c.z();
  const double beta = c.z();
  double a2 = beta * beta, b1 = alpha * beta, c0 = alpha * alpha;
  for (int j = 0; j < columns; ++j) {
    const double aj = f * m[j][axis] + p * m[j].z();
    const double bj = m[j].z();
    a2 -= bj * bj;
    b1 -= aj * bj;
    c0 -= aj * aj;
  }
  if (!(beta > 0.0) || !(a2 > 0.0)) return false;
  const double disc = std::max(b1 * b1 - a2 * c0, 0.0);
  const double s = std::sqrt(disc);
  lo = (b1 - s) / a2;
  hi = (b1 + s) / a2;
  return true;
}

struct Bounds {
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  bool whole = false;
  double zmax = -1e300;
};

void addEllipse(Bounds& b, const Vec3& c, const Vec3* m, int columns, const CameraIntrinsics& cam) {
  double ext = 0.0;
  for (int j = 0; j < columns; ++j) ext += m[j].z() * m[j].z();
  b.zmax = std::max(b.zmax, c.z() + std::sqrt(ext));
  double lo = 0, hi = 0;
  if (!axisRange(c, m, columns, cam.fx, cam.cx, 0, lo, hi)) {
    b.whole = true;
    return;
  }
  b.u0 = std::min(b.u0, lo);
  b.u1 = std::max(b.u1, hi);
  if (!axisRange(c, m, columns, cam.fy, cam.cy, 1, lo, hi)) {
    b.whole = true;
    return;
  }
  b.v0 = std::min(b.v0, lo);
  b.v1 = std::max(b.v1, hi);
}

int clampToInt(double v, int lo, int hi) {
  if (!(v > lo)) return lo;  // also NaN
  if (v > hi) return hi;
  return static_cast<int>(v);
}

void storeVec(float* dst, const Vec3& v) {
  dst[0] = static_cast<float>(v.x());
  dst[1] = static_cast<float>(v.y());
  dst[2] = static_cast<float>(v.z());
}

}  // namespace

void validateInstance(const PrimitiveInstance& p, std::size_t index) {
  // Fast path first: this runs for every instance of every hypothesis.
  float poison = 0.0F;
  for (float v : p.rotation) poison += v * 0.0F;
  for (float v : p.translation) poison += v * 0.0F;
  const bool cylinder = p.type == PrimitiveType::kCylinder;
  const bool known = cylinder || p.type == PrimitiveType::kEllipsoid;
  const bool dims_ok = p.dims[0] > 0.0F && p.dims[1] > 0.0F && p.dims[2] > 0.0F &&
                       (!cylinder || p.dims[3] > 0.0F) && p.dims[0] < 1e30F &&
                       p.dims[1] < 1e30F && p.dims[2] < 1e30F && p.dims[3] < 1e30F;
  if (poison == 0.0F && known && dims_ok) return;

  std::ostringstream msg;
  msg << "Renderer: primitive instance " << index << " ";
  if (!known) {
    msg << "has unknown type " << static_cast<int>(p.type);
  } else if (!(poison == 0.0F)) {
    msg << "has a non-finite rotation or translation";
  } else {
    msg << "has dims (" << p.dims[0] << ", " << p.dims[1] << ", " << p.dims[2] << ", "
        << p.dims[3] << "); sizes must be finite and > 0";
  }
  throw InvalidArgument(msg.str());
}

void preparePrimitive(const PrimitiveInstance& inst, const CameraIntrinsics& cam,
                      cpu::PreparedPrimitive* out) {
  const Mat3 r = Eigen::Map<const Eigen::Matrix3f>(inst.rotation).cast<double>();
  const Vec3 t(inst.translation[0], inst.translation[1], inst.translation[2]);
  const bool ellipsoid = inst.type == PrimitiveType::kEllipsoid;
  const Vec3 scale = ellipsoid ? Vec3(inst.dims[0], inst.dims[1], inst.dims[2])
                               : Vec3(inst.dims[0], inst.dims[1], 1.0);
  // World → scaled local: y = S⁻¹ Rᵀ (X − t).
  const Mat3 m = scale.cwiseInverse().asDiagonal() * r.transpose();
  const Vec3 e = m * t;

  Bounds b;
  double zref = 0.0;
  if (ellipsoid) {
    const Vec3 axes[3] = {r.col(0) * scale.x(), r.col(1) * scale.y(), r.col(2) * scale.z()};
    addEllipse(b, t, axes, 3, cam);
    zref = t.z();
    out->type = 0;
    out->k = out->len = out->taper2 = 0.0F;
  } else {
    const double len = inst.dims[2];
    const double taper = inst.dims[3];
    const Vec3 bottom[2] = {r.col(0) * scale.x(), r.col(1) * scale.y()};
    const Vec3 top[2] = {bottom[0] * taper, bottom[1] * taper};
    addEllipse(b, t, bottom, 2, cam);
    addEllipse(b, t + len * r.col(2), top, 2, cam);
    zref = (t + 0.5 * len * r.col(2)).z();
    out->type = 1;
    out->k = static_cast<float>((taper - 1.0) / len);
    out->len = static_cast<float>(len);
    out->taper2 = static_cast<float>(taper * taper);
  }

  const int w = cam.width, h = cam.height;
  if (!(b.zmax > 0.0)) {
    out->rect = {0, 0, -1, -1};
  } else if (b.whole) {
    out->rect = {0, 0, w - 1, h - 1};
  } else {
    constexpr double kSlack = 1e-3;  // px, against rounding at exact tangency
    const double x0 = std::ceil(b.u0 - kSlack), x1 = std::floor(b.u1 + kSlack);
    const double y0 = std::ceil(b.v0 - kSlack), y1 = std::floor(b.v1 + kSlack);
    if (x1 < 0.0 || y1 < 0.0 || x0 > w - 1 || y0 > h - 1 || x1 < x0 || y1 < y0) {
      out->rect = {0, 0, -1, -1};
    } else {
      out->rect = {clampToInt(x0, 0, w - 1), clampToInt(y0, 0, h - 1), clampToInt(x1, 0, w - 1),
                   clampToInt(y1, 0, h - 1)};
    }
  }

  // Origin of the linear forms: the rectangle's centre (the image centre when culled away).
  const cpu::PixelRect& rc = out->rect;
  out->ox = rc.x1 >= rc.x0 ? (rc.x0 + rc.x1) / 2 : w / 2;
  out->oy = rc.y1 >= rc.y0 ? (rc.y0 + rc.y1) / 2 : h / 2;
  // Ray d(u, v) = ((u − cx)/fx, (v − cy)/fy, 1); w = m·d is linear in (u, v).
  const Vec3 w0 = m * Vec3((out->ox - cam.cx) / cam.fx, (out->oy - cam.cy) / cam.fy, 1.0);
  const Vec3 wu = m.col(0) / cam.fx;
  const Vec3 wv = m.col(1) / cam.fy;
  out->z0 = static_cast<float>(zref);
  const double z0 = static_cast<double>(out->z0);
  storeVec(out->w0, w0);
  storeVec(out->wu, wu);
  storeVec(out->wv, wv);
  storeVec(out->q0, z0 * w0 - e);
  storeVec(out->qu, z0 * wu);
  storeVec(out->qv, z0 * wv);
}

}  // namespace handtrack::render
