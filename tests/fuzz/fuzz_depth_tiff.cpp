// Fuzz target: float TIFF depth decoding (OpenCV's TIFF decoder, then the type and value
// checks), as openFrameSource(kPairs) reads a depth-only folder: the input is depth_000000.tiff,
// the folder's intrinsics.json is of its stated size (first IFD). What reads must be a finite,
// non-negative CV_32FC1 map of that size.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using namespace handtrack::fuzz;
namespace io = handtrack::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = freshFolder("tiff");
  TempDir::write("tiff/depth_000000.tiff", data, size);
  int width = 32, height = 24;
  imageSize(data, size, width, height);
  TempDir::write("tiff/intrinsics.json", "{\"width\": " + std::to_string(width) +
                                             ", \"height\": " + std::to_string(height) +
                                             ", \"fx\": 40, \"fy\": 40, \"cx\": 0, \"cy\": 0}");
  ownErrorsOnly([&] {
    const auto source = io::openFrameSource(dir, io::FrameFormat::kPairs);
    io::RgbdFrame frame;
    if (!source->next(frame)) fail("the folder's one frame is not read");
    check(frame.color.empty(), "a depth-only folder gave colour");
    checkDepthMap(frame.depth, width, height, "TIFF depth");
  });
  return 0;
}
