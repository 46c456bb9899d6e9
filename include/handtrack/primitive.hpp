// PrimitiveInstance: one posed geometric primitive of the hand model, as every renderer
// backend consumes it.
//
// The paper (Sec. 2.2, 2.5) builds the whole hand from two unit primitives under per-instance
// transforms, which is what lets a GPU draw all hypotheses with instancing. Here an instance is
// a rigid transform (rotation + translation, camera frame, mm) plus shape dimensions:
//
//  - kEllipsoid: centred at the local origin, semi-axes dims[0..2] along local x, y, z
//    (a sphere has three equal semi-axes). dims[3] is unused (0).
//  - kCylinder: a solid truncated elliptic cone along local +z from z = 0 to z = dims[2], with
//    semi-axes (dims[0], dims[1]) at z = 0 scaled linearly to dims[3]·(dims[0], dims[1]) at
//    z = dims[2]; flat end caps. dims[3] = 1 gives an (elliptic) cylinder, dims[3] < 1 a cone.
//
// Flags: kPrimitiveCapsInside on a cylinder promises that both end caps lie inside other
// primitives of the same hypothesis (true of every cylinder of HandModel: a finger cone ends in
// joint spheres of its own end radii, the palm cylinder in cap ellipsoids of its cross-section),
// so a renderer may skip the cap intersections without changing the nearest depth.
//
// The struct is plain data, 68 bytes, so a batch is one contiguous array.
#pragma once

#include <cstdint>

namespace handtrack {

enum class PrimitiveType : std::uint8_t { kEllipsoid = 0, kCylinder = 1 };

/// Bits of PrimitiveInstance::flags.
inline constexpr std::uint8_t kPrimitiveCapsInside = 1;

/// Which part of the hand an instance belongs to (for overlays and tests).
enum class HandPart : std::uint8_t {
  kPalm = 0,
  kThumb = 1,
  kIndex = 2,
  kMiddle = 3,
  kRing = 4,
  kPinky = 5,
};

struct PrimitiveInstance {
  /// Columns are the local x, y, z axes in the camera frame (column-major 3×3, orthonormal,
  /// determinant +1).
  float rotation[9];
  /// Local origin in the camera frame, mm.
  float translation[3];
  /// Shape dimensions in mm (dims[3] of a cylinder is the dimensionless taper); see above.
  float dims[4];
  PrimitiveType type;
  HandPart part;
  /// Index of the instance within its hand (0 .. HandModel::kNumPrimitives - 1).
  std::uint8_t index;
  /// kPrimitiveCapsInside or 0.
  std::uint8_t flags;
};

static_assert(sizeof(PrimitiveInstance) == 68,
              "PrimitiveInstance is expected to be tightly packed");

}  // namespace handtrack
