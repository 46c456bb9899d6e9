// Reader of the NYU hand pose dataset's frames: rgb_K_N.png colour and depth_K_N.png with depth
// in millimetres packed as (green << 8) | blue, K the Kinect (1, 2, 3).
#include <filesystem>
#include <sstream>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>

#include "io/io_util.hpp"
#include "io/listed_source.hpp"

namespace handtrack::io::detail {

namespace fs = std::filesystem;

namespace {

class NyuSource final : public ListedSource {
 public:
  using ListedSource::ListedSource;

 protected:
  cv::Mat readDepth(const std::string& path, const std::string& context) const override {
    const cv::Mat packed = readImage(path, context);
    if (packed.type() != CV_8UC3) {
      throw InvalidArgument(context + ": " + path + ": depth image is " + describeType(packed) +
                            ", expected NYU's 8-bit 3-channel packing (mm = green << 8 | blue)");
    }
    cv::Mat depth(packed.size(), CV_32FC1);
    for (int r = 0; r < packed.rows; ++r) {
      const auto* in = packed.ptr<cv::Vec3b>(r);  // B, G, R as OpenCV decodes
      auto* out = depth.ptr<float>(r);
      for (int c = 0; c < packed.cols; ++c) {
        out[c] = static_cast<float>((in[c][1] << 8) | in[c][0]);
      }
    }
    return depth;
  }
};

// The dataset's own camera (its convert_uvd_to_xyz: 588.03, 587.07, 320, 240), 640 × 480.
CameraIntrinsics nyuCamera() { return CameraIntrinsics{588.03, 587.07, 320.0, 240.0, 640, 480}; }

}  // namespace

std::unique_ptr<FrameSource> openNyuSource(const std::string& directory,
                                           const FrameSourceOptions& options) {
  const fs::path dir(directory);
  const std::string kinect = std::to_string(options.nyu_kinect);
  const std::vector<NumberedFile> colors =
      listNumberedFiles(directory, "rgb_" + kinect + "_", ".png");
  if (colors.empty()) {
    throw InvalidArgument(directory + ": has no rgb_" + kinect + "_<number>.png files");
  }
  std::vector<ListedFrame> frames;
  frames.reserve(colors.size());
  for (std::size_t i = 0; i < colors.size(); ++i) {
    frames.push_back({colors[i].path,
                      (dir / ("depth_" + kinect + "_" + colors[i].digits + ".png")).string(),
                      static_cast<double>(i) / options.fps});
  }
  const std::optional<CameraIntrinsics> given = overrideCamera(options);
  const CameraIntrinsics camera = given.value_or(nyuCamera());
  std::ostringstream details;
  details << "Kinect " << kinect << "; timestamps index / fps; intrinsics "
          << describeCamera(camera) << " from " << (given ? "the options" : "the NYU defaults");
  return std::make_unique<NyuSource>(FrameFormat::kNyu, "NYU hand folder " + directory,
                                     details.str(), std::move(frames), camera);
}

}  // namespace handtrack::io::detail
