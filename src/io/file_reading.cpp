// Checked reading of files and images (file_reading.hpp).
#include "io/file_reading.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <handtrack/errors.hpp>

#include "io/frame_checks.hpp"
#include "io/png_check.hpp"

namespace handtrack::io::detail {

namespace fs = std::filesystem;

namespace {

std::vector<unsigned char> readBytes(const std::string& path, const std::string& context) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw RuntimeError(context + ": " + path + ": file does not exist");
  }
  if (!fs::is_regular_file(path, ec)) {
    throw RuntimeError(context + ": " + path + ": is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeError(context + ": " + path + ": cannot be opened for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (!in || size < 0) throw RuntimeError(context + ": " + path + ": cannot determine its size");
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != size) throw RuntimeError(context + ": " + path + ": read error");
  return bytes;
}

}  // namespace

bool isFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

cv::Mat readImage(const std::string& path, const std::string& context) {
  const std::vector<unsigned char> bytes = readBytes(path, context);
  if (bytes.empty()) throwInvalid(context, path, "the file is empty (0 bytes)");
  if (hasPngSignature(bytes)) checkPngStructure(bytes, path, context);
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throwInvalid(context, path, std::string("cannot be decoded: ") + e.what());
  }
  if (image.empty()) {
    throwInvalid(context, path,
                 "cannot be decoded as an image (corrupt, or not a format OpenCV reads)");
  }
  return image;
}

cv::Mat readColorImage(const std::string& path, const std::string& context) {
  cv::Mat image = readImage(path, context);
  if (image.type() != CV_8UC3) {
    throwInvalid(context, path,
                 "colour image is " + describeType(image) + ", expected 8-bit 3-channel (BGR)");
  }
  return image;
}

cv::Mat depthFromUnits(const cv::Mat& raw, double mm_per_unit, const std::string& path,
                       const std::string& context) {
  if (raw.type() != CV_16UC1) {
    throwInvalid(context, path,
                 "depth image is " + describeType(raw) + ", expected 16-bit 1-channel");
  }
  cv::Mat depth(raw.size(), CV_32FC1);
  for (int r = 0; r < raw.rows; ++r) {
    const auto* in = raw.ptr<std::uint16_t>(r);
    auto* out = depth.ptr<float>(r);
    for (int c = 0; c < raw.cols; ++c) {
      out[c] = static_cast<float>(static_cast<double>(in[c]) * mm_per_unit);
    }
  }
  return depth;
}

}  // namespace handtrack::io::detail
