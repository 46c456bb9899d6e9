// The messages and frame checks of the frame sources and writers (frame_checks.hpp).
#include "io/frame_checks.hpp"

#include <sstream>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>

namespace handtrack::io::detail {

void throwInvalid(const std::string& context, const std::string& path, const std::string& problem) {
  throw InvalidArgument(context + ": " + path + ": " + problem);
}

std::string frameContext(const std::string& source, std::int64_t index) {
  return source + ", frame " + std::to_string(index);
}

std::string describeType(const cv::Mat& image) {
  const char* depth = "?";
  switch (image.depth()) {
    case CV_8U:
      depth = "8-bit";
      break;
    case CV_8S:
      depth = "8-bit signed";
      break;
    case CV_16U:
      depth = "16-bit";
      break;
    case CV_16S:
      depth = "16-bit signed";
      break;
    case CV_32S:
      depth = "32-bit integer";
      break;
    case CV_32F:
      depth = "32-bit float";
      break;
    case CV_64F:
      depth = "64-bit float";
      break;
    default:
      break;
  }
  return std::string(depth) + " " + std::to_string(image.channels()) + "-channel";
}

std::string describeCamera(const CameraIntrinsics& camera) {
  std::ostringstream out;
  out << "fx=" << camera.fx << " fy=" << camera.fy << " cx=" << camera.cx << " cy=" << camera.cy
      << " " << camera.width << "x" << camera.height;
  return out.str();
}

void checkDepthValues(const cv::Mat& depth_mm, const std::string& path,
                      const std::string& context) {
  for (int r = 0; r < depth_mm.rows; ++r) {
    const auto* row = depth_mm.ptr<float>(r);
    for (int c = 0; c < depth_mm.cols; ++c) {
      const float v = row[c];
      if (!std::isfinite(v) || v < 0.0F) {
        std::ostringstream msg;
        msg << "depth must be finite and >= 0, got " << v << " at pixel (" << c << ", " << r << ")";
        throwInvalid(context, path, msg.str());
      }
    }
  }
}

void checkGeometry(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
                   const std::string& color_path, const std::string& depth_path,
                   const std::string& context) {
  if (color.empty()) {  // a depth-only frame
    if (depth.cols != camera.width || depth.rows != camera.height) {
      std::ostringstream msg;
      msg << context << ": depth " << depth_path << " is " << depth.cols << "x" << depth.rows
          << " but the intrinsics are for " << camera.width << "x" << camera.height;
      throw InvalidArgument(msg.str());
    }
    return;
  }
  if (color.size() != depth.size()) {
    std::ostringstream msg;
    msg << context << ": colour " << color_path << " is " << color.cols << "x" << color.rows
        << " but depth " << depth_path << " is " << depth.cols << "x" << depth.rows;
    throw InvalidArgument(msg.str());
  }
  if (color.cols != camera.width || color.rows != camera.height) {
    std::ostringstream msg;
    msg << context << ": images " << color_path << " and " << depth_path << " are " << color.cols
        << "x" << color.rows << " but the intrinsics are for " << camera.width << "x"
        << camera.height;
    throw InvalidArgument(msg.str());
  }
}

void throwMissingColour(const std::string& source, std::int64_t index,
                        const std::string& depth_path, const std::string& color_path) {
  throw InvalidArgument(frameContext(source, index) + ": depth image " + depth_path +
                        " has no colour image " + color_path +
                        ", but other frames of the recording have colour: a recording is either "
                        "colour + depth in every frame or depth-only (no colour at all)");
}

}  // namespace handtrack::io::detail
