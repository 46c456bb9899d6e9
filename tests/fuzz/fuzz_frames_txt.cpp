// Fuzz target: frames.txt, the timestamps of an image-pair folder, as openFrameSource(kPairs)
// reads it, in each of the three layouts (colour + depth, depth_N only, numbered N images) of
// folders holding frames 0, 1 and 3 (empty image files: they are listed at open time, read only
// by next()). What opens must have the folder's three frames.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using namespace handtrack::fuzz;
namespace io = handtrack::io;

namespace {

const char* const kLayouts[] = {"colour", "depth_only", "numbered"};

// The three folders, made once.
void makeFolders() {
  static const bool made = [] {
    const std::string intrinsics =
        R"({"width": 32, "height": 24, "fx": 40, "fy": 40, "cx": 15.5, "cy": 11.5})";
    for (const char* layout : kLayouts) {
      freshFolder(layout);
      const std::string folder = std::string(layout) + "/";
      TempDir::write(folder + "intrinsics.json", intrinsics);
      for (const char* n : {"000000", "000001", "000003"}) {
        const std::string number = n;
        if (folder == "colour/") TempDir::write(folder + "color_" + number + ".png", "");
        if (folder == "numbered/") {
          TempDir::write(folder + std::to_string(std::stoi(number)) + ".png", "");
        } else {
          TempDir::write(folder + "depth_" + number + ".png", "");
        }
      }
    }
    return true;
  }();
  (void)made;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  makeFolders();
  for (const char* layout : kLayouts) {
    TempDir::write(std::string(layout) + "/frames.txt", data, size);
    const std::string dir = (TempDir::path() / layout).string();
    std::unique_ptr<io::FrameSource> source;
    if (!ownErrorsOnly([&] { source = io::openFrameSource(dir, io::FrameFormat::kPairs); })) {
      continue;
    }
    check(source->size() == std::optional<std::int64_t>(3),
          std::string(layout) + ": the folder's 3 frames are not listed");
  }
  return 0;
}
