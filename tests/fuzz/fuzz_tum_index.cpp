// Fuzz target: the TUM RGB-D index files rgb.txt and depth.txt and their association by
// timestamp, as openFrameSource(kTum) reads them. Input: rgb.txt's text, a NUL byte, depth.txt's
// text (no NUL: depth.txt alone, a depth-only folder). What opens must list at least one frame.
// The frames' images are not read: paths in the index may name any file (fuzz_depth_png reads
// depth PNGs).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using namespace handtrack::fuzz;
namespace io = handtrack::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = freshFolder("tum");
  const std::uint8_t* end = data + size;
  const std::uint8_t* nul = std::find(data, end, std::uint8_t{0});
  if (nul == end) {
    TempDir::write("tum/depth.txt", data, size);
  } else {
    TempDir::write("tum/rgb.txt", data, static_cast<std::size_t>(nul - data));
    TempDir::write("tum/depth.txt", nul + 1, static_cast<std::size_t>(end - nul - 1));
  }
  std::unique_ptr<io::FrameSource> source;
  if (!ownErrorsOnly([&] { source = io::openFrameSource(dir, io::FrameFormat::kTum); })) return 0;
  check(source->size().has_value() && *source->size() >= 1, "a TUM source with no frames");
  check(!source->description().empty(), "no description");
  return 0;
}
