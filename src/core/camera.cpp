#include <handtrack/camera.hpp>
#include <handtrack/errors.hpp>

#include "core/option_error.hpp"

#include <cmath>
#include <sstream>

namespace handtrack {

namespace {

[[noreturn]] void bad(const char* field, double value, const char* requirement) {
  detail::failOption("CameraIntrinsics", field, requirement, value);
}

}  // namespace

CameraIntrinsics CameraIntrinsics::kinectV1() {
  CameraIntrinsics c;
  c.fx = 575.8;
  c.fy = 575.8;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  return c;
}

void CameraIntrinsics::validate() const {
  if (!std::isfinite(fx) || fx <= 0.0) bad("fx", fx, "finite and > 0");
  if (!std::isfinite(fy) || fy <= 0.0) bad("fy", fy, "finite and > 0");
  if (!std::isfinite(cx)) bad("cx", cx, "finite");
  if (!std::isfinite(cy)) bad("cy", cy, "finite");
  if (width <= 0) bad("width", width, "> 0");
  if (height <= 0) bad("height", height, "> 0");
}

CameraIntrinsics CameraIntrinsics::tileCamera(const RegionOfInterest& roi, int tile_width,
                                              int tile_height) const {
  if (roi.width <= 0 || roi.height <= 0) {
    std::ostringstream msg;
    msg << "CameraIntrinsics::tileCamera: roi must be non-empty, got " << roi.width << "x"
        << roi.height;
    throw InvalidArgument(msg.str());
  }
  if (tile_width <= 0 || tile_height <= 0) {
    std::ostringstream msg;
    msg << "CameraIntrinsics::tileCamera: tile size must be positive, got " << tile_width << "x"
        << tile_height;
    throw InvalidArgument(msg.str());
  }
  // Source pixel centre u maps to tile coordinate (u + 0.5 − x)·s − 0.5, s = tile / roi: the
  // ROI's left edge (x − 0.5) goes to the tile's left edge (−0.5).
  const double sx = static_cast<double>(tile_width) / roi.width;
  const double sy = static_cast<double>(tile_height) / roi.height;
  CameraIntrinsics t;
  t.fx = fx * sx;
  t.fy = fy * sy;
  t.cx = (cx + 0.5 - roi.x) * sx - 0.5;
  t.cy = (cy + 0.5 - roi.y) * sy - 0.5;
  t.width = tile_width;
  t.height = tile_height;
  return t;
}

CameraIntrinsics CameraIntrinsics::scaled(double factor) const {
  if (!std::isfinite(factor) || factor <= 0.0) bad("scale factor", factor, "finite and > 0");
  CameraIntrinsics t = *this;
  t.fx *= factor;
  t.fy *= factor;
  t.cx = (cx + 0.5) * factor - 0.5;
  t.cy = (cy + 0.5) * factor - 0.5;
  t.width = static_cast<int>(std::lround(width * factor));
  t.height = static_cast<int>(std::lround(height * factor));
  return t;
}

}  // namespace handtrack
