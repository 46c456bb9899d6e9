#include "render/prepare.hpp"

#include <handtrack/errors.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>


namespace handtrack::render {

namespace {

// The symmetric quadratic form G = Σ_j m_j m_jᵀ of a convex set's semi-axis vectors m_j (the
// entries the bounds need).
struct Form {
  double xx, yy, zz, xz, yz;
};

// Pixel range [lo, hi] along one image axis of a convex set S (an ellipsoid, or a planar
// ellipse) with centre c and form G: the planes through the camera centre containing the image
// line u = const are tangent to S where (n·c)² = nᵀ G n with n = (f, 0, p − u) (for v:
// (0, f, p − v)), a quadratic a2·u² − 2·b1·u + c0 = 0. `ca` and `gaa`, `gaz` are the entries
// for the axis. Returns false if S reaches behind the camera (the caller then uses the whole
// image).
bool axisRange(double f, double p, double ca, double cz, double gaa, double gaz, double gzz,
               double& lo, double& hi) {
  const double alpha = f * ca + p * cz;
  const double a2 = cz * cz - gzz;
  if (!(cz > 0.0) || !(a2 > 0.0)) return false;
  const double b1 = alpha * cz - (f * gaz + p * gzz);
  const double c0 = alpha * alpha - (f * f * gaa + 2.0 * f * p * gaz + p * p * gzz);
  const double s = std::sqrt(std::max(b1 * b1 - a2 * c0, 0.0));
  const double inv = 1.0 / a2;
  lo = (b1 - s) * inv;
  hi = (b1 + s) * inv;
  return true;
}

struct Bounds {
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  bool whole = false;
  double zmax = -1e300;
};

void addSet(Bounds& b, const double c[3], const Form& g, const CameraIntrinsics& cam) {
  b.zmax = std::max(b.zmax, c[2] + std::sqrt(std::max(g.zz, 0.0)));
  if (b.whole) return;
  double lo = 0, hi = 0;
  if (!axisRange(cam.fx, cam.cx, c[0], c[2], g.xx, g.xz, g.zz, lo, hi)) {
    b.whole = true;
    return;
  }
  b.u0 = std::min(b.u0, lo);
  b.u1 = std::max(b.u1, hi);
  if (!axisRange(cam.fy, cam.cy, c[1], c[2], g.yy, g.yz, g.zz, lo, hi)) {
    b.whole = true;
    return;
  }
  b.v0 = std::min(b.v0, lo);
  b.v1 = std::max(b.v1, hi);
}

// Adds s² · a aᵀ to the form.
void addAxis(Form& g, const double a[3], double s2) {
  g.xx += s2 * a[0] * a[0];
  g.yy += s2 * a[1] * a[1];
  g.zz += s2 * a[2] * a[2];
  g.xz += s2 * a[0] * a[2];
  g.yz += s2 * a[1] * a[2];
}

int clampToInt(double v, int lo, int hi) {
  if (!(v > lo)) return lo;  // also NaN
  if (v > hi) return hi;
  return static_cast<int>(v);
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
  // Columns of the rotation (local axes in the camera frame) and the origin, in double.
  double ax[3][3];
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) ax[j][i] = static_cast<double>(inst.rotation[3 * j + i]);
  }
  const double t[3] = {inst.translation[0], inst.translation[1], inst.translation[2]};
  const bool ellipsoid = inst.type == PrimitiveType::kEllipsoid;
  double scale[3] = {inst.dims[0], inst.dims[1], ellipsoid ? static_cast<double>(inst.dims[2]) : 1.0};
  const bool sphere = ellipsoid && inst.dims[0] == inst.dims[1] && inst.dims[1] == inst.dims[2];
  if (sphere) {
    // A sphere's local frame is arbitrary: the camera's axes save the rotation below.
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) ax[j][i] = i == j ? 1.0 : 0.0;
    }
  }

  Bounds b;
  double zref = 0.0;
  out->radius = -1.0F;  // no stadium
  if (ellipsoid) {
    Form g{0, 0, 0, 0, 0};
    for (int j = 0; j < 3; ++j) addAxis(g, ax[j], scale[j] * scale[j]);
    addSet(b, t, g, cam);
    zref = t[2];
    out->type = 0;
    out->caps = 0;
    out->k = out->len = out->taper2 = 0.0F;
  } else {
    const double len = inst.dims[2];
    const double taper = inst.dims[3];
    // The solid is the convex hull of its two end ellipses (semi-axes rx·x, ry·y at z' = 0,
    // scaled by the taper at z' = len).
    Form g{0, 0, 0, 0, 0};
    addAxis(g, ax[0], scale[0] * scale[0]);
    addAxis(g, ax[1], scale[1] * scale[1]);
    Bounds b0, b1;
    addSet(b0, t, g, cam);
    const double t2 = taper * taper;
    const Form top{g.xx * t2, g.yy * t2, g.zz * t2, g.xz * t2, g.yz * t2};
    const double end[3] = {t[0] + len * ax[2][0], t[1] + len * ax[2][1], t[2] + len * ax[2][2]};
    addSet(b1, end, top, cam);
    b.whole = b0.whole || b1.whole;
    b.zmax = std::max(b0.zmax, b1.zmax);
    b.u0 = std::min(b0.u0, b1.u0);
    b.u1 = std::max(b0.u1, b1.u1);
    b.v0 = std::min(b0.v0, b1.v0);
    b.v1 = std::max(b0.v1, b1.v1);
    // Each end ellipse lies in the circle around its rectangle's centre through the corners,
    // so the silhouette (their convex hull) lies in the stadium: the segment between the
    // centres thickened by the larger circle's radius. The kernel cuts row spans with it.
    if (!b.whole) {
      const double r0 = 0.5 * std::hypot(b0.u1 - b0.u0, b0.v1 - b0.v0);
      const double r1 = 0.5 * std::hypot(b1.u1 - b1.u0, b1.v1 - b1.v0);
      out->segment[0] = static_cast<float>(0.5 * (b0.u0 + b0.u1));
      out->segment[1] = static_cast<float>(0.5 * (b0.v0 + b0.v1));
      out->segment[2] = static_cast<float>(0.5 * (b1.u0 + b1.u1));
      out->segment[3] = static_cast<float>(0.5 * (b1.v0 + b1.v1));
      // Slack covers the float rounding of the centres and the radius.
      out->radius = static_cast<float>(std::max(r0, r1) * (1.0 + 1e-5) + 1e-2);
    }
    zref = t[2] + 0.5 * len * ax[2][2];
    out->type = 1;
    out->caps = (inst.flags & kPrimitiveCapsInside) != 0 ? 0 : 1;
    out->k = static_cast<float>((taper - 1.0) / len);
    out->len = static_cast<float>(len);
    out->taper2 = static_cast<float>(t2);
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

  // World → scaled local: y = M (X − t), M = S⁻¹ Rᵀ (row i = local axis i / s_i). The ray
  // d(u, v) = ((u − cx)/fx, (v − cy)/fy, 1) gives w = M d, linear in the pixel offset.
  const double ifx = 1.0 / cam.fx, ify = 1.0 / cam.fy;
  const double dx0 = (out->ox - cam.cx) * ifx, dy0 = (out->oy - cam.cy) * ify;
  const auto z0 = static_cast<float>(zref);
  out->z0 = z0;
  const double zd = static_cast<double>(z0);
  for (int i = 0; i < 3; ++i) {
    const double is = 1.0 / scale[i];
    const double mx = ax[i][0] * is, my = ax[i][1] * is, mz = ax[i][2] * is;
    const double w0 = mx * dx0 + my * dy0 + mz;
    const double wu = mx * ifx, wv = my * ify;
    const double e = mx * t[0] + my * t[1] + mz * t[2];
    out->w0[i] = static_cast<float>(w0);
    out->wu[i] = static_cast<float>(wu);
    out->wv[i] = static_cast<float>(wv);
    out->q0[i] = static_cast<float>(zd * w0 - e);
    out->qu[i] = static_cast<float>(zd * wu);
    out->qv[i] = static_cast<float>(zd * wv);
  }
}

}  // namespace handtrack::render
