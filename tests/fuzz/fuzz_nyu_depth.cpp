// Fuzz target: NYU's packed depth images (8-bit 3-channel PNG, mm = green << 8 | blue), as
// openFrameSource(kNyu) reads a depth-only folder: the input is depth_1_0000001.png, the
// intrinsics are of its stated size (IHDR). What reads must be a CV_32FC1 map of integer
// millimetres in [0, 65535] of that size.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using namespace handtrack::fuzz;
namespace io = handtrack::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = freshFolder("nyu");
  TempDir::write("nyu/depth_1_0000001.png", data, size);
  io::FrameSourceOptions options;
  int width = 640, height = 480;
  if (imageSize(data, size, width, height)) {
    options.camera =
        handtrack::CameraIntrinsics{40.0, 40.0, width / 2.0, height / 2.0, width, height};
  }
  ownErrorsOnly([&] {
    const auto source = io::openFrameSource(dir, io::FrameFormat::kNyu, options);
    io::RgbdFrame frame;
    if (!source->next(frame)) fail("the folder's one frame is not read");
    check(frame.color.empty(), "a depth-only NYU frame has colour");
    checkDepthMap(frame.depth, width, height, "NYU depth");
    for (int r = 0; r < frame.depth.rows; ++r) {
      for (int c = 0; c < frame.depth.cols; ++c) {
        const float v = frame.depth.at<float>(r, c);
        check(v <= 65535.0F && std::floor(v) == v, "NYU depth is not whole mm in [0, 65535]");
      }
    }
    check(!source->next(frame), "a second frame from a one-frame folder");
  });
  return 0;
}
