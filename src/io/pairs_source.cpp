// Reader of this library's image-pair folder: intrinsics.json, color_N.png, depth_N.png (16-bit,
// depth_unit_mm per unit) or depth_N.tiff (32-bit float), optional frames.txt timestamps.
#include <charconv>
#include <filesystem>
#include <map>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>

#include "io/io_util.hpp"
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
void readTimestamps(const std::string& path, std::vector<ListedFrame>& frames,
                    const std::vector<NumberedFile>& colors) {
  std::map<std::int64_t, std::size_t> position;
  for (std::size_t i = 0; i < colors.size(); ++i) position.emplace(colors[i].number, i);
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
      throw InvalidArgument(where + ": frame number '" + digits + "' has no color_" + digits +
                            ".png in the folder");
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
      throw InvalidArgument(path + ": has no timestamp for frame " + colors[i].digits + " (" +
                            colors[i].path + ")");
    }
    if (i > 0 && frames[i].timestamp_s <= frames[i - 1].timestamp_s) {
      throw InvalidArgument(path + ":" + std::to_string(line_of[i]) + ": timestamp of frame " +
                            colors[i].digits + " is not greater than that of frame " +
                            colors[i - 1].digits + " (line " + std::to_string(line_of[i - 1]) +
                            "): timestamps must increase strictly with the frame number");
    }
  }
}

}  // namespace

std::unique_ptr<FrameSource> openPairsSource(const std::string& directory,
                                             const FrameSourceOptions& options) {
  const fs::path dir(directory);
  const std::string json_path = (dir / "intrinsics.json").string();
  const IntrinsicsFile file = readIntrinsicsFile(json_path);
  const double depth_unit_mm = file.depth_unit_mm.value_or(1.0);
  const std::optional<CameraIntrinsics> given = overrideCamera(options);
  const CameraIntrinsics camera = given.value_or(file.camera);

  const std::vector<NumberedFile> colors = listNumberedFiles(directory, "color_", ".png");
  if (colors.empty()) throw InvalidArgument(directory + ": has no color_<number>.png files");
  std::vector<ListedFrame> frames;
  frames.reserve(colors.size());
  for (std::size_t i = 0; i < colors.size(); ++i) {
    const std::string png = (dir / ("depth_" + colors[i].digits + ".png")).string();
    const std::string tiff = (dir / ("depth_" + colors[i].digits + ".tiff")).string();
    if (isFile(png) && isFile(tiff)) {
      throw InvalidArgument(
          frameContext("image-pair folder " + directory, static_cast<std::int64_t>(i)) + ": both " +
          png + " and " + tiff + " exist; keep one");
    }
    frames.push_back(
        {colors[i].path, isFile(tiff) ? tiff : png, static_cast<double>(i) / options.fps});
  }
  const std::string timestamps_path = (dir / "frames.txt").string();
  const bool has_timestamps = isFile(timestamps_path);
  if (has_timestamps) readTimestamps(timestamps_path, frames, colors);

  std::ostringstream details;
  details << "depth unit " << depth_unit_mm << " mm; timestamps "
          << (has_timestamps ? "from " + timestamps_path : "index / fps") << "; intrinsics "
          << describeCamera(camera) << " from " << (given ? "the options" : json_path);
  return std::make_unique<PairsSource>("image-pair folder " + directory, details.str(),
                                       std::move(frames), camera, depth_unit_mm);
}

}  // namespace handtrack::io::detail
