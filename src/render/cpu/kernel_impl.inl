// The pixel kernels of the CPU renderer, written once with GCC/Clang vector extensions and
// compiled once per instruction set: the including file defines HT_ISA (namespace) and
// HT_LANES (floats per vector) and is compiled with the matching -m flags. With HT_PORTABLE 1
// (kernel_portable.cpp) no intrinsics are used: the few operations below that name x86
// instructions are written lane by lane instead, for any target GCC or Clang compiles for.
//
// Everything here lives in handtrack::cpu::HT_ISA (and an anonymous namespace inside it) so no
// symbol compiled for one instruction set can be picked by the linker for another.
//
// The per-pixel arithmetic must stay operation-for-operation identical to the scalar reference
// backend (src/render/reference/): the library is compiled with -ffp-contract=off and fuses
// multiply-adds only where written (fma here, std::fma there), so both round the same IEEE
// operations in the same order and agree bit for bit on every pixel.

#ifndef HT_PORTABLE
#define HT_PORTABLE 0
#endif

#if !HT_PORTABLE
#include <immintrin.h>
#endif

#include <cstdint>

#include "render/cpu/kernel.hpp"

#ifndef HT_ISA
#error "HT_ISA must name the instruction set namespace"
#endif

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's AVX-512 intrinsics pass undefined pass-through operands and warn about them.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace handtrack::cpu::HT_ISA {

#include "render/prepare_impl.inl"

namespace {

// Doubles per vector, for preparing spheres side by side.
constexpr int D = HT_LANES / 2;
typedef double VD __attribute__((vector_size(8 * D)));

struct VectorOps {
  static VD sqrt(VD x) {
#if HT_PORTABLE
    VD r = {};
    for (int i = 0; i < D; ++i) r[i] = __builtin_sqrt(x[i]);
    return r;
#elif HT_LANES == 16
    return _mm512_sqrt_pd(x);
#elif HT_LANES == 8
    return _mm256_sqrt_pd(x);
#else
    return _mm_sqrt_pd(x);
#endif
  }
  static VD ceil(VD x) {
    VD r = {};
    for (int i = 0; i < D; ++i) r[i] = __builtin_ceil(x[i]);
    return r;
  }
  static VD floor(VD x) {
    VD r = {};
    for (int i = 0; i < D; ++i) r[i] = __builtin_floor(x[i]);
    return r;
  }
  static VD max(VD a, VD b) { return a > b ? a : b; }
  // Explicit conversions: GCC 12 folded the element-wise double → float → double round trip
  // of a loop over 2- and 4-lane vectors into nothing, which made the narrower instruction
  // sets' preparation differ from the scalar one.
  static VD roundToFloat(VD x) {
#if HT_PORTABLE
    typedef float VF __attribute__((vector_size(4 * D)));
    return __builtin_convertvector(__builtin_convertvector(x, VF), VD);
#elif HT_LANES == 16
    return _mm512_cvtps_pd(_mm512_cvtpd_ps(x));
#elif HT_LANES == 8
    return _mm256_cvtps_pd(_mm256_cvtpd_ps(x));
#else
    return _mm_cvtps_pd(_mm_cvtpd_ps(x));
#endif
  }
};

void prepareImpl(const PrimitiveInstance* instances, int count, const KernelCamera& camera,
                 PreparedPrimitive* out) {
  // Spheres and cylinders D at a time (lane for lane the scalar templates), the few other
  // ellipsoids one by one.
  int spheres[D], cylinders[D];
  int ns = 0, nc = 0;
  auto flushSpheres = [&]() {
    VD tx = {}, ty = {}, tz = {}, r = {};
    for (int l = 0; l < D; ++l) {
      const PrimitiveInstance& p = instances[spheres[l < ns ? l : 0]];
      tx[l] = static_cast<double>(p.translation[0]);
      ty[l] = static_cast<double>(p.translation[1]);
      tz[l] = static_cast<double>(p.translation[2]);
      r[l] = static_cast<double>(p.dims[0]);
    }
    SphereSetup<VD> o;
    sphereSetup<VD, VectorOps>(tx, ty, tz, r, camera, o);
    for (int l = 0; l < ns; ++l) {
      const double w0[3] = {o.w0[0][l], o.w0[1][l], o.w0[2][l]};
      const double wu[3] = {o.wu[0][l], o.wu[1][l], o.wu[2][l]};
      const double wv[3] = {o.wv[0][l], o.wv[1][l], o.wv[2][l]};
      const double q0[3] = {o.q0[0][l], o.q0[1][l], o.q0[2][l]};
      const double qu[3] = {o.qu[0][l], o.qu[1][l], o.qu[2][l]};
      const double qv[3] = {o.qv[0][l], o.qv[1][l], o.qv[2][l]};
      storeSphere(out + spheres[l], o.x0[l], o.y0[l], o.x1[l], o.y1[l], o.ox[l], o.oy[l], o.z0[l],
                  w0, wu, wv, q0, qu, qv);
    }
    ns = 0;
  };
  auto flushCylinders = [&]() {
    VD ax[3][3], t[3], rx = {}, ry = {}, len = {}, taper = {};
    for (int l = 0; l < D; ++l) {
      const PrimitiveInstance& p = instances[cylinders[l < nc ? l : 0]];
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) ax[j][i][l] = static_cast<double>(p.rotation[3 * j + i]);
        t[j][l] = static_cast<double>(p.translation[j]);
      }
      rx[l] = static_cast<double>(p.dims[0]);
      ry[l] = static_cast<double>(p.dims[1]);
      len[l] = static_cast<double>(p.dims[2]);
      taper[l] = static_cast<double>(p.dims[3]);
    }
    CylinderSetup<VD> o;
    cylinderSetup<VD, VectorOps>(ax, t, rx, ry, len, taper, camera, o);
    for (int l = 0; l < nc; ++l) {
      double v[35];
      flattenCylinder(o, [l](const VD& x) { return x[l]; }, v);
      const PrimitiveInstance& p = instances[cylinders[l]];
      storeCylinder(out + cylinders[l], (p.flags & kPrimitiveCapsInside) == 0, v);
    }
    nc = 0;
  };
  for (int i = 0; i < count; ++i) {
    if (isSphere(instances[i])) {
      spheres[ns++] = i;
      if (ns == D) flushSpheres();
    } else if (instances[i].type == PrimitiveType::kCylinder) {
      cylinders[nc++] = i;
      if (nc == D) flushCylinders();
    } else {
      preparePrimitiveImpl(instances[i], camera, out + i);
    }
  }
  if (ns > 0) flushSpheres();
  if (nc > 0) flushCylinders();
}

constexpr int L = HT_LANES;
typedef float F __attribute__((vector_size(4 * L)));
typedef std::int32_t I __attribute__((vector_size(4 * L)));

// Broadcast. (Not `F{} + x`: 0.0 + -0.0 is +0.0, which would lose the sign bit of -0.0.)
inline F splat(float x) {
  F v;
  for (int i = 0; i < L; ++i) v[i] = x;
  return v;
}

inline F load(const float* p) {
  F v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}

inline void store(float* p, F v) { __builtin_memcpy(p, &v, sizeof v); }

inline I asInt(F v) {
  I r;
  __builtin_memcpy(&r, &v, sizeof r);
  return r;
}

inline F asFloat(I v) {
  F r;
  __builtin_memcpy(&r, &v, sizeof r);
  return r;
}

inline F vsqrt(F v) {
#if HT_PORTABLE
  F r = {};
  for (int i = 0; i < L; ++i) r[i] = __builtin_sqrtf(v[i]);
  return r;
#elif HT_LANES == 16
  return _mm512_sqrt_ps(v);
#elif HT_LANES == 8
  return _mm256_sqrt_ps(v);
#else
  return _mm_sqrt_ps(v);
#endif
}


// a·b + c with a single rounding (the scalar reference uses std::fma, so both agree exactly).
inline F fma(F a, F b, F c) {
#if HT_PORTABLE
  // A fused multiply-add per lane: one instruction where the target has it (aarch64), the C
  // library's exact fmaf otherwise.
  F r = {};
  for (int i = 0; i < L; ++i) r[i] = __builtin_fmaf(a[i], b[i], c[i]);
  return r;
#elif HT_LANES == 16
  return _mm512_fmadd_ps(a, b, c);
#elif HT_LANES == 8
  return _mm256_fmadd_ps(a, b, c);
#else
  // SSE2 has no fused multiply-add. The product of two floats is exact in double, so
  // a·b + c in double rounded once to float is the fused result except when the double sum
  // lands exactly on a float rounding midpoint (double rounding, ~2⁻²⁹ of operations).
  const __m128d lo = _mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(a), _mm_cvtps_pd(b)), _mm_cvtps_pd(c));
  const __m128d hi = _mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(a, a)),
                                           _mm_cvtps_pd(_mm_movehl_ps(b, b))),
                                _mm_cvtps_pd(_mm_movehl_ps(c, c)));
  return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi));
#endif
}

inline F select(I m, F a, F b) { return m ? a : b; }

inline F iota() {
  F v = {};
  for (int i = 0; i < L; ++i) v[i] = static_cast<float>(i);
  return v;
}

// copysign(s, b) for s >= 0.
inline F withSignOf(F s, F b) {
  const I sign = asInt(splat(-0.0F));
  return asFloat(asInt(s) | (asInt(b) & sign));
}

inline F vabs(F v) {
  const I sign = asInt(splat(-0.0F));
  return asFloat(asInt(v) & ~sign);
}

inline PixelRect intersect(const PixelRect& a, const PixelRect& b) {
  return {a.x0 > b.x0 ? a.x0 : b.x0, a.y0 > b.y0 ? a.y0 : b.y0, a.x1 < b.x1 ? a.x1 : b.x1,
          a.y1 < b.y1 ? a.y1 : b.y1};
}

void clearImpl(float* zbuf, int stride, PixelRect r) {
  const float inf = __builtin_inff();
  for (int y = r.y0; y <= r.y1; ++y) {
    float* row = zbuf + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = r.x0; x <= r.x1; ++x) row[x] = inf;
  }
}

// Lanes of a vector cover a block of W = L / R columns × R rows of pixels, so that narrow
// primitives do not waste most of a wide vector. Lane i sits at column i % W, row i / W.
template <int R>
inline F laneColumn() {
  F v = {};
  for (int i = 0; i < L; ++i) v[i] = static_cast<float>(i % (L / R));
  return v;
}

template <int R>
inline F laneRow() {
  F v = {};
  for (int i = 0; i < L; ++i) v[i] = static_cast<float>(i / (L / R));
  return v;
}

// Loads/stores the block whose top-left pixel is base[0]; only rows < `rows` are touched (the
// others are neither read nor written, so a block never reaches outside the caller's rows).
// Built from row-sized loads and inserts (not through a stack buffer, which would stall on
// store forwarding).
constexpr int kMaxRows = L >= 16 ? 4 : 2;

template <int R>
inline F loadBlock(const float* base, int stride, int rows) {
  if constexpr (R == 1) {
    (void)stride;
    (void)rows;
    return load(base);
  } else {
    static_assert(R == 2 || (R == 4 && L == 16), "unsupported block shape");
#if HT_PORTABLE
    constexpr int W = L / R;
    F v;
    for (int i = 0; i < L; ++i) {
      const int y = i / W;
      v[i] = y < rows ? base[static_cast<std::ptrdiff_t>(y) * stride + i % W] : __builtin_inff();
    }
    return v;
#elif HT_LANES == 16
    if constexpr (R == 2) {
      const __m256 inf = _mm256_set1_ps(__builtin_inff());
      const __m256 hi = rows > 1 ? _mm256_loadu_ps(base + stride) : inf;
      return _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(base)), hi, 1);
    } else {
      const __m128 inf = _mm_set1_ps(__builtin_inff());
      __m512 v = _mm512_castps128_ps512(_mm_loadu_ps(base));
      v = _mm512_insertf32x4(v, rows > 1 ? _mm_loadu_ps(base + stride) : inf, 1);
      v = _mm512_insertf32x4(v, rows > 2 ? _mm_loadu_ps(base + 2 * stride) : inf, 2);
      v = _mm512_insertf32x4(v, rows > 3 ? _mm_loadu_ps(base + 3 * stride) : inf, 3);
      return v;
    }
#elif HT_LANES == 8
    const __m128 hi = rows > 1 ? _mm_loadu_ps(base + stride) : _mm_set1_ps(__builtin_inff());
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(base)), hi, 1);
#else
    const __m128 inf = _mm_set1_ps(__builtin_inff());
    const __m128 lo = _mm_loadl_pi(inf, reinterpret_cast<const __m64*>(base));
    return rows > 1 ? _mm_loadh_pi(lo, reinterpret_cast<const __m64*>(base + stride)) : lo;
#endif
  }
}

template <int R>
inline void storeBlock(float* base, int stride, int rows, F v) {
  if constexpr (R == 1) {
    (void)stride;
    (void)rows;
    store(base, v);
  } else {
#if HT_PORTABLE
    constexpr int W = L / R;
    for (int i = 0; i < L; ++i) {
      const int y = i / W;
      if (y < rows) base[static_cast<std::ptrdiff_t>(y) * stride + i % W] = v[i];
    }
#elif HT_LANES == 16
    if constexpr (R == 2) {
      _mm256_storeu_ps(base, _mm512_castps512_ps256(v));
      if (rows > 1) _mm256_storeu_ps(base + stride, _mm512_extractf32x8_ps(v, 1));
    } else {
      _mm_storeu_ps(base, _mm512_castps512_ps128(v));
      if (rows > 1) _mm_storeu_ps(base + stride, _mm512_extractf32x4_ps(v, 1));
      if (rows > 2) _mm_storeu_ps(base + 2 * stride, _mm512_extractf32x4_ps(v, 2));
      if (rows > 3) _mm_storeu_ps(base + 3 * stride, _mm512_extractf32x4_ps(v, 3));
    }
#elif HT_LANES == 8
    _mm_storeu_ps(base, _mm256_castps256_ps128(v));
    if (rows > 1) _mm_storeu_ps(base + stride, _mm256_extractf128_ps(v, 1));
#else
    _mm_storel_pi(reinterpret_cast<__m64*>(base), v);
    if (rows > 1) _mm_storeh_pi(reinterpret_cast<__m64*>(base + stride), v);
#endif
  }
}

// Nearest hit of the ray y = q + δ·w with the unit-sphere-scaled ellipsoid |y| = 1; returns δ
// and sets `hit`.
struct EllipsoidShader {
  F one, zero;
  explicit EllipsoidShader(const PreparedPrimitive&) : one(splat(1.0F)), zero(splat(0.0F)) {}
  inline F operator()(F wx, F wy, F wz, F qx, F qy, F qz, I& hit) const {
    const F a = fma(wz, wz, fma(wy, wy, wx * wx));
    const F b = fma(qz, wz, fma(qy, wy, qx * wx));
    const F c = fma(qz, qz, fma(qy, qy, fma(qx, qx, -one)));
    const F disc = fma(b, b, -(a * c));
    hit = disc >= zero;
    const F s = vsqrt(select(hit, disc, zero));
    return (-b - s) / a;
  }
};

// Nearest hit with the truncated cone y_x² + y_y² = (1 + k·y_z)², 0 <= y_z <= len, and (unless
// the instance says they lie inside other primitives, kPrimitiveCapsInside) its caps.
// Divisions per vector: the side roots share 1 / (a·m) and the caps share 1 / w_z.
template <bool kCaps, bool kNearOnly = false>
struct CylinderShader {
  F one, zero, k, len, taper2, inf;
  explicit CylinderShader(const PreparedPrimitive& p)
      : one(splat(1.0F)), zero(splat(0.0F)), k(splat(p.k)), len(splat(p.len)),
        taper2(splat(p.taper2)), inf(splat(__builtin_inff())) {}
  inline F operator()(F wx, F wy, F wz, F qx, F qy, F qz, I& hit) const {
    // Side: (qx + δwx)² + (qy + δwy)² = (g + hδ)², g = 1 + k·qz, h = k·wz.
    const F g = fma(k, qz, one), h = k * wz;
    const F a = fma(-h, h, fma(wy, wy, wx * wx));
    const F b = fma(-g, h, fma(qy, wy, qx * wx));
    const F c = fma(-g, g, fma(qy, qy, qx * qx));
    const F disc = fma(b, b, -(a * c));
    const I real = disc >= zero;
    const F s = vsqrt(select(real, disc, zero));
    // Roots m / a and c / m with m = −b − sign(b)·s (no cancellation), over one division.
    const F m = -b - withSignOf(s, b);
    const F inv = one / (a * m);
    const F r1 = (m * m) * inv, r2 = (c * a) * inv;
    F best = inf;
    if constexpr (kNearOnly) {
      const F rn = select(r1 < r2, r1, r2);
      const F zn = fma(rn, wz, qz);
      best = select(real & (zn >= zero) & (zn <= len), rn, inf);
      hit = best < inf;
      return best;
    }
    const F z1 = fma(r1, wz, qz), z2 = fma(r2, wz, qz);
    best = select(real & (z1 >= zero) & (z1 <= len) & (r1 < best), r1, best);
    best = select(real & (z2 >= zero) & (z2 <= len) & (r2 < best), r2, best);
    if constexpr (!kCaps) {
      hit = best < inf;
      return best;
    }
    // Caps y_z = 0 (radius 1) and y_z = len (radius² taper2).
    const F iwz = one / wz;
    const F r3 = -qz * iwz;
    const F x3 = fma(r3, wx, qx), y3 = fma(r3, wy, qy);
    best = select((fma(y3, y3, x3 * x3) <= one) & (r3 < best), r3, best);
    const F r4 = (len - qz) * iwz;
    const F x4 = fma(r4, wx, qx), y4 = fma(r4, wy, qy);
    best = select((fma(y4, y4, x4 * x4) <= taper2) & (r4 < best), r4, best);
    hit = best < inf;
    return best;
  }
};

// Narrows [xs, xe] to the columns where the primitive's stadium (see PreparedPrimitive) meets
// rows [ya, yb]; false if it misses them. Any stadium point p = s + e (s on the segment,
// |e| <= radius) in those rows has s_y in [ya − radius, yb + radius] and p_x within radius of
// s_x, so clipping the segment to that slab bounds the columns.
inline bool stadiumSpan(const PreparedPrimitive& p, int ya, int yb, int& xs, int& xe) {
  const float ax = p.segment[0], ay = p.segment[1], bx = p.segment[2], by = p.segment[3];
  const float lo = static_cast<float>(ya) - p.radius, hi = static_cast<float>(yb) + p.radius;
  float t0 = 0.0F, t1 = 1.0F;
  const float dy = by - ay;
  if (dy == 0.0F) {
    if (ay < lo || ay > hi) return false;
  } else {
    float ta = (lo - ay) / dy, tb = (hi - ay) / dy;
    if (ta > tb) {
      const float tmp = ta;
      ta = tb;
      tb = tmp;
    }
    t0 = ta > 0.0F ? ta : 0.0F;
    t1 = tb < 1.0F ? tb : 1.0F;
    if (t0 > t1) return false;
  }
  const float xa = ax + t0 * (bx - ax), xb = ax + t1 * (bx - ax);
  const float left = (xa < xb ? xa : xb) - p.radius, right = (xa < xb ? xb : xa) + p.radius;
  // Integer columns inside [left, right], clamped to the rectangle; compared as floats first,
  // as a stadium of a primitive grazing the camera plane can reach far beyond int range.
  const float l = __builtin_ceilf(left), rr = __builtin_floorf(right);
  if (!(l == l) || !(rr == rr)) return xs <= xe;  // NaN: no narrowing
  if (l > static_cast<float>(xe) || rr < static_cast<float>(xs)) return false;
  if (l > static_cast<float>(xs)) xs = static_cast<int>(l);
  if (rr < static_cast<float>(xe)) xe = static_cast<int>(rr);
  return xs <= xe;
}

template <int R, typename Shader>
void rasterRect(const PreparedPrimitive& p, PixelRect r, float* zbuf, int stride,
                std::int64_t* tests) {
  std::int64_t vectors = 0;
  constexpr int W = L / R;
  const Shader shade(p);
  const F col = laneColumn<R>(), row = laneRow<R>();
  const F w00 = splat(p.w0[0]), w01 = splat(p.w0[1]), w02 = splat(p.w0[2]);
  const F q00 = splat(p.q0[0]), q01 = splat(p.q0[1]), q02 = splat(p.q0[2]);
  const F wv0 = splat(p.wv[0]), wv1 = splat(p.wv[1]), wv2 = splat(p.wv[2]);
  const F qv0 = splat(p.qv[0]), qv1 = splat(p.qv[1]), qv2 = splat(p.qv[2]);
  const F wu0 = splat(p.wu[0]), wu1 = splat(p.wu[1]), wu2 = splat(p.wu[2]);
  const F qu0 = splat(p.qu[0]), qu1 = splat(p.qu[1]), qu2 = splat(p.qu[2]);
  const F zero = splat(0.0F), z0 = splat(p.z0);
  const F last_col = splat(static_cast<float>(r.x1 - p.ox));
  const F last_row = splat(static_cast<float>(r.y1 - p.oy));
  for (int y = r.y0; y <= r.y1; y += R) {
    // Per lane exactly the scalar reference's fma(i, wu, fma(j, wv, w0)).
    const F fv = row + static_cast<float>(y - p.oy);
    const I row_ok = fv <= last_row;
    const F wr0 = fma(fv, wv0, w00), wr1 = fma(fv, wv1, w01), wr2 = fma(fv, wv2, w02);
    const F qr0 = fma(fv, qv0, q00), qr1 = fma(fv, qv1, q01), qr2 = fma(fv, qv2, q02);
    const int rows = r.y1 - y + 1;
    float* line = zbuf + static_cast<std::ptrdiff_t>(y) * stride;
    int xs = r.x0, xe = r.x1;
    if (p.radius >= 0.0F && !stadiumSpan(p, y, y + R - 1, xs, xe)) continue;
    vectors += (xe - xs) / W + 1;
    for (int x = xs; x <= xe; x += W) {
      const F fu = col + static_cast<float>(x - p.ox);
      const F wx = fma(fu, wu0, wr0), wy = fma(fu, wu1, wr1), wz = fma(fu, wu2, wr2);
      const F qx = fma(fu, qu0, qr0), qy = fma(fu, qu1, qr1), qz = fma(fu, qu2, qr2);
      I hit;
      const F delta = shade(wx, wy, wz, qx, qy, qz, hit);
      const F z = z0 + delta;
      const F old = loadBlock<R>(line + x, stride, rows);
      const I take = hit & row_ok & (fu <= last_col) & (z > zero) & (z < old);
      storeBlock<R>(line + x, stride, rows, select(take, z, old));
    }
  }
  *tests += vectors * L;
}

template <typename Shader>
void rasterShape(const PreparedPrimitive& p, PixelRect r, float* zbuf, int stride,
                 std::int64_t* tests) {
  // Pick the block shape with the fewest vectors for this rectangle.
  const int w = r.x1 - r.x0 + 1, h = r.y1 - r.y0 + 1;
  const int v1 = ((w + L - 1) / L) * h;
  const int v2 = ((w + L / 2 - 1) / (L / 2)) * ((h + 1) / 2);
  const int v4 = kMaxRows >= 4 ? ((w + L / 4 - 1) / (L / 4)) * ((h + 3) / 4) : v1 + v2 + 1;
  if (v1 <= v2 && v1 <= v4) {
    rasterRect<1, Shader>(p, r, zbuf, stride, tests);
  } else if (v2 <= v4) {
    rasterRect<2, Shader>(p, r, zbuf, stride, tests);
  } else {
    if constexpr (kMaxRows >= 4) rasterRect<kMaxRows, Shader>(p, r, zbuf, stride, tests);
  }
}

void rasterizeImpl(const PreparedPrimitive* prims, int count, float* zbuf, int stride,
                   PixelRect clip, std::int64_t* tests) {
  for (int i = 0; i < count; ++i) {
    const PreparedPrimitive& p = prims[i];
    const PixelRect r = intersect(p.rect, clip);
    if (r.x1 < r.x0 || r.y1 < r.y0) continue;
    if (p.type == 0) {
      rasterShape<EllipsoidShader>(p, r, zbuf, stride, tests);
    } else if (p.caps == 2) {
      rasterShape<CylinderShader<false, true>>(p, r, zbuf, stride, tests);
    } else if (p.caps != 0) {
      rasterShape<CylinderShader<true>>(p, r, zbuf, stride, tests);
    } else {
      rasterShape<CylinderShader<false>>(p, r, zbuf, stride, tests);
    }
  }
}

void compareImpl(const float* zbuf, const KernelObservation& o, PixelRect r, CompareSums* out) {
  const F lane = iota();
  const F zero = splat(0.0F), inf = splat(__builtin_inff());
  const F dm = splat(o.d_m), dM = splat(o.d_M);
  const F last = splat(static_cast<float>(r.x1));
  F acc_depth = zero;
  I acc_and = {}, acc_or = {};
  for (int y = r.y0; y <= r.y1; ++y) {
    const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(y) * o.stride;
    for (int x = r.x0; x <= r.x1; x += L) {
      const F fu = lane + static_cast<float>(x);
      const F rd = load(zbuf + row + x);
      const F od = load(o.depth + row + x);
      const F os = load(o.skin + row + x);
      const I covered = (fu <= last) & (rd < inf);
      const F diff = vabs(od - rd);
      const F clamped = select(diff < dM, diff, dM);
      const F base = select(od < dM, od, dM);  // what an empty render scores here
      acc_depth += select(covered, clamped - base, zero);
      const I match = covered & ((od == zero) | (diff < dm));
      const I skin = os > zero;
      acc_and -= match & skin;
      acc_or -= match & ~skin;
    }
  }
  double depth = 0.0;
  std::int64_t a = 0, b = 0;
  for (int i = 0; i < L; ++i) {
    depth += static_cast<double>(acc_depth[i]);
    a += acc_and[i];
    b += acc_or[i];
  }
  out->depth_delta = depth;
  out->and_count = a;
  out->or_extra = b;
}

}  // namespace

#define HT_STR2(x) #x
#define HT_STR(x) HT_STR2(x)
extern const KernelTable kTable = {HT_STR(HT_ISA), L, prepareImpl, clearImpl, rasterizeImpl,
                                   compareImpl};

}  // namespace handtrack::cpu::HT_ISA

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
