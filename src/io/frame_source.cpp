// Format names and detection, option validation, and the factories that open a frame source or
// writer of a given format.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <system_error>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/io/frame_source.hpp>

#include "io/file_reading.hpp"
#include "io/formats.hpp"
#include "io/index_files.hpp"

namespace handtrack::io {

namespace fs = std::filesystem;

namespace {

constexpr FrameFormat kAllFormats[] = {FrameFormat::kTum, FrameFormat::kPairs, FrameFormat::kNyu,
                                       FrameFormat::kOni};

[[noreturn]] void badOption(const char* field, double value, const char* requirement) {
  std::ostringstream msg;
  msg << "FrameSourceOptions: " << field << " must be " << requirement << ", got " << value;
  throw InvalidArgument(msg.str());
}

bool hasFileStartingWith(const std::string& directory, const std::string& prefix,
                         const std::string& suffix) {
  std::error_code ec;
  fs::directory_iterator it(directory, ec);
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() >= prefix.size() + suffix.size() &&
        name.compare(0, prefix.size(), prefix) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return true;
    }
  }
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  return false;
}

bool endsWithOni(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".oni";
}

}  // namespace

FrameSource::~FrameSource() = default;
FrameWriter::~FrameWriter() = default;

FrameFormat parseFrameFormat(const std::string& name) {
  for (const FrameFormat f : kAllFormats) {
    if (name == formatName(f)) return f;
  }
  throw InvalidArgument("frame format must be one of tum, pairs, nyu, oni; got '" + name + "'");
}

std::string formatName(FrameFormat format) {
  switch (format) {
    case FrameFormat::kTum:
      return "tum";
    case FrameFormat::kPairs:
      return "pairs";
    case FrameFormat::kNyu:
      return "nyu";
    case FrameFormat::kOni:
      return "oni";
  }
  throw InvalidArgument("formatName: unknown FrameFormat value " +
                        std::to_string(static_cast<int>(format)));
}

FrameFormat detectFrameFormat(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw RuntimeError(path + ": does not exist");
  if (!fs::is_directory(path, ec)) {
    if (endsWithOni(path)) return FrameFormat::kOni;
    throw InvalidArgument(path +
                          ": cannot detect the frame format: expected a directory (TUM, pairs or "
                          "NYU layout) or an .oni file");
  }
  const fs::path dir(path);
  std::vector<FrameFormat> matches;
  const auto numbered = [&](const std::string& prefix) {
    return !detail::listNumberedFiles(path, prefix, ".png").empty() ||
           !detail::listNumberedFiles(path, prefix, ".tiff").empty();
  };
  // TUM: depth.txt, with rgb.txt or without (depth-only).
  if (detail::isFile((dir / "depth.txt").string())) matches.push_back(FrameFormat::kTum);
  // Pairs: intrinsics.json with color_N or depth_N files (depth-only), or a plain folder of
  // numbered depth images N.png / N.tiff.
  if ((detail::isFile((dir / "intrinsics.json").string()) &&
       (hasFileStartingWith(path, "color_", "") || numbered("depth_"))) ||
      numbered("")) {
    matches.push_back(FrameFormat::kPairs);
  }
  // NYU: rgb_1_N.png, or depth_1_N.png alone (depth-only).
  if (hasFileStartingWith(path, "rgb_1_", ".png") ||
      hasFileStartingWith(path, "depth_1_", ".png")) {
    matches.push_back(FrameFormat::kNyu);
  }
  if (matches.size() == 1) return matches.front();
  if (matches.empty()) {
    throw InvalidArgument(path +
                          ": cannot detect the frame format: looked for depth.txt, with or "
                          "without rgb.txt (tum), intrinsics.json with color_* or depth_<number> "
                          "files, or <number>.png / .tiff depth images (pairs), rgb_1_*.png or "
                          "depth_1_*.png files (nyu); found none");
  }
  std::string names;
  for (const FrameFormat f : matches) names += (names.empty() ? "" : ", ") + formatName(f);
  throw InvalidArgument(path + ": cannot detect the frame format: the directory matches several (" +
                        names + "); name the format explicitly");
}

bool formatAvailable(FrameFormat format) {
#ifdef HANDTRACK_HAVE_OPENNI2
  constexpr bool kHaveOpenNi2 = true;
#else
  constexpr bool kHaveOpenNi2 = false;
#endif
  return format != FrameFormat::kOni || kHaveOpenNi2;
}

void FrameSourceOptions::validate() const {
  if (camera) camera->validate();
  if (camera && !intrinsics_path.empty()) {
    throw InvalidArgument(
        "FrameSourceOptions: set at most one of camera and intrinsics_path, got both (" +
        intrinsics_path + ")");
  }
  if (!std::isfinite(tum_depth_per_metre) || tum_depth_per_metre <= 0.0) {
    badOption("tum_depth_per_metre", tum_depth_per_metre, "finite and > 0");
  }
  if (!std::isfinite(tum_max_time_difference_s) || tum_max_time_difference_s <= 0.0) {
    badOption("tum_max_time_difference_s", tum_max_time_difference_s, "finite and > 0");
  }
  if (!std::isfinite(fps) || fps <= 0.0) badOption("fps", fps, "finite and > 0");
  if (nyu_kinect < 1 || nyu_kinect > 3) badOption("nyu_kinect", nyu_kinect, "1, 2 or 3");
}

void FrameWriterOptions::validate() const {
  if (!std::isfinite(depth_unit_mm) || depth_unit_mm <= 0.0) {
    std::ostringstream msg;
    msg << "FrameWriterOptions: depth_unit_mm must be finite and > 0, got " << depth_unit_mm;
    throw InvalidArgument(msg.str());
  }
}

std::unique_ptr<FrameSource> openFrameSource(const std::string& path, FrameFormat format,
                                             const FrameSourceOptions& options) {
  options.validate();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw RuntimeError(path + ": does not exist");
  if (format == FrameFormat::kOni) {
#ifdef HANDTRACK_HAVE_OPENNI2
    if (!fs::is_regular_file(path, ec)) {
      throw InvalidArgument(path + ": an OpenNI2 recording must be an .oni file");
    }
    return detail::openOniSource(path, options);
#else
    throw RuntimeError(path +
                       ": cannot read format 'oni': libhandtrack was built without OpenNI2 "
                       "(install libopenni2-dev and rebuild with HANDTRACK_WITH_OPENNI2=ON)");
#endif
  }
  if (!fs::is_directory(path, ec)) {
    throw InvalidArgument(path + ": a " + formatName(format) + " dataset must be a directory");
  }
  switch (format) {
    case FrameFormat::kTum:
      return detail::openTumSource(path, options);
    case FrameFormat::kPairs:
      return detail::openPairsSource(path, options);
    case FrameFormat::kNyu:
      return detail::openNyuSource(path, options);
    case FrameFormat::kOni:
      break;
  }
  throw InvalidArgument("openFrameSource: unknown FrameFormat value " +
                        std::to_string(static_cast<int>(format)));
}

std::unique_ptr<FrameWriter> openFrameWriter(const std::string& directory, FrameFormat format,
                                             const CameraIntrinsics& camera,
                                             const FrameWriterOptions& options) {
  camera.validate();
  options.validate();
  if (format != FrameFormat::kTum && format != FrameFormat::kPairs) {
    throw InvalidArgument("openFrameWriter: format must be tum or pairs, got " +
                          formatName(format));
  }
  std::error_code ec;
  if (fs::exists(directory, ec)) {
    if (!fs::is_directory(directory, ec)) {
      throw InvalidArgument(directory + ": exists and is not a directory");
    }
    if (!fs::is_empty(directory, ec)) {
      throw InvalidArgument(directory +
                            ": directory is not empty; frames are only written to a new or empty "
                            "directory so that no stale frame is replayed");
    }
  } else if (!fs::create_directories(directory, ec)) {
    throw RuntimeError(directory + ": cannot create the directory: " + ec.message());
  }
  if (format == FrameFormat::kTum) return detail::openTumWriter(directory, camera);
  return detail::openPairsWriter(directory, camera, options);
}

}  // namespace handtrack::io
