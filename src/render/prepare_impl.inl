// The front end of ray casting, shared by every backend that uses the CPU kernels: turns one
// posed primitive instance into a PreparedPrimitive for one camera (see render_types.hpp).
//
// Included twice on purpose: by prepare.cpp (baseline instruction set, used by the reference
// backend) and by cpu/kernel_impl.inl (once per kernel instruction set). Everything here has
// internal linkage and uses no library templates, so the copies cannot be mixed up by the
// linker; all of them perform the same IEEE double operations (no contraction) and produce
// identical results.
//
// Requires render/render_types.hpp and <handtrack/primitive.hpp>; defines, in an anonymous
// namespace of the including namespace, preparePrimitiveImpl().

namespace {

// A set whose leading coefficient a2 = cz² − gzz is this small relative to cz² grazes the camera
// plane: its projection is huge and the tangent quadratic loses its precision to cancellation,
// so it is treated like a set reaching behind the camera (whole image, no stadium).
constexpr double kGrazing = 1e-6;

inline double maxd(double a, double b) { return a > b ? a : b; }
inline double mind(double a, double b) { return a < b ? a : b; }

// The symmetric quadratic form G = Σ_j m_j m_jᵀ of a convex set's semi-axis vectors m_j (the
// entries the bounds need).
struct Form {
  double xx, yy, zz, xz, yz;
};

// Pixel range [lo, hi] along one image axis of a convex set S (an ellipsoid, or a planar
// ellipse) with centre c and form G: the planes through the camera centre containing the image
// line u = const are tangent to S where (n·c)² = nᵀ G n with n = (f, 0, p − u) (for v:
// (0, f, p − v)), a quadratic a2·u² − 2·b1·u + c0 = 0. `ca` and `gaa`, `gaz` are the entries
// for the axis; a2 = cz² − gzz > 0 (S in front of the camera) and its inverse are given.
bool axisRange(double f, double p, double ca, double cz, double gaa, double gaz, double gzz,
               double a2, double inv_a2, double& lo, double& hi) {
  const double alpha = f * ca + p * cz;
  const double b1 = alpha * cz - (f * gaz + p * gzz);
  const double c0 = alpha * alpha - (f * f * gaa + 2.0 * f * p * gaz + p * p * gzz);
  const double s = __builtin_sqrt(maxd(b1 * b1 - a2 * c0, 0.0));
  lo = (b1 - s) * inv_a2;
  hi = (b1 + s) * inv_a2;
  return true;
}

struct Bounds {
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  bool whole = false;    // reaches behind the camera: use the whole image
  bool visible = false;  // some part lies in front of the camera (z > 0)
};

void addSet(Bounds& b, const double c[3], const Form& g, const render::KernelCamera& cam) {
  // a2 = cz² − gzz is the leading coefficient of both axes' quadratics; max z of the set is
  // cz + √gzz, so the set is in front iff cz > 0 and a2 > 0, partly in front iff cz > 0 or
  // a2 < 0.
  const double cz = c[2];
  const double a2 = cz * cz - g.zz;
  if (cz > 0.0 || a2 < 0.0) b.visible = true;
  if (b.whole) return;
  if (!(cz > 0.0) || !(a2 > kGrazing * cz * cz)) {
    b.whole = true;
    return;
  }
  const double inv = 1.0 / a2;
  double lo = 0, hi = 0;
  axisRange(cam.fx, cam.cx, c[0], cz, g.xx, g.xz, g.zz, a2, inv, lo, hi);
  b.u0 = mind(b.u0, lo);
  b.u1 = maxd(b.u1, hi);
  axisRange(cam.fy, cam.cy, c[1], cz, g.yy, g.yz, g.zz, a2, inv, lo, hi);
  b.v0 = mind(b.v0, lo);
  b.v1 = maxd(b.v1, hi);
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

// Spheres, half of a hand's primitives, are prepared by one branch-free routine that the scalar
// path instantiates with T = double and the kernels with a vector of doubles (one sphere per
// lane), so both compute identical values lane by lane. Ops supplies sqrt, ceil, floor, min,
// max and the double → float → double rounding of z0 for T; comparisons give masks usable
// with `?:`, combined with & and |. A sphere needs no rotation: its frame is the camera's.
template <class T>
struct SphereSetup {
  T x0, y0, x1, y1;  // rectangle (integral values; x1 < x0 when empty)
  T ox, oy;          // origin pixel
  T z0;              // reference depth, already rounded to float
  T w0[3], wu[3], wv[3], q0[3], qu[3], qv[3];
};

template <class T, class Ops>
void sphereSetup(const T& tx, const T& ty, const T& tz, const T& r, const render::KernelCamera& cam,
                 SphereSetup<T>& o) {
  const T zero = T{} + 0.0, one = T{} + 1.0;
  const T r2 = r * r, ir = one / r;
  // Bounds (see axisRange with G = r² I): a2 = tz² − r².
  const T a2 = tz * tz - r2;
  // Masks are built without negation so that the same source works for bools and vectors.
  const auto visible = (tz > zero) | (a2 < zero);
  const auto hidden = (tz <= zero) & (a2 >= zero);
  const auto in_front = (tz > zero) & (a2 > kGrazing * (tz * tz));
  const auto straddling = visible & ((tz <= zero) | (a2 <= kGrazing * (tz * tz)));
  const T inv = one / a2;
  const T alpha_u = cam.fx * tx + cam.cx * tz;
  const T b1_u = alpha_u * tz - cam.cx * r2;
  const T c0_u = alpha_u * alpha_u - (cam.fx * cam.fx + cam.cx * cam.cx) * r2;
  const T s_u = Ops::sqrt(Ops::max(b1_u * b1_u - a2 * c0_u, zero));
  const T alpha_v = cam.fy * ty + cam.cy * tz;
  const T b1_v = alpha_v * tz - cam.cy * r2;
  const T c0_v = alpha_v * alpha_v - (cam.fy * cam.fy + cam.cy * cam.cy) * r2;
  const T s_v = Ops::sqrt(Ops::max(b1_v * b1_v - a2 * c0_v, zero));
  constexpr double kSlack = 1e-3;  // px, against rounding at exact tangency
  const T x0 = Ops::ceil((b1_u - s_u) * inv - kSlack), x1 = Ops::floor((b1_u + s_u) * inv + kSlack);
  const T y0 = Ops::ceil((b1_v - s_v) * inv - kSlack), y1 = Ops::floor((b1_v + s_v) * inv + kSlack);
  const T wmax = T{} + static_cast<double>(cam.width - 1);
  const T hmax = T{} + static_cast<double>(cam.height - 1);
  const auto outside =
      (x1 < zero) | (y1 < zero) | (x0 > wmax) | (y0 > hmax) | (x1 < x0) | (y1 < y0);
  const auto empty = (in_front & outside) | hidden;
  const auto full = straddling;
  // clampToInt semantics: below (or NaN) → lo, above → hi.
  const auto clampv = [&](const T& v, const T& hi) {
    return (v > zero) ? ((v > hi) ? hi : v) : zero;
  };
  o.x0 = empty ? zero : (full ? zero : clampv(x0, wmax));
  o.y0 = empty ? zero : (full ? zero : clampv(y0, hmax));
  o.x1 = empty ? -one : (full ? wmax : clampv(x1, wmax));
  o.y1 = empty ? -one : (full ? hmax : clampv(y1, hmax));
  const T half_w = T{} + static_cast<double>(cam.width / 2);
  const T half_h = T{} + static_cast<double>(cam.height / 2);
  o.ox = (o.x1 >= o.x0) ? Ops::floor((o.x0 + o.x1) * 0.5) : half_w;
  o.oy = (o.y1 >= o.y0) ? Ops::floor((o.y0 + o.y1) * 0.5) : half_h;
  // Linear forms (see preparePrimitiveImpl) with M = I / r.
  const T dx0 = (o.ox - cam.cx) * cam.inv_fx, dy0 = (o.oy - cam.cy) * cam.inv_fy;
  o.z0 = Ops::roundToFloat(tz);
  o.w0[0] = dx0 * ir;
  o.w0[1] = dy0 * ir;
  o.w0[2] = ir;
  o.wu[0] = cam.inv_fx * ir;
  o.wu[1] = zero;
  o.wu[2] = zero;
  o.wv[0] = zero;
  o.wv[1] = cam.inv_fy * ir;
  o.wv[2] = zero;
  const T e[3] = {tx * ir, ty * ir, tz * ir};
  for (int i = 0; i < 3; ++i) {
    o.q0[i] = o.z0 * o.w0[i] - e[i];
    o.qu[i] = o.z0 * o.wu[i];
    o.qv[i] = o.z0 * o.wv[i];
  }
}

// Stores lane values (doubles) of a prepared sphere.
inline void storeSphere(render::PreparedPrimitive* out, double x0, double y0, double x1, double y1,
                        double ox, double oy, double z0, const double w0[3], const double wu[3],
                        const double wv[3], const double q0[3], const double qu[3],
                        const double qv[3]) {
  out->type = 0;
  out->caps = 0;
  out->rect = {static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1),
               static_cast<int>(y1)};
  out->ox = static_cast<int>(ox);
  out->oy = static_cast<int>(oy);
  out->z0 = static_cast<float>(z0);
  for (int i = 0; i < 3; ++i) {
    out->w0[i] = static_cast<float>(w0[i]);
    out->wu[i] = static_cast<float>(wu[i]);
    out->wv[i] = static_cast<float>(wv[i]);
    out->q0[i] = static_cast<float>(q0[i]);
    out->qu[i] = static_cast<float>(qu[i]);
    out->qv[i] = static_cast<float>(qv[i]);
  }
  out->k = out->len = out->taper2 = 0.0F;
  out->radius = -1.0F;
}

struct ScalarOps {
  static double sqrt(double x) { return __builtin_sqrt(x); }
  static double ceil(double x) { return __builtin_ceil(x); }
  static double floor(double x) { return __builtin_floor(x); }
  static double max(double a, double b) { return a > b ? a : b; }
  static double roundToFloat(double x) { return static_cast<double>(static_cast<float>(x)); }
};

inline bool isSphere(const PrimitiveInstance& inst) {
  return inst.type == PrimitiveType::kEllipsoid && inst.dims[0] == inst.dims[1] &&
         inst.dims[1] == inst.dims[2];
}

void prepareSphere(const PrimitiveInstance& inst, const render::KernelCamera& cam,
                   render::PreparedPrimitive* out) {
  SphereSetup<double> o;
  sphereSetup<double, ScalarOps>(
      static_cast<double>(inst.translation[0]), static_cast<double>(inst.translation[1]),
      static_cast<double>(inst.translation[2]), static_cast<double>(inst.dims[0]), cam, o);
  storeSphere(out, o.x0, o.y0, o.x1, o.y1, o.ox, o.oy, o.z0, o.w0, o.wu, o.wv, o.q0, o.qu, o.qv);
}

// Cylinders (cones), the other big group, likewise: one branch-free template for the scalar
// path (T = double) and the kernels (one cylinder per lane). It repeats the general path's
// arithmetic for the convex hull of the two end ellipses.
template <class T>
struct CylinderSetup {
  T x0, y0, x1, y1, ox, oy, z0;
  T w0[3], wu[3], wv[3], q0[3], qu[3], qv[3];
  T segment[4], radius;  // radius < 0: no stadium
  T k, len, taper2;
  T outside;  // 1 if the camera lies outside the infinite double cone, else 0
};

template <class T, class Ops>
void axisRangeT(double f, double p, const T& ca, const T& cz, const T& gaa, const T& gaz,
                const T& gzz, const T& a2, const T& inv_a2, T& lo, T& hi) {
  const T zero = T{} + 0.0;
  const T alpha = f * ca + p * cz;
  const T b1 = alpha * cz - (f * gaz + p * gzz);
  const T c0 = alpha * alpha - (f * f * gaa + 2.0 * f * p * gaz + p * p * gzz);
  const T s = Ops::sqrt(Ops::max(b1 * b1 - a2 * c0, zero));
  lo = (b1 - s) * inv_a2;
  hi = (b1 + s) * inv_a2;
}

template <class T, class Ops>
void cylinderSetup(const T ax[3][3], const T t[3], const T& rx, const T& ry, const T& len,
                   const T& taper, const render::KernelCamera& cam, CylinderSetup<T>& o) {
  const T zero = T{} + 0.0, one = T{} + 1.0;
  // Forms of the end ellipses (as addAxis builds them from zero).
  const T s0 = rx * rx, s1 = ry * ry;
  const T gxx = (zero + s0 * ax[0][0] * ax[0][0]) + s1 * ax[1][0] * ax[1][0];
  const T gyy = (zero + s0 * ax[0][1] * ax[0][1]) + s1 * ax[1][1] * ax[1][1];
  const T gzz = (zero + s0 * ax[0][2] * ax[0][2]) + s1 * ax[1][2] * ax[1][2];
  const T gxz = (zero + s0 * ax[0][0] * ax[0][2]) + s1 * ax[1][0] * ax[1][2];
  const T gyz = (zero + s0 * ax[0][1] * ax[0][2]) + s1 * ax[1][1] * ax[1][2];
  const T t2 = taper * taper;
  const T hxx = gxx * t2, hyy = gyy * t2, hzz = gzz * t2, hxz = gxz * t2, hyz = gyz * t2;
  const T c1[3] = {t[0] + len * ax[2][0], t[1] + len * ax[2][1], t[2] + len * ax[2][2]};
  // Set 0 (z' = 0) and set 1 (z' = len), as addSet.
  const T a20 = t[2] * t[2] - gzz, a21 = c1[2] * c1[2] - hzz;
  const auto hidden = ((t[2] <= zero) & (a20 >= zero)) & ((c1[2] <= zero) & (a21 >= zero));
  const auto straddle0 = (t[2] <= zero) | (a20 <= kGrazing * (t[2] * t[2]));
  const auto straddle1 = (c1[2] <= zero) | (a21 <= kGrazing * (c1[2] * c1[2]));
  const auto in_front = (t[2] > zero) & (a20 > kGrazing * (t[2] * t[2])) & (c1[2] > zero) &
                        (a21 > kGrazing * (c1[2] * c1[2]));
  const auto full =
      ((t[2] > zero) | (a20 < zero) | (c1[2] > zero) | (a21 < zero)) & (straddle0 | straddle1);
  const T inv0 = one / a20, inv1 = one / a21;
  T u00, u01, v00, v01, u10, u11, v10, v11;
  axisRangeT<T, Ops>(cam.fx, cam.cx, t[0], t[2], gxx, gxz, gzz, a20, inv0, u00, u01);
  axisRangeT<T, Ops>(cam.fy, cam.cy, t[1], t[2], gyy, gyz, gzz, a20, inv0, v00, v01);
  axisRangeT<T, Ops>(cam.fx, cam.cx, c1[0], c1[2], hxx, hxz, hzz, a21, inv1, u10, u11);
  axisRangeT<T, Ops>(cam.fy, cam.cy, c1[1], c1[2], hyy, hyz, hzz, a21, inv1, v10, v11);
  const T u0 = u00 < u10 ? u00 : u10, u1 = u01 > u11 ? u01 : u11;
  const T v0 = v00 < v10 ? v00 : v10, v1 = v01 > v11 ? v01 : v11;
  // Stadium (see the general path).
  const T r0 = 0.5 * Ops::sqrt((u01 - u00) * (u01 - u00) + (v01 - v00) * (v01 - v00));
  const T r1 = 0.5 * Ops::sqrt((u11 - u10) * (u11 - u10) + (v11 - v10) * (v11 - v10));
  o.segment[0] = 0.5 * (u00 + u01);
  o.segment[1] = 0.5 * (v00 + v01);
  o.segment[2] = 0.5 * (u10 + u11);
  o.segment[3] = 0.5 * (v10 + v11);
  // No stadium when an end reaches behind the camera or projects absurdly large (an end grazing
  // the camera plane): the rectangle alone bounds those.
  const T rmax = r0 > r1 ? r0 : r1;
  o.radius = (in_front & (rmax < 1e6)) ? (rmax * (1.0 + 1e-5) + 1e-2) : -one;
  // Rectangle.
  constexpr double kSlack = 1e-3;
  const T x0 = Ops::ceil(u0 - kSlack), x1 = Ops::floor(u1 + kSlack);
  const T y0 = Ops::ceil(v0 - kSlack), y1 = Ops::floor(v1 + kSlack);
  const T wmax = T{} + static_cast<double>(cam.width - 1);
  const T hmax = T{} + static_cast<double>(cam.height - 1);
  const auto outside =
      (x1 < zero) | (y1 < zero) | (x0 > wmax) | (y0 > hmax) | (x1 < x0) | (y1 < y0);
  const auto empty = (in_front & outside) | hidden;
  const auto clampv = [&](const T& v, const T& hi) {
    return (v > zero) ? ((v > hi) ? hi : v) : zero;
  };
  o.x0 = empty ? zero : (full ? zero : clampv(x0, wmax));
  o.y0 = empty ? zero : (full ? zero : clampv(y0, hmax));
  o.x1 = empty ? -one : (full ? wmax : clampv(x1, wmax));
  o.y1 = empty ? -one : (full ? hmax : clampv(y1, hmax));
  const T half_w = T{} + static_cast<double>(cam.width / 2);
  const T half_h = T{} + static_cast<double>(cam.height / 2);
  o.ox = (o.x1 >= o.x0) ? Ops::floor((o.x0 + o.x1) * 0.5) : half_w;
  o.oy = (o.y1 >= o.y0) ? Ops::floor((o.y0 + o.y1) * 0.5) : half_h;
  // Linear forms, M = S⁻¹ Rᵀ with S = diag(rx, ry, 1).
  const T dx0 = (o.ox - cam.cx) * cam.inv_fx, dy0 = (o.oy - cam.cy) * cam.inv_fy;
  o.z0 = Ops::roundToFloat(t[2] + 0.5 * len * ax[2][2]);
  const T inv_scale[3] = {one / rx, one / ry, one / one};
  T e[3];
  for (int i = 0; i < 3; ++i) {
    const T mx = ax[i][0] * inv_scale[i], my = ax[i][1] * inv_scale[i],
            mz = ax[i][2] * inv_scale[i];
    o.w0[i] = mx * dx0 + my * dy0 + mz;
    o.wu[i] = mx * cam.inv_fx;
    o.wv[i] = my * cam.inv_fy;
    e[i] = mx * t[0] + my * t[1] + mz * t[2];
    o.q0[i] = o.z0 * o.w0[i] - e[i];
    o.qu[i] = o.z0 * o.wu[i];
    o.qv[i] = o.z0 * o.wv[i];
  }
  o.k = (taper - 1.0) / len;
  // The camera is at y = −e in the scaled local frame; outside the double cone when
  // y_x² + y_y² > (1 + k·y_z)² (a margin keeps rounding from deciding).
  const T g = one - o.k * e[2];
  const T f = e[0] * e[0] + e[1] * e[1] - g * g;
  o.outside = f > 1e-6 * (e[0] * e[0] + e[1] * e[1] + g * g) ? one : zero;
  o.len = len;
  o.taper2 = t2;
}

inline void storeCylinder(render::PreparedPrimitive* out, bool caps, const double v[35]) {
  // v: x0 y0 x1 y1 ox oy z0, w0[3] wu[3] wv[3] q0[3] qu[3] qv[3], segment[4] radius, k len
  // taper2 outside
  out->type = 1;
  // 1: intersect the caps; 2: caps inside other primitives and the camera outside the double
  // cone, so only the nearer side root can be the visible surface; 0: caps inside otherwise.
  out->caps = caps ? 1 : (v[33] > 0.5 ? 2 : 0);
  out->rect = {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
               static_cast<int>(v[3])};
  out->ox = static_cast<int>(v[4]);
  out->oy = static_cast<int>(v[5]);
  out->z0 = static_cast<float>(v[6]);
  for (int i = 0; i < 3; ++i) {
    out->w0[i] = static_cast<float>(v[7 + i]);
    out->wu[i] = static_cast<float>(v[10 + i]);
    out->wv[i] = static_cast<float>(v[13 + i]);
    out->q0[i] = static_cast<float>(v[16 + i]);
    out->qu[i] = static_cast<float>(v[19 + i]);
    out->qv[i] = static_cast<float>(v[22 + i]);
  }
  for (int i = 0; i < 4; ++i) out->segment[i] = static_cast<float>(v[25 + i]);
  out->radius = static_cast<float>(v[29]);
  out->k = static_cast<float>(v[30]);
  out->len = static_cast<float>(v[31]);
  out->taper2 = static_cast<float>(v[32]);
}

template <class T, class Get>
void flattenCylinder(const CylinderSetup<T>& o, Get get, double v[35]) {
  v[0] = get(o.x0);
  v[1] = get(o.y0);
  v[2] = get(o.x1);
  v[3] = get(o.y1);
  v[4] = get(o.ox);
  v[5] = get(o.oy);
  v[6] = get(o.z0);
  for (int i = 0; i < 3; ++i) {
    v[7 + i] = get(o.w0[i]);
    v[10 + i] = get(o.wu[i]);
    v[13 + i] = get(o.wv[i]);
    v[16 + i] = get(o.q0[i]);
    v[19 + i] = get(o.qu[i]);
    v[22 + i] = get(o.qv[i]);
  }
  for (int i = 0; i < 4; ++i) v[25 + i] = get(o.segment[i]);
  v[29] = get(o.radius);
  v[30] = get(o.k);
  v[31] = get(o.len);
  v[32] = get(o.taper2);
  v[33] = get(o.outside);
}

void prepareCylinder(const PrimitiveInstance& inst, const render::KernelCamera& cam,
                     render::PreparedPrimitive* out) {
  double ax[3][3];
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) ax[j][i] = static_cast<double>(inst.rotation[3 * j + i]);
  }
  const double t[3] = {static_cast<double>(inst.translation[0]),
                       static_cast<double>(inst.translation[1]),
                       static_cast<double>(inst.translation[2])};
  CylinderSetup<double> o;
  cylinderSetup<double, ScalarOps>(
      ax, t, static_cast<double>(inst.dims[0]), static_cast<double>(inst.dims[1]),
      static_cast<double>(inst.dims[2]), static_cast<double>(inst.dims[3]), cam, o);
  double v[35];
  flattenCylinder(
      o, [](double x) { return x; }, v);
  storeCylinder(out, (inst.flags & kPrimitiveCapsInside) == 0, v);
}

void preparePrimitiveImpl(const PrimitiveInstance& inst, const render::KernelCamera& cam,
                          render::PreparedPrimitive* out) {
  if (isSphere(inst)) {
    prepareSphere(inst, cam, out);
    return;
  }
  if (inst.type == PrimitiveType::kCylinder) {
    prepareCylinder(inst, cam, out);
    return;
  }
  // Columns of the rotation (local axes in the camera frame) and the origin, in double.
  double ax[3][3];
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) ax[j][i] = static_cast<double>(inst.rotation[3 * j + i]);
  }
  const double t[3] = {static_cast<double>(inst.translation[0]),
                       static_cast<double>(inst.translation[1]),
                       static_cast<double>(inst.translation[2])};
  const double scale[3] = {static_cast<double>(inst.dims[0]), static_cast<double>(inst.dims[1]),
                           static_cast<double>(inst.dims[2])};

  // Only ellipsoids with unequal semi-axes get here (spheres and cylinders above).
  Bounds b;
  Form g{0, 0, 0, 0, 0};
  for (int j = 0; j < 3; ++j) addAxis(g, ax[j], scale[j] * scale[j]);
  addSet(b, t, g, cam);
  const double zref = t[2];  // reference depth: the centre's
  out->type = 0;
  out->caps = 0;
  out->k = out->len = out->taper2 = 0.0F;
  out->radius = -1.0F;  // no stadium

  const int w = cam.width, h = cam.height;
  if (!b.visible) {
    out->rect = {0, 0, -1, -1};
  } else if (b.whole) {
    out->rect = {0, 0, w - 1, h - 1};
  } else {
    constexpr double kSlack = 1e-3;  // px, against rounding at exact tangency
    const double x0 = __builtin_ceil(b.u0 - kSlack), x1 = __builtin_floor(b.u1 + kSlack);
    const double y0 = __builtin_ceil(b.v0 - kSlack), y1 = __builtin_floor(b.v1 + kSlack);
    if (x1 < 0.0 || y1 < 0.0 || x0 > w - 1 || y0 > h - 1 || x1 < x0 || y1 < y0) {
      out->rect = {0, 0, -1, -1};
    } else {
      out->rect = {clampToInt(x0, 0, w - 1), clampToInt(y0, 0, h - 1), clampToInt(x1, 0, w - 1),
                   clampToInt(y1, 0, h - 1)};
    }
  }

  // Origin of the linear forms: the rectangle's centre (the image centre when culled away),
  // which keeps every term of the per-pixel arithmetic small.
  const render::PixelRect& rc = out->rect;
  out->ox = rc.x1 >= rc.x0 ? (rc.x0 + rc.x1) / 2 : w / 2;
  out->oy = rc.y1 >= rc.y0 ? (rc.y0 + rc.y1) / 2 : h / 2;

  // World → scaled local: y = M (X − t), M = S⁻¹ Rᵀ (row i = local axis i / s_i). The ray
  // d(u, v) = ((u − cx)/fx, (v − cy)/fy, 1) gives w = M d, linear in the pixel offset.
  const double ifx = cam.inv_fx, ify = cam.inv_fy;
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

}  // namespace
