// Reader of the NYU hand pose dataset's frames: rgb_K_N.png colour and depth_K_N.png with depth
// in millimetres packed as (green << 8) | blue, K the Kinect (1, 2, 3); without rgb_K_* files a
// depth-only folder.
#include <filesystem>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>

#include "io/file_reading.hpp"
#include "io/formats.hpp"
#include "io/frame_checks.hpp"
#include "io/index_files.hpp"
#include "io/intrinsics_file.hpp"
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

// NYU: rgb_1_N.png, or depth_1_N.png alone (depth-only).
bool isNyuFolder(const std::string& directory) {
  return hasFileStartingWith(directory, "rgb_1_", ".png") ||
         hasFileStartingWith(directory, "depth_1_", ".png");
}

std::unique_ptr<FrameSource> openNyuSource(const std::string& directory,
                                           const FrameSourceOptions& options) {
  const fs::path dir(directory);
  const std::string kinect = std::to_string(options.nyu.kinect);
  const std::string source_name = "NYU hand folder " + directory;
  const std::vector<NumberedFile> colors =
      listNumberedFiles(directory, "rgb_" + kinect + "_", ".png");
  const std::vector<NumberedFile> depths =
      listNumberedFiles(directory, "depth_" + kinect + "_", ".png");
  if (colors.empty() && depths.empty()) {
    throw InvalidArgument(directory + ": has no rgb_" + kinect + "_<number>.png and no depth_" +
                          kinect + "_<number>.png files");
  }
  std::vector<ListedFrame> frames;
  if (colors.empty()) {  // depth-only: every depth image is a frame
    frames.reserve(depths.size());
    for (std::size_t i = 0; i < depths.size(); ++i) {
      frames.push_back({"", depths[i].path, static_cast<double>(i) / options.nyu.fps});
    }
  } else {
    // Every depth image needs its colour image; the first frame (over both kinds of file, in
    // frame-number order) without one is named.
    std::map<std::int64_t, const NumberedFile*> numbers;  // null = has colour
    for (const NumberedFile& f : colors) numbers[f.number] = nullptr;
    for (const NumberedFile& f : depths) numbers.emplace(f.number, &f);
    std::int64_t index = 0;
    for (const auto& [number, depth_without_colour] : numbers) {
      if (depth_without_colour != nullptr) {
        throwMissingColour(
            source_name, index, depth_without_colour->path,
            (dir / ("rgb_" + kinect + "_" + depth_without_colour->digits + ".png")).string());
      }
      ++index;
    }
    frames.reserve(colors.size());
    for (std::size_t i = 0; i < colors.size(); ++i) {
      frames.push_back({colors[i].path,
                        (dir / ("depth_" + kinect + "_" + colors[i].digits + ".png")).string(),
                        static_cast<double>(i) / options.nyu.fps});
    }
  }
  const std::optional<CameraIntrinsics> given = overrideCamera(options);
  const CameraIntrinsics camera = given.value_or(nyuCamera());
  std::ostringstream details;
  details << "Kinect " << kinect << (colors.empty() ? "; depth only" : "")
          << "; timestamps index / fps; intrinsics " << describeCamera(camera) << " from "
          << (given ? "the options" : "the NYU defaults");
  return std::make_unique<NyuSource>(FrameFormat::kNyu, source_name, details.str(),
                                     std::move(frames), camera);
}

}  // namespace handtrack::io::detail
