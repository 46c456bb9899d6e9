// Internal helpers of the frame sources: checked reading of files, images decoded after a
// structural PNG check (png_check.hpp), 16-bit depth images scaled to millimetres.
#pragma once

#include <string>

#include <opencv2/core/mat.hpp>

namespace handtrack::io::detail {

/// Whether `path` names an existing regular file.
bool isFile(const std::string& path);

/// The decoded image in `path`, as stored (cv::IMREAD_UNCHANGED). Messages read
/// "<context>: <path>: <problem>": RuntimeError when the file is missing or cannot be read;
/// InvalidArgument when it is empty, a truncated or corrupt PNG (checked before decoding, so
/// libpng never sees it), or not decodable.
cv::Mat readImage(const std::string& path, const std::string& context);

/// readImage, then InvalidArgument unless the image is 8-bit 3-channel.
cv::Mat readColorImage(const std::string& path, const std::string& context);

/// A 16-bit single-channel depth image (read from `path`) scaled to float millimetres
/// (value × mm_per_unit); InvalidArgument naming the actual type otherwise.
cv::Mat depthFromUnits(const cv::Mat& raw, double mm_per_unit, const std::string& path,
                       const std::string& context);

}  // namespace handtrack::io::detail
