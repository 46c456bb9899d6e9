// Fuzz target: 16-bit PNG depth decoding (the structural PNG check, then OpenCV's decoder, then
// units to mm), as openFrameSource(kPairs) reads a folder of numbered depth images: the input is
// 0.png, the intrinsics (given in the options) are of its stated size (IHDR), 0.25 mm per unit
// (the options' intrinsics file). What reads must be a finite, non-negative CV_32FC1 map of
// that size.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using namespace handtrack::fuzz;
namespace io = handtrack::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = freshFolder("png");
  TempDir::write("png/0.png", data, size);
  int width = 32, height = 24;
  imageSize(data, size, width, height);
  io::FrameSourceOptions options;
  options.intrinsics_path =
      TempDir::write("png_intrinsics.json", "{\"width\": " + std::to_string(width) +
                                                ", \"height\": " + std::to_string(height) +
                                                ", \"fx\": 40, \"fy\": 40, \"cx\": 0, \"cy\": 0, "
                                                "\"depth_unit_mm\": 0.25}");
  ownErrorsOnly([&] {
    const auto source = io::openFrameSource(dir, io::FrameFormat::kPairs, options);
    io::RgbdFrame frame;
    if (!source->next(frame)) fail("the folder's one frame is not read");
    check(frame.color.empty(), "a numbered depth image gave colour");
    checkDepthMap(frame.depth, width, height, "PNG depth");
  });
  return 0;
}
