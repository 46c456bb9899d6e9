// Internal: the intrinsics files the frame sources read (intrinsics_json.cpp), and the camera
// the options impose.
#pragma once

#include <optional>
#include <string>

#include <handtrack/camera.hpp>
#include <handtrack/io/frame_source.hpp>

namespace handtrack::io::detail {

/// An intrinsics JSON's contents.
struct IntrinsicsFile {
  CameraIntrinsics camera;
  std::optional<double> depth_unit_mm;  ///< absent when the file does not state one
};

/// Parses an intrinsics JSON (see readIntrinsicsJson), keeping whether a depth unit was stated.
IntrinsicsFile readIntrinsicsFile(const std::string& path);

/// The intrinsics the options impose (camera, else intrinsics_path), if any.
std::optional<CameraIntrinsics> overrideCamera(const FrameSourceOptions& options);

}  // namespace handtrack::io::detail
