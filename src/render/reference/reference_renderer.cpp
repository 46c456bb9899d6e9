// The deliberately naive reference backend: one pixel at a time, every primitive at every pixel,
// no culling, no SIMD, sums accumulated in double. Its per-pixel depth arithmetic repeats the
// kernels' operation for operation, fused multiply-adds included (kernel_impl.inl), so masks
// agree exactly with the CPU backend; what it does not share is everything that makes the CPU
// backend fast (culling rectangles, union rectangles, lanes, threads), which is what the comparison
// tests.
#include "render/reference/reference_renderer.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "render/observation_layout.hpp"
#include "render/prepare.hpp"

namespace handtrack::reference {

namespace {

using render::PreparedPrimitive;

// Nearest positive depth of one primitive at pixel (x, y), +inf if none.
float hitDepth(const PreparedPrimitive& p, int x, int y) {
  using std::fma;
  const float inf = std::numeric_limits<float>::infinity();
  const float fv = static_cast<float>(y - p.oy);
  const float fu = static_cast<float>(x - p.ox);
  const float wx = fma(fu, p.wu[0], fma(fv, p.wv[0], p.w0[0]));
  const float wy = fma(fu, p.wu[1], fma(fv, p.wv[1], p.w0[1]));
  const float wz = fma(fu, p.wu[2], fma(fv, p.wv[2], p.w0[2]));
  const float qx = fma(fu, p.qu[0], fma(fv, p.qv[0], p.q0[0]));
  const float qy = fma(fu, p.qu[1], fma(fv, p.qv[1], p.q0[1]));
  const float qz = fma(fu, p.qu[2], fma(fv, p.qv[2], p.q0[2]));
  float best = inf;
  if (p.type == 0) {
    const float a = fma(wz, wz, fma(wy, wy, wx * wx));
    const float b = fma(qz, wz, fma(qy, wy, qx * wx));
    const float c = fma(qz, qz, fma(qy, qy, fma(qx, qx, -1.0F)));
    const float disc = fma(b, b, -(a * c));
    if (!(disc >= 0.0F)) return inf;
    const float z = p.z0 + (-b - std::sqrt(disc)) / a;
    return z > 0.0F ? z : inf;
  }
  const float g = fma(p.k, qz, 1.0F), h = p.k * wz;
  const float a = fma(-h, h, fma(wy, wy, wx * wx));
  const float b = fma(-g, h, fma(qy, wy, qx * wx));
  const float c = fma(-g, g, fma(qy, qy, qx * qx));
  const float disc = fma(b, b, -(a * c));
  if (disc >= 0.0F) {
    const float s = std::sqrt(disc);
    const float m = -b - std::copysign(s, b);
    const float inv = 1.0F / (a * m);
    const float r1 = (m * m) * inv, r2 = (c * a) * inv;
    if (p.caps == 2) {
      // The camera is outside the double cone and the caps are covered: the nearer root only.
      const float rn = r1 < r2 ? r1 : r2;
      const float zn = fma(rn, wz, qz);
      if (!(zn >= 0.0F && zn <= p.len)) return inf;
      const float z = p.z0 + rn;
      return z > 0.0F ? z : inf;
    }
    const float z1 = fma(r1, wz, qz), z2 = fma(r2, wz, qz);
    if (z1 >= 0.0F && z1 <= p.len && r1 < best) best = r1;
    if (z2 >= 0.0F && z2 <= p.len && r2 < best) best = r2;
  }
  if (p.caps == 1) {
    const float iwz = 1.0F / wz;
    const float r3 = -qz * iwz;
    const float x3 = fma(r3, wx, qx), y3 = fma(r3, wy, qy);
    if (fma(y3, y3, x3 * x3) <= 1.0F && r3 < best) best = r3;
    const float r4 = (p.len - qz) * iwz;
    const float x4 = fma(r4, wx, qx), y4 = fma(r4, wy, qy);
    if (fma(y4, y4, x4 * x4) <= p.taper2 && r4 < best) best = r4;
  }
  if (!(best < inf)) return inf;
  const float z = p.z0 + best;
  return z > 0.0F ? z : inf;
}

float nearest(const std::vector<PreparedPrimitive>& prims, int x, int y) {
  float z = std::numeric_limits<float>::infinity();
  for (const auto& p : prims) {
    const float d = hitDepth(p, x, y);
    if (d < z) z = d;
  }
  return z;
}

class ReferenceRenderer final : public Renderer {
 public:
  ReferenceRenderer() : Renderer(RendererBackend::kReference) {}

 private:
  std::string doInfo() const override {
    return "reference: naive scalar ray casting, every pixel against every primitive, 1 thread";
  }

  void doSetObservation(const ObservationTile& tile, const CompareThresholds& thresholds) override {
    obs_.assign(tile, thresholds, 0);
  }

  void doScore(const PrimitiveInstance* prims, std::size_t per_hypothesis, std::size_t count,
               HypothesisSums* out) override {
    const int w = obs_.camera.width, h = obs_.camera.height;
    const float dm = obs_.thresholds.d_m, dM = obs_.thresholds.d_M;
    for (std::size_t n = 0; n < count; ++n) {
      prepare(prims + n * per_hypothesis, per_hypothesis, obs_.camera);
      double depth = 0.0;
      std::int64_t both = 0, either = 0;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(x);
          const float od = obs_.depth[i];
          const bool os = obs_.skin[i] > 0.0F;
          const float z = nearest(prepared_, x, y);
          const bool covered = z < std::numeric_limits<float>::infinity();
          const float rd = covered ? z : 0.0F;
          const float diff = std::fabs(od - rd);
          depth += static_cast<double>(diff < dM ? diff : dM);
          const bool match = covered && (od == 0.0F || diff < dm);
          both += (os && match) ? 1 : 0;
          either += (os || match) ? 1 : 0;
        }
      }
      out[n].depth_difference = depth;
      out[n].skin_and_match = both;
      out[n].skin_or_match = either;
    }
  }

  void doRenderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* prims,
                     std::size_t count, float* depth_out) override {
    prepare(prims, count, camera);
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const float z = nearest(prepared_, x, y);
        depth_out[static_cast<std::size_t>(y) * static_cast<std::size_t>(camera.width) +
                  static_cast<std::size_t>(x)] =
            z < std::numeric_limits<float>::infinity() ? z : 0.0F;
      }
    }
  }

  // The instances are valid (the base checked them).
  void prepare(const PrimitiveInstance* prims, std::size_t count, const CameraIntrinsics& cam) {
    prepared_.resize(count);
    for (std::size_t i = 0; i < count; ++i) render::preparePrimitive(prims[i], cam, &prepared_[i]);
  }

  render::PaddedObservation obs_;
  std::vector<PreparedPrimitive> prepared_;
};

}  // namespace

std::unique_ptr<Renderer> createReferenceRenderer(const RendererOptions&) {
  return std::make_unique<ReferenceRenderer>();
}

}  // namespace handtrack::reference
