// Reader of this library's image-pair folder: intrinsics.json, color_N.png, depth_N.png (16-bit,
// depth_unit_mm per unit) or depth_N.tiff (32-bit float), optional frames.txt timestamps; without
// colour files a depth-only folder (depth_N files, or plain numbered N.png / N.tiff files).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>

#include "io/file_reading.hpp"
#include "io/formats.hpp"
#include "io/frame_checks.hpp"
#include "io/index_files.hpp"
#include "io/intrinsics_file.hpp"
#include "io/listed_source.hpp"

namespace handtrack::io::detail {

namespace fs = std::filesystem;

namespace {

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

class PairsSource final : public ListedSource {
 public:
  PairsSource(std::string name, std::string details, std::vector<ListedFrame> frames,
              const CameraIntrinsics& camera, double depth_unit_mm)
      : ListedSource(FrameFormat::kPairs, std::move(name), std::move(details), std::move(frames),
                     camera),
        depth_unit_mm_(depth_unit_mm) {}

 protected:
  cv::Mat readDepth(const std::string& path, const std::string& context) const override {
    cv::Mat raw = readImage(path, context);
    if (!endsWith(path, ".tiff")) return depthFromUnits(raw, depth_unit_mm_, path, context);
    if (raw.type() != CV_32FC1) {
      throw InvalidArgument(context + ": " + path + ": float depth image is " + describeType(raw) +
                            ", expected 32-bit float 1-channel");
    }
    checkDepthValues(raw, path, context);
    if (depth_unit_mm_ != 1.0) raw *= depth_unit_mm_;
    return raw;
  }

 private:
  double depth_unit_mm_;
};

// frames.txt: one "number timestamp_s" line per frame, timestamps increasing with the number.
// `files` are the files that define the frames (colour, or depth for a depth-only folder);
// `expected(digits)` names the file a listed number lacks, for the message.
template <typename Expected>
void readTimestamps(const std::string& path, std::vector<ListedFrame>& frames,
                    const std::vector<NumberedFile>& files, Expected&& expected) {
  std::map<std::int64_t, std::size_t> position;
  for (std::size_t i = 0; i < files.size(); ++i) position.emplace(files[i].number, i);
  std::vector<int> line_of(frames.size(), 0);
  for (const IndexLine& line : readIndexFile(path)) {
    const std::string where = path + ":" + std::to_string(line.line_number);
    if (line.fields.size() != 2) {
      throw InvalidArgument(where + ": expected 'frame_number timestamp_s', got " +
                            std::to_string(line.fields.size()) + " fields");
    }
    const std::string& digits = line.fields[0];
    std::int64_t number = -1;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), number);
    const bool parsed = ec == std::errc() && end == digits.data() + digits.size() && number >= 0;
    const auto it = parsed ? position.find(number) : position.end();
    if (it == position.end()) {
      throw InvalidArgument(where + ": frame number '" + digits + "' has no " + expected(digits) +
                            " in the folder");
    }
    if (line_of[it->second] != 0) {
      throw InvalidArgument(where + ": frame " + digits + " is listed twice (also on line " +
                            std::to_string(line_of[it->second]) + ")");
    }
    line_of[it->second] = line.line_number;
    frames[it->second].timestamp_s =
        parseNumber(line.fields[1], path, line.line_number, "timestamp");
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (line_of[i] == 0) {
      throw InvalidArgument(path + ": has no timestamp for frame " + files[i].digits + " (" +
                            files[i].path + ")");
    }
    if (i > 0 && frames[i].timestamp_s <= frames[i - 1].timestamp_s) {
      throw InvalidArgument(path + ":" + std::to_string(line_of[i]) + ": timestamp of frame " +
                            files[i].digits + " is not greater than that of frame " +
                            files[i - 1].digits + " (line " + std::to_string(line_of[i - 1]) +
                            "): timestamps must increase strictly with the frame number");
    }
  }
}

// The depth images of a depth-only folder, <prefix>N.png (16-bit) or <prefix>N.tiff (float), one
// per frame number, in increasing number; InvalidArgument when a number has both.
std::vector<NumberedFile> listDepthFiles(const std::string& directory, const std::string& prefix,
                                         const std::string& source) {
  std::vector<NumberedFile> files = listNumberedFiles(directory, prefix, ".png");
  const std::vector<NumberedFile> tiffs = listNumberedFiles(directory, prefix, ".tiff");
  files.insert(files.end(), tiffs.begin(), tiffs.end());
  std::stable_sort(files.begin(), files.end(), [](const NumberedFile& a, const NumberedFile& b) {
    return a.number < b.number;
  });
  for (std::size_t i = 1; i < files.size(); ++i) {
    if (files[i].number == files[i - 1].number) {
      throw InvalidArgument(frameContext(source, static_cast<std::int64_t>(i - 1)) + ": both " +
                            files[i - 1].path + " and " + files[i].path + " exist; keep one");
    }
  }
  return files;
}

// How a folder's frames are laid out.
enum class Layout {
  kColour,     // color_N.png + depth_N.png / depth_N.tiff
  kDepthOnly,  // depth_N.png / depth_N.tiff, no colour
  kNumbered,   // N.png / N.tiff, depth only (a plain folder of numbered depth images)
};

}  // namespace

// Pairs: intrinsics.json with color_N or depth_N files (depth-only), or a plain folder of
// numbered depth images N.png / N.tiff.
bool isPairsFolder(const std::string& directory) {
  const auto numbered = [&](const std::string& prefix) {
    return !listNumberedFiles(directory, prefix, ".png").empty() ||
           !listNumberedFiles(directory, prefix, ".tiff").empty();
  };
  return (isFile((fs::path(directory) / "intrinsics.json").string()) &&
          (hasFileStartingWith(directory, "color_", "") || numbered("depth_"))) ||
         numbered("");
}

std::unique_ptr<FrameSource> openPairsSource(const std::string& directory,
                                             const FrameSourceOptions& options) {
  const fs::path dir(directory);
  const std::string source_name = "image-pair folder " + directory;
  const std::string json_path = (dir / "intrinsics.json").string();

  // The frames: colour files define them; without any, depth_N files; without those, N files.
  const std::vector<NumberedFile> colors = listNumberedFiles(directory, "color_", ".png");
  std::vector<NumberedFile> depths = listDepthFiles(directory, "depth_", source_name);
  Layout layout = Layout::kColour;
  if (colors.empty()) {
    layout = Layout::kDepthOnly;
    if (depths.empty()) {
      depths = listDepthFiles(directory, "", source_name);
      layout = Layout::kNumbered;
    }
    if (depths.empty()) {
      throw InvalidArgument(directory +
                            ": has no color_<number>.png files, no depth_<number>.png / .tiff "
                            "files (depth-only) and no <number>.png / .tiff depth images");
    }
  }

  std::vector<ListedFrame> frames;
  const std::vector<NumberedFile>& defining = layout == Layout::kColour ? colors : depths;
  if (layout == Layout::kColour) {
    // Every depth image must have its colour image: the first frame (in frame-number order over
    // both kinds of file) without one is named.
    std::map<std::int64_t, bool> has_colour;  // frame number -> has a colour file
    for (const NumberedFile& f : colors) has_colour[f.number] = true;
    for (const NumberedFile& f : depths) has_colour.emplace(f.number, false);
    std::int64_t index = 0;
    for (const auto& [number, coloured] : has_colour) {
      if (!coloured) {
        const auto it = std::find_if(depths.begin(), depths.end(),
                                     [n = number](const auto& f) { return f.number == n; });
        throwMissingColour(source_name, index, it->path,
                           (dir / ("color_" + it->digits + ".png")).string());
      }
      ++index;
    }
    frames.reserve(colors.size());
    for (std::size_t i = 0; i < colors.size(); ++i) {
      const std::string png = (dir / ("depth_" + colors[i].digits + ".png")).string();
      const std::string tiff = (dir / ("depth_" + colors[i].digits + ".tiff")).string();
      if (isFile(png) && isFile(tiff)) {
        throw InvalidArgument(frameContext(source_name, static_cast<std::int64_t>(i)) + ": both " +
                              png + " and " + tiff + " exist; keep one");
      }
      frames.push_back(
          {colors[i].path, isFile(tiff) ? tiff : png, static_cast<double>(i) / options.pairs.fps});
    }
  } else {
    frames.reserve(depths.size());
    for (std::size_t i = 0; i < depths.size(); ++i) {
      frames.push_back({"", depths[i].path, static_cast<double>(i) / options.pairs.fps});
    }
  }

  // Intrinsics and depth unit: the options' camera or intrinsics file, else the folder's
  // intrinsics.json (which only a folder of numbered images may lack); the depth unit of the
  // options' intrinsics file when it states one, else the folder's, else 1 mm.
  std::optional<IntrinsicsFile> given_file;
  if (!options.intrinsics_path.empty()) given_file = readIntrinsicsFile(options.intrinsics_path);
  std::optional<IntrinsicsFile> folder_file;
  if (layout != Layout::kNumbered || isFile(json_path)) {
    folder_file = readIntrinsicsFile(json_path);  // RuntimeError when missing
  } else if (!options.camera && !given_file) {
    throw InvalidArgument(
        directory + ": a folder of numbered depth images (" + depths.front().path +
        ", ...) needs intrinsics: pass an intrinsics JSON with --intrinsics FILE "
        "(FrameSourceOptions::intrinsics_path) or put an intrinsics.json in the folder, e.g. "
        "{\"width\": 640, \"height\": 480, \"fx\": ..., \"fy\": ..., \"cx\": ..., \"cy\": ..., "
        "\"depth_unit_mm\": 1}");
  }
  CameraIntrinsics camera;
  std::string camera_origin;
  if (options.camera) {
    camera = *options.camera;
    camera_origin = "the options";
  } else if (given_file) {
    camera = given_file->camera;
    camera_origin = options.intrinsics_path;
  } else {
    camera = folder_file->camera;
    camera_origin = json_path;
  }
  double depth_unit_mm = 1.0;
  std::string unit_origin = "the default";
  if (given_file && given_file->depth_unit_mm) {
    depth_unit_mm = *given_file->depth_unit_mm;
    unit_origin = options.intrinsics_path;
  } else if (folder_file && folder_file->depth_unit_mm) {
    depth_unit_mm = *folder_file->depth_unit_mm;
    unit_origin = json_path;
  }

  const std::string timestamps_path = (dir / "frames.txt").string();
  const bool has_timestamps = isFile(timestamps_path);
  if (has_timestamps) {
    readTimestamps(timestamps_path, frames, defining, [&](const std::string& digits) {
      switch (layout) {
        case Layout::kColour:
          return "color_" + digits + ".png";
        case Layout::kDepthOnly:
          return "depth_" + digits + ".png or depth_" + digits + ".tiff";
        case Layout::kNumbered:
          break;
      }
      return digits + ".png or " + digits + ".tiff";
    });
  }

  std::ostringstream details;
  details << (layout == Layout::kColour      ? "colour + depth"
              : layout == Layout::kDepthOnly ? "depth only"
                                             : "depth only, numbered images")
          << "; depth unit " << depth_unit_mm << " mm from " << unit_origin << "; timestamps "
          << (has_timestamps ? "from " + timestamps_path : "index / fps") << "; intrinsics "
          << describeCamera(camera) << " from " << camera_origin;
  return std::make_unique<PairsSource>(source_name, details.str(), std::move(frames), camera,
                                       depth_unit_mm);
}

}  // namespace handtrack::io::detail
