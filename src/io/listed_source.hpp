// Internal base of the file-based frame sources (TUM, pairs, NYU): a list of colour/depth file
// pairs with timestamps, read in order; each format supplies how its depth files decode.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/io/frame_source.hpp>

namespace handtrack::io::detail {

/// One frame of a file-based source, before its images are read.
struct ListedFrame {
  std::string color_path;  ///< "" for a depth-only frame (RgbdFrame::color stays empty)
  std::string depth_path;
  double timestamp_s = 0.0;
};

/// Reads ListedFrames in order: colour must be 8-bit 3-channel, depth is decoded by the format,
/// and both must have the camera's size. A frame without a colour path is depth-only: its
/// RgbdFrame::color is empty.
class ListedSource : public FrameSource {
 public:
  /// `name` names the source in messages ("TUM RGB-D folder /data/x"); `details` is appended to
  /// it in description().
  ListedSource(FrameFormat format, std::string name, std::string details,
               std::vector<ListedFrame> frames, const CameraIntrinsics& camera);

  bool next(RgbdFrame& frame) final;
  std::string description() const final;
  std::optional<std::int64_t> size() const final;
  FrameFormat format() const final;

 protected:
  /// The depth image in `path` as CV_32FC1 millimetres, values checked; throws as readImage
  /// does, with messages starting with `context`.
  virtual cv::Mat readDepth(const std::string& path, const std::string& context) const = 0;

 private:
  FrameFormat format_;
  std::string name_;
  std::string details_;
  std::vector<ListedFrame> frames_;
  CameraIntrinsics camera_;
  std::size_t next_ = 0;
};

}  // namespace handtrack::io::detail
