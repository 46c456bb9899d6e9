// Internal helpers of the frame sources and writers: the start of their messages and the checks
// of a frame's images (size against the camera, depth values).
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include <handtrack/camera.hpp>

namespace handtrack::io::detail {

/// Throws InvalidArgument "<context>: <path>: <problem>", the form of every message about one
/// file of a recording.
[[noreturn]] void throwInvalid(const std::string& context, const std::string& path,
                               const std::string& problem);

/// "<source>, frame <index>": the start of every per-frame error message.
std::string frameContext(const std::string& source, std::int64_t index);

/// "8-bit 3-channel" etc. for an image's type.
std::string describeType(const cv::Mat& image);

/// "fx=525 fy=525 cx=319.5 cy=239.5 640x480".
std::string describeCamera(const CameraIntrinsics& camera);

/// InvalidArgument unless every value of the CV_32FC1 `depth_mm` (from `path`) is finite and
/// >= 0, naming the first bad pixel.
void checkDepthValues(const cv::Mat& depth_mm, const std::string& path, const std::string& context);

/// InvalidArgument unless colour and depth have the same size and that is the camera's; an empty
/// colour image (a depth-only frame) checks the depth alone.
void checkGeometry(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
                   const std::string& color_path, const std::string& depth_path,
                   const std::string& context);

/// Throws the InvalidArgument of a folder that has colour for some frames but not for frame
/// `index` (a recording is colour + depth for every frame, or depth-only): "<source>, frame
/// <index>: depth image <depth_path> has no colour image <color_path>, but other frames ...".
[[noreturn]] void throwMissingColour(const std::string& source, std::int64_t index,
                                     const std::string& depth_path, const std::string& color_path);

}  // namespace handtrack::io::detail
