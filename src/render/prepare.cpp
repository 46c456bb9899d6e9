#include "render/prepare.hpp"

#include <handtrack/errors.hpp>

#include <sstream>

namespace handtrack::render {

#include "render/prepare_impl.inl"

void validateRenderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* prims,
                         std::size_t count, const float* depth_out) {
  camera.validate();
  if (depth_out == nullptr) throw InvalidArgument("Renderer::renderDepth: depth_out is null");
  if (count > 0 && prims == nullptr) {
    throw InvalidArgument("Renderer::renderDepth: primitives is null for count " +
                          std::to_string(count));
  }
  for (std::size_t i = 0; i < count; ++i) validateInstance(prims[i], i);
}

void validateInstance(const PrimitiveInstance& p, std::size_t index) {
  // Fast path first: this runs for every instance of every hypothesis.
  float poison = 0.0F;
  for (float v : p.rotation) poison += v * 0.0F;
  for (float v : p.translation) poison += v * 0.0F;
  const bool cylinder = p.type == PrimitiveType::kCylinder;
  const bool known = cylinder || p.type == PrimitiveType::kEllipsoid;
  const bool dims_ok = p.dims[0] > 0.0F && p.dims[1] > 0.0F && p.dims[2] > 0.0F &&
                       (!cylinder || p.dims[3] > 0.0F) && p.dims[0] < 1e30F && p.dims[1] < 1e30F &&
                       p.dims[2] < 1e30F && p.dims[3] < 1e30F;
  if (poison == 0.0F && known && dims_ok) return;

  std::ostringstream msg;
  msg << "Renderer: primitive instance " << index << " ";
  if (!known) {
    msg << "has unknown type " << static_cast<int>(p.type);
  } else if (!(poison == 0.0F)) {
    msg << "has a non-finite rotation or translation";
  } else {
    msg << "has dims (" << p.dims[0] << ", " << p.dims[1] << ", " << p.dims[2] << ", " << p.dims[3]
        << "); sizes must be finite and > 0";
  }
  throw InvalidArgument(msg.str());
}

KernelCamera kernelCamera(const CameraIntrinsics& cam) {
  return {cam.fx, cam.fy, cam.cx, cam.cy, cam.width, cam.height, 1.0 / cam.fx, 1.0 / cam.fy};
}

void preparePrimitive(const PrimitiveInstance& instance, const CameraIntrinsics& camera,
                      PreparedPrimitive* out) {
  preparePrimitiveImpl(instance, kernelCamera(camera), out);
}

}  // namespace handtrack::render
