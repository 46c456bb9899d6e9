// The backend-neutral types of the renderer's shared part (prepare.hpp, observation_layout.hpp):
// a camera, pixel rectangles, primitives prepared for ray casting and the observation tile as
// the ray-casting backends (cpu/, reference/) read them.
//
// Plain data only: the CPU backend's kernels include this header in translation units compiled
// with different target flags (cpu/kernel.hpp), so nothing here may instantiate a template or
// define an inline function that another translation unit also emits (it could be linked with
// the wrong instruction set).
#pragma once

#include <cstdint>

namespace handtrack::render {

/// A pinhole camera (see CameraIntrinsics) as plain data.
struct KernelCamera {
  double fx, fy, cx, cy;
  int width, height;
  double inv_fx, inv_fy;
};

/// An inclusive pixel rectangle; empty when x1 < x0 or y1 < y0.
struct PixelRect {
  int x0, y0, x1, y1;
};

/// One primitive ready for ray casting with one camera. For pixel centre (u, v) the ray is
/// X = z·d(u, v), d = ((u − cx)/fx, (v − cy)/fy, 1); in the primitive's scaled local frame the
/// ray point is y = q + δ·w with δ = z − z0, where w and q are linear in the pixel offset
/// (i, j) = (u − ox, v − oy) from an origin pixel near the primitive (which keeps the terms
/// small and the float arithmetic accurate):
///   w = (w0 + j·wv) + i·wu,   q = (q0 + j·qv) + i·qu   (evaluated in exactly this order).
/// Ellipsoid: |y| = 1. Cylinder: y_x² + y_y² = (1 + k·y_z)², 0 ≤ y_z ≤ len, caps y_z = 0
/// (radius 1) and y_z = len (radius² taper2).
struct PreparedPrimitive {
  std::int32_t type;  // 0 ellipsoid, 1 cylinder
  /// Cylinder: 1 = intersect the end caps; 0 = they lie inside other primitives; 2 = they do
  /// and the camera is outside the infinite double cone, so the nearer side root is the only
  /// candidate (a farther one is seen only through a cap, which other primitives cover).
  std::int32_t caps;
  PixelRect rect;       // conservative screen rectangle, clipped to the image
  std::int32_t ox, oy;  // origin pixel of the linear forms
  float z0;
  float w0[3], wu[3], wv[3];
  float q0[3], qu[3], qv[3];
  float k, len, taper2;
  /// Cylinders: a stadium in pixel coordinates that contains the silhouette, the segment
  /// (segment[0], segment[1]) → (segment[2], segment[3]) thickened by `radius`; radius < 0
  /// when there is none (ellipsoids, or a primitive reaching behind the camera).
  float segment[4];
  float radius;
};

/// The observation tile laid out for ray casting: rows of `stride` floats (padded by at least
/// one vector), zeros in the padding.
struct KernelObservation {
  const float* depth;  // o_d, mm, 0 = missing
  const float* skin;   // o_s as 0.0 / 1.0
  int width, height, stride;
  float d_m, d_M;
};

}  // namespace handtrack::render
