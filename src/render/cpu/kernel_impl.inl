// The pixel kernels of the CPU renderer, written once with GCC/Clang vector extensions and
// compiled once per instruction set: the including file defines HT_ISA (namespace) and
// HT_LANES (floats per vector) and is compiled with the matching -m flags.
//
// Everything here lives in handtrack::cpu::HT_ISA (and an anonymous namespace inside it) so no
// symbol compiled for one instruction set can be picked by the linker for another.
//
// The per-pixel arithmetic must stay operation-for-operation identical to the scalar reference
// backend (src/render/reference/): the library is compiled with -ffp-contract=off, so both
// round the same IEEE operations in the same order and agree bit for bit on every pixel.

#include <immintrin.h>

#include <cstdint>

#include "render/cpu/kernel.hpp"

#ifndef HT_ISA
#error "HT_ISA must name the instruction set namespace"
#endif

namespace handtrack::cpu::HT_ISA {
namespace {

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

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's _mm512_sqrt_ps passes an undefined pass-through operand and warns about it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
inline F vsqrt(F v) {
#if HT_LANES == 16
  return _mm512_sqrt_ps(v);
#elif HT_LANES == 8
  return _mm256_sqrt_ps(v);
#else
  return _mm_sqrt_ps(v);
#endif
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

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

void ellipsoidRows(const PreparedPrimitive& p, PixelRect r, float* zbuf, int stride) {
  const F lane = iota();
  const F wu0 = splat(p.wu[0]), wu1 = splat(p.wu[1]), wu2 = splat(p.wu[2]);
  const F qu0 = splat(p.qu[0]), qu1 = splat(p.qu[1]), qu2 = splat(p.qu[2]);
  const F one = splat(1.0F), zero = splat(0.0F), z0 = splat(p.z0);
  const F last = splat(static_cast<float>(r.x1 - p.ox));
  for (int y = r.y0; y <= r.y1; ++y) {
    const float fv = static_cast<float>(y - p.oy);
    const F wr0 = splat(p.w0[0] + fv * p.wv[0]), wr1 = splat(p.w0[1] + fv * p.wv[1]),
            wr2 = splat(p.w0[2] + fv * p.wv[2]);
    const F qr0 = splat(p.q0[0] + fv * p.qv[0]), qr1 = splat(p.q0[1] + fv * p.qv[1]),
            qr2 = splat(p.q0[2] + fv * p.qv[2]);
    float* row = zbuf + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = r.x0; x <= r.x1; x += L) {
      const F fu = lane + static_cast<float>(x - p.ox);
      const F wx = wr0 + fu * wu0, wy = wr1 + fu * wu1, wz = wr2 + fu * wu2;
      const F qx = qr0 + fu * qu0, qy = qr1 + fu * qu1, qz = qr2 + fu * qu2;
      const F a = (wx * wx + wy * wy) + wz * wz;
      const F b = (qx * wx + qy * wy) + qz * wz;
      const F c = ((qx * qx + qy * qy) + qz * qz) - one;
      const F disc = b * b - a * c;
      const I hit = disc >= zero;
      const F s = vsqrt(select(hit, disc, zero));
      const F z = z0 + (-b - s) / a;
      const F old = load(row + x);
      const I take = hit & (fu <= last) & (z > zero) & (z < old);
      store(row + x, select(take, z, old));
    }
  }
}

void cylinderRows(const PreparedPrimitive& p, PixelRect r, float* zbuf, int stride) {
  const F lane = iota();
  const F wu0 = splat(p.wu[0]), wu1 = splat(p.wu[1]), wu2 = splat(p.wu[2]);
  const F qu0 = splat(p.qu[0]), qu1 = splat(p.qu[1]), qu2 = splat(p.qu[2]);
  const F one = splat(1.0F), zero = splat(0.0F), z0 = splat(p.z0);
  const F k = splat(p.k), len = splat(p.len), taper2 = splat(p.taper2);
  const F inf = splat(__builtin_inff());
  const F last = splat(static_cast<float>(r.x1 - p.ox));
  for (int y = r.y0; y <= r.y1; ++y) {
    const float fv = static_cast<float>(y - p.oy);
    const F wr0 = splat(p.w0[0] + fv * p.wv[0]), wr1 = splat(p.w0[1] + fv * p.wv[1]),
            wr2 = splat(p.w0[2] + fv * p.wv[2]);
    const F qr0 = splat(p.q0[0] + fv * p.qv[0]), qr1 = splat(p.q0[1] + fv * p.qv[1]),
            qr2 = splat(p.q0[2] + fv * p.qv[2]);
    float* row = zbuf + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = r.x0; x <= r.x1; x += L) {
      const F fu = lane + static_cast<float>(x - p.ox);
      const F wx = wr0 + fu * wu0, wy = wr1 + fu * wu1, wz = wr2 + fu * wu2;
      const F qx = qr0 + fu * qu0, qy = qr1 + fu * qu1, qz = qr2 + fu * qu2;
      // Side: (qx + δwx)² + (qy + δwy)² = (g + hδ)², g = 1 + k·qz, h = k·wz.
      const F g = one + k * qz, h = k * wz;
      const F a = (wx * wx + wy * wy) - h * h;
      const F b = (qx * wx + qy * wy) - g * h;
      const F c = (qx * qx + qy * qy) - g * g;
      const F disc = b * b - a * c;
      const I real = disc >= zero;
      const F s = vsqrt(select(real, disc, zero));
      const F m = -b - withSignOf(s, b);
      const F r1 = m / a, r2 = c / m;
      const F z1 = qz + r1 * wz, z2 = qz + r2 * wz;
      F best = inf;
      best = select(real & (z1 >= zero) & (z1 <= len) & (r1 < best), r1, best);
      best = select(real & (z2 >= zero) & (z2 <= len) & (r2 < best), r2, best);
      // Caps y_z = 0 (radius 1) and y_z = len (radius² taper2).
      const F r3 = -qz / wz;
      const F x3 = qx + r3 * wx, y3 = qy + r3 * wy;
      best = select(((x3 * x3 + y3 * y3) <= one) & (r3 < best), r3, best);
      const F r4 = (len - qz) / wz;
      const F x4 = qx + r4 * wx, y4 = qy + r4 * wy;
      best = select(((x4 * x4 + y4 * y4) <= taper2) & (r4 < best), r4, best);
      const F z = z0 + best;
      const F old = load(row + x);
      const I take = (best < inf) & (fu <= last) & (z > zero) & (z < old);
      store(row + x, select(take, z, old));
    }
  }
}

void rasterizeImpl(const PreparedPrimitive* prims, int count, float* zbuf, int stride,
                   PixelRect clip) {
  for (int i = 0; i < count; ++i) {
    const PreparedPrimitive& p = prims[i];
    const PixelRect r = intersect(p.rect, clip);
    if (r.x1 < r.x0 || r.y1 < r.y0) continue;
    if (p.type == 0) {
      ellipsoidRows(p, r, zbuf, stride);
    } else {
      cylinderRows(p, r, zbuf, stride);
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
extern const KernelTable kTable = {HT_STR(HT_ISA), L, clearImpl, rasterizeImpl, compareImpl};

}  // namespace handtrack::cpu::HT_ISA
