// Fuzz target: the OpenNI2 .oni reader, openFrameSource(kOni), through OpenNI2's own file player
// (libOniFile), on the input as take.oni: open, then up to 4 frames, until the first that
// throws (each waits up to 2 s for a frame that a broken recording never delivers). Every frame
// read must have CV_32FC1 depth, finite and >= 0, of the camera's size, and empty or 8UC3 colour of
// that size. In a build without OpenNI2 every input is a RuntimeError.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using namespace handtrack::fuzz;
namespace io = handtrack::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = TempDir::write("take.oni", data, size);
  std::unique_ptr<io::FrameSource> source;
  if (!ownErrorsOnly([&] { source = io::openFrameSource(path, io::FrameFormat::kOni); })) return 0;
  check(source->size().has_value() && *source->size() >= 1, "an .oni source with no frames");
  for (int i = 0; i < 4; ++i) {
    io::RgbdFrame frame;
    bool more = true;
    if (!ownErrorsOnly([&] { more = source->next(frame); })) break;
    if (!more) break;
    checkDepthMap(frame.depth, frame.camera.width, frame.camera.height, ".oni depth");
    check(frame.color.empty() ||
              (frame.color.type() == CV_8UC3 && frame.color.size() == frame.depth.size()),
          ".oni colour is neither empty nor 8UC3 of the depth's size");
  }
  return 0;
}
