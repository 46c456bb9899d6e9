// Fuzz target: ObservationBuilder::build / buildFromMask on arbitrary images and depth maps.
//
// Input: a 16-byte header, then pixel data (repeated cyclically when short, zeros when empty):
//   byte 0      bits 0-1 the method (skin, depth, combined; 3 = buildFromMask), bit 2 colour
//               given, bit 3 float depth (else 16-bit), bit 4 a prior, bit 5 the prior has a
//               wrist, bit 6 a second build with the same builder (warm buffers)
//   bytes 1, 2  width, height: 1 + byte % 96 (1 x 1 to 96 x 96)
//   byte 3      focal length: 10 + 2 * byte pixels (fx = fy), principal point at the centre
//   bytes 4-9   prior position (x, y, z), int16 little-endian, mm
//   bytes 10-15 prior wrist offset from the position (x, y, z), int16, mm (its direction: the
//               offset's, pointing back to the position)
//   then        depth: 2 bytes (uint16 mm) or 4 bytes (raw float bits, NaN and all) per pixel;
//               colour: 3 bytes per pixel (BGR), or the hand mask: 1 byte per pixel
// What builds must be an observation of the camera's size that validates, with depth finite
// and >= 0 where kept, skin 0 / 1, and an ROI inside the image.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <handtrack/observation_builder.hpp>

#include "fuzz_support.hpp"

using namespace handtrack;
using namespace handtrack::fuzz;

namespace {

// The bytes after the header, read cyclically.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t next() {
    if (size_ == 0) return 0;
    const std::uint8_t b = data_[at_];
    at_ = (at_ + 1) % size_;
    return b;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

std::int16_t int16At(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
}

void checkObservation(const Observation& out, const CameraIntrinsics& camera,
                      const BuildReport& report) {
  check(out.camera == camera, "the observation's camera is not the frame's");
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
  check(out.depth.size() == pixels && out.skin.size() == pixels,
        "observation images are not of the camera's size");
  check(ownErrorsOnly([&] { out.validate(); }), "the observation does not validate");
  const RegionOfInterest& roi = out.roi;
  check(roi.x >= 0 && roi.y >= 0 && roi.width > 0 && roi.height > 0 &&
            roi.x + roi.width <= camera.width && roi.y + roi.height <= camera.height,
        "the ROI is not a non-empty part of the image");
  check(report.roi == roi, "BuildReport::roi differs from the observation's");
  std::int64_t readings = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    check(std::isfinite(out.depth[i]) && out.depth[i] >= 0.0F, "kept depth not finite and >= 0");
    check(out.skin[i] <= 1, "skin value not 0 or 1");
    if (out.depth[i] > 0.0F) ++readings;
  }
  check(report.depth_pixels == readings, "BuildReport::depth_pixels is not the kept readings");
  if (!report.hand_found) check(readings == 0, "readings kept without a hand");
  if (std::getenv("HANDTRACK_FUZZ_VERBOSE") != nullptr) {
    std::fprintf(stderr, "  %s: hand %s, %lld readings kept\n", toString(report.method),
                 report.hand_found ? "found" : "not found", static_cast<long long>(readings));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kHeader = 16;
  if (size < kHeader) return 0;
  const std::uint8_t flags = data[0];
  const int method = flags & 3;
  const bool with_color = (flags & 4) != 0;
  const bool float_depth = (flags & 8) != 0;
  const bool with_prior = (flags & 16) != 0;
  const bool with_wrist = (flags & 32) != 0;
  const bool twice = (flags & 64) != 0;
  CameraIntrinsics camera;
  camera.width = 1 + data[1] % 96;
  camera.height = 1 + data[2] % 96;
  camera.fx = camera.fy = 10.0 + 2.0 * data[3];
  camera.cx = (camera.width - 1) / 2.0;
  camera.cy = (camera.height - 1) / 2.0;
  std::optional<HandPrior> prior;
  if (with_prior) {
    const Eigen::Vector3d position(int16At(data + 4), int16At(data + 6), int16At(data + 8));
    HandPrior p(position);
    if (with_wrist) {
      const Eigen::Vector3d offset(int16At(data + 10), int16At(data + 12), int16At(data + 14));
      p.wrist_mm = position + offset;
      p.wrist_direction = offset.norm() > 0.0 ? Eigen::Vector3d(-offset.normalized()) : offset;
    }
    prior = p;
  }

  Bytes bytes(data + kHeader, size - kHeader);
  cv::Mat depth(camera.height, camera.width, float_depth ? CV_32FC1 : CV_16UC1);
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      if (float_depth) {
        std::uint8_t raw[4] = {bytes.next(), bytes.next(), bytes.next(), bytes.next()};
        float v = 0.0F;
        std::memcpy(&v, raw, sizeof v);
        depth.at<float>(r, c) = v;
      } else {
        const std::uint8_t lo = bytes.next();
        depth.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(lo | (bytes.next() << 8));
      }
    }
  }
  cv::Mat color;
  if (with_color || method == 3) {
    color.create(camera.height, camera.width, method == 3 ? CV_8UC1 : CV_8UC3);
    for (int r = 0; r < color.rows; ++r) {
      auto* row = color.ptr<std::uint8_t>(r);
      for (int c = 0; c < color.cols * color.channels(); ++c) row[c] = bytes.next();
    }
  }

  ObservationBuilderOptions options;
  options.method = method == 0   ? SegmentationMethod::kSkin
                   : method == 1 ? SegmentationMethod::kDepth
                                 : SegmentationMethod::kCombined;
  ObservationBuilder builder(options);
  for (int pass = 0; pass < (twice ? 2 : 1); ++pass) {
    Observation out;
    BuildReport report;
    const bool built = ownErrorsOnly([&] {
      if (method == 3) {
        builder.buildFromMask(color, depth, camera, out, prior, &report);
      } else {
        builder.build(color, depth, camera, out, prior, &report);
      }
    });
    if (built) checkObservation(out, camera, report);
  }
  return 0;
}
