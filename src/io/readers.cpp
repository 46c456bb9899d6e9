// The reader registry (readers.hpp): one row per recording format. Adding a format: its reader
// (and writer, if any) in a source file of its own, declared in formats.hpp, a FrameFormat value
// and its options struct in include/handtrack/io/frame_source.hpp, and a row here.
#include <cctype>
#include <string>

#include <handtrack/errors.hpp>

#include "io/formats.hpp"
#include "io/readers.hpp"

namespace handtrack::io::detail {

namespace {

// An OpenNI2 recording is recognised by its name in every build; it is read only in one with
// OpenNI2 (oni_source.cpp is compiled only then).
bool isOniFile(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".oni";
}

std::unique_ptr<FrameWriter> writeTum(const std::string& directory, const CameraIntrinsics& camera,
                                      const FrameWriterOptions& /*options: TUM's unit is fixed*/) {
  return openTumWriter(directory, camera);
}

#ifdef HANDTRACK_HAVE_OPENNI2
constexpr auto kOpenOni = &openOniSource;
#else
constexpr std::unique_ptr<FrameSource> (*kOpenOni)(const std::string&,
                                                   const FrameSourceOptions&) = nullptr;
#endif

}  // namespace

const std::vector<ReaderEntry>& readerRegistry() {
  static const std::vector<ReaderEntry> kReaders = {
      {FrameFormat::kTum, "tum", "TUM", RecordingKind::kDirectory,
       "depth.txt, with or without rgb.txt (tum)", &isTumFolder, &openTumSource, "",
       "a tum dataset must be a directory", &writeTum},
      {FrameFormat::kPairs, "pairs", "pairs", RecordingKind::kDirectory,
       "intrinsics.json with color_* or depth_<number> files, or <number>.png / .tiff depth "
       "images (pairs)",
       &isPairsFolder, &openPairsSource, "", "a pairs dataset must be a directory",
       &openPairsWriter},
      {FrameFormat::kNyu, "nyu", "NYU", RecordingKind::kDirectory,
       "rgb_1_*.png or depth_1_*.png files (nyu)", &isNyuFolder, &openNyuSource, "",
       "a nyu dataset must be a directory", nullptr},
      {FrameFormat::kOni, "oni", "an .oni file", RecordingKind::kFile, "", &isOniFile, kOpenOni,
       "libhandtrack was built without OpenNI2 (install libopenni2-dev and rebuild with "
       "HANDTRACK_WITH_OPENNI2=ON)",
       "an OpenNI2 recording must be an .oni file", nullptr},
  };
  return kReaders;
}

const ReaderEntry& readerEntry(FrameFormat format, const char* function) {
  for (const ReaderEntry& entry : readerRegistry()) {
    if (entry.format == format) return entry;
  }
  throw InvalidArgument(std::string(function) + ": unknown FrameFormat value " +
                        std::to_string(static_cast<int>(format)));
}

}  // namespace handtrack::io::detail
