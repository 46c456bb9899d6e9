// Turning posed primitive instances into ray-casting coefficients for one camera: the common
// front end of the CPU and reference backends.
#pragma once

#include <handtrack/camera.hpp>
#include <handtrack/primitive.hpp>

#include "render/render_types.hpp"

namespace handtrack::render {

/// Fills `out` for `instance` seen by `camera`; out->rect is the exact screen rectangle of the
/// primitive's silhouette (expanded by 1e-3 px against rounding) clipped to the image, empty
/// when the primitive is outside the view or entirely behind the camera. Throws
/// InvalidArgument for an instance with non-finite or non-positive dimensions.
void preparePrimitive(const PrimitiveInstance& instance, const CameraIntrinsics& camera,
                      PreparedPrimitive* out);

/// The camera in the plain form the kernels take.
KernelCamera kernelCamera(const CameraIntrinsics& camera);

/// Validates one instance (type, finite transform, positive dimensions, taper > 0).
void validateInstance(const PrimitiveInstance& p, std::size_t index);

/// The argument checks every backend's renderDepth() makes: a valid camera, non-null buffers,
/// valid instances. Throws InvalidArgument naming the problem.
void validateRenderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* prims,
                         std::size_t count, const float* depth_out);

}  // namespace handtrack::render
