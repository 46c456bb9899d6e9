// CameraIntrinsics: a pinhole camera without distortion, in OpenCV's conventions, and the
// region-of-interest ("tile") cameras the tracker renders hypotheses with.
//
// Frame: x right, y down, z forward (depth > 0), millimetres. Pixel (u, v) = (column, row);
// integer coordinates are pixel *centres*, so a camera-frame point X projects to
// u = fx·X/Z + cx, v = fy·Y/Z + cy and the pixel it falls in is (round(u), round(v)).
#pragma once

#include <Eigen/Core>

#include <handtrack/export.hpp>

namespace handtrack {

/// A rectangle of pixels [x, x + width) × [y, y + height) of an image.
struct RegionOfInterest {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  friend bool operator==(const RegionOfInterest& a, const RegionOfInterest& b) {
    return a.x == b.x && a.y == b.y && a.width == b.width && a.height == b.height;
  }
};

/// Threads: a plain value; its const members may be called concurrently.
struct HANDTRACK_EXPORT CameraIntrinsics {
  double fx = 0.0;  ///< focal length in pixels along x
  double fy = 0.0;  ///< focal length in pixels along y
  double cx = 0.0;  ///< principal point, pixels
  double cy = 0.0;
  int width = 0;  ///< image size, pixels
  int height = 0;

  /// A Kinect v1 / PrimeSense-like VGA depth camera: fx = fy = 575.8, principal point at the
  /// image centre (319.5, 239.5), 640 × 480; the default of the synthetic sequences.
  static CameraIntrinsics kinectV1();

  /// Throws InvalidArgument naming the field unless focal lengths are finite and > 0, the
  /// principal point finite, and the size positive.
  void validate() const;

  /// Pixel coordinates of a camera-frame point (mm); Z must be > 0 for a meaningful result.
  Eigen::Vector2d project(const Eigen::Vector3d& point_mm) const {
    return {fx * point_mm.x() / point_mm.z() + cx, fy * point_mm.y() / point_mm.z() + cy};
  }

  /// The camera-frame point (mm) at pixel (u, v) with depth z (mm).
  Eigen::Vector3d backProject(double u, double v, double depth_mm) const {
    return {(u - cx) / fx * depth_mm, (v - cy) / fy * depth_mm, depth_mm};
  }

  /// The virtual camera that sees `roi` of this camera's image resampled to tile_width ×
  /// tile_height pixels: tile pixel i spans source columns [x + i·s, x + (i + 1)·s) with
  /// s = roi.width / tile_width (likewise for rows), so a point projects to the same place in
  /// both images. Throws InvalidArgument for an empty ROI or tile.
  CameraIntrinsics tileCamera(const RegionOfInterest& roi, int tile_width, int tile_height) const;

  /// The camera of this one with the image scaled by `factor` (e.g. 0.5 for half resolution).
  CameraIntrinsics scaled(double factor) const;

  friend bool operator==(const CameraIntrinsics& a, const CameraIntrinsics& b) {
    return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.width == b.width &&
           a.height == b.height;
  }
};

}  // namespace handtrack
