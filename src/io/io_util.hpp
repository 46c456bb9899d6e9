// Internal helpers shared by the frame sources and writers: checked file and image reading,
// index-file parsing, intrinsics resolution, frame validation, and the per-format factories.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/io/frame_source.hpp>

namespace handtrack::io::detail {

/// "<source>, frame <index>": the start of every per-frame error message.
std::string frameContext(const std::string& source, std::int64_t index);

/// "8-bit 3-channel" etc. for an image's type.
std::string describeType(const cv::Mat& image);

/// "fx=525 fy=525 cx=319.5 cy=239.5 640x480".
std::string describeCamera(const CameraIntrinsics& camera);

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

/// InvalidArgument unless every value of the CV_32FC1 `depth_mm` (from `path`) is finite and
/// >= 0, naming the first bad pixel.
void checkDepthValues(const cv::Mat& depth_mm, const std::string& path, const std::string& context);

/// InvalidArgument unless colour and depth have the same size and that is the camera's; an empty
/// colour image (a depth-only frame) checks the depth alone.
void checkGeometry(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
                   const std::string& color_path, const std::string& depth_path,
                   const std::string& context);

/// One non-comment line of an index file, split at whitespace.
struct IndexLine {
  int line_number = 0;
  std::vector<std::string> fields;
};

/// The lines of an index file that are neither blank nor "#" comments. RuntimeError when the file
/// is missing or cannot be read.
std::vector<IndexLine> readIndexFile(const std::string& path);

/// `text` parsed as a finite number; InvalidArgument "<path>:<line>: <what> ..." otherwise.
double parseNumber(const std::string& text, const std::string& path, int line,
                   const std::string& what);

/// The shortest fixed-point decimal that parses back to exactly `value`.
std::string formatNumber(double value);

/// An intrinsics JSON's contents.
struct IntrinsicsFile {
  CameraIntrinsics camera;
  std::optional<double> depth_unit_mm;  ///< absent when the file does not state one
};

/// Parses an intrinsics JSON (see readIntrinsicsJson), keeping whether a depth unit was stated.
IntrinsicsFile readIntrinsicsFile(const std::string& path);

/// The intrinsics the options impose (camera, else intrinsics_path), if any.
std::optional<CameraIntrinsics> overrideCamera(const FrameSourceOptions& options);

/// A file whose name carries a frame number.
struct NumberedFile {
  std::int64_t number = 0;  ///< the number the digits spell
  std::string digits;       ///< the digits as written in the name
  std::string path;         ///< directory / name
};

/// The files in `directory` named <prefix><digits><suffix>, sorted by number. InvalidArgument
/// when two files carry the same number (e.g. 01 and 001); RuntimeError when the directory
/// cannot be listed.
std::vector<NumberedFile> listNumberedFiles(const std::string& directory, const std::string& prefix,
                                            const std::string& suffix);

/// Throws the InvalidArgument of a folder that has colour for some frames but not for frame
/// `index` (a recording is colour + depth for every frame, or depth-only): "<source>, frame
/// <index>: depth image <depth_path> has no colour image <color_path>, but other frames ...".
[[noreturn]] void throwMissingColour(const std::string& source, std::int64_t index,
                                     const std::string& depth_path, const std::string& color_path);

/// Readers of each format (path and options already validated for existence / by validate()).
std::unique_ptr<FrameSource> openTumSource(const std::string& directory,
                                           const FrameSourceOptions& options);
std::unique_ptr<FrameSource> openPairsSource(const std::string& directory,
                                             const FrameSourceOptions& options);
std::unique_ptr<FrameSource> openNyuSource(const std::string& directory,
                                           const FrameSourceOptions& options);
/// Only defined when built with OpenNI2 (HANDTRACK_HAVE_OPENNI2).
std::unique_ptr<FrameSource> openOniSource(const std::string& file,
                                           const FrameSourceOptions& options);

/// Writers of each format (camera and options already validated; directory created and empty).
std::unique_ptr<FrameWriter> openTumWriter(const std::string& directory,
                                           const CameraIntrinsics& camera);
std::unique_ptr<FrameWriter> openPairsWriter(const std::string& directory,
                                             const CameraIntrinsics& camera,
                                             const FrameWriterOptions& options);

}  // namespace handtrack::io::detail
