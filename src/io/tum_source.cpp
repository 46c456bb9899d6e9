// Reader of the TUM RGB-D benchmark layout: rgb.txt / depth.txt index files, colour/depth pairing
// by nearest timestamp (as TUM's associate.py), 16-bit PNG depth at a settable scale; a folder
// without rgb.txt is a depth-only recording.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>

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

struct Stamped {
  double timestamp_s = 0.0;
  std::string path;
};

// The "timestamp path" lines of an index file, timestamps strictly increasing.
std::vector<Stamped> readStampedIndex(const fs::path& directory, const std::string& file) {
  const std::string index_path = (directory / file).string();
  std::vector<Stamped> entries;
  int previous_line = 0;
  for (const IndexLine& line : readIndexFile(index_path)) {
    const std::string where = index_path + ":" + std::to_string(line.line_number);
    if (line.fields.size() != 2) {
      throw InvalidArgument(where + ": expected 'timestamp path', got " +
                            std::to_string(line.fields.size()) + " fields");
    }
    const double t = parseNumber(line.fields[0], index_path, line.line_number, "timestamp");
    if (!entries.empty() && t <= entries.back().timestamp_s) {
      std::ostringstream msg;
      msg.precision(17);
      if (t == entries.back().timestamp_s) {
        msg << where << ": duplicate timestamp " << line.fields[0] << " (also on line "
            << previous_line << ")";
      } else {
        msg << where << ": timestamps out of order: " << line.fields[0] << " after "
            << entries.back().timestamp_s << " on line " << previous_line
            << " (they must increase strictly)";
      }
      throw InvalidArgument(msg.str());
    }
    entries.push_back({t, (directory / line.fields[1]).string()});
    previous_line = line.line_number;
  }
  if (entries.empty()) throw InvalidArgument(index_path + ": lists no images");
  return entries;
}

// TUM's associate.py: all pairs closer than the tolerance, taken greedily by increasing time
// difference (ties by depth, then colour position, for determinism), each image at most once;
// the result in order of depth timestamps.
std::vector<ListedFrame> associate(const std::vector<Stamped>& depth,
                                   const std::vector<Stamped>& color, double tolerance_s) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;
  for (std::size_t d = 0; d < depth.size(); ++d) {
    const double t = depth[d].timestamp_s;
    auto it = std::lower_bound(color.begin(), color.end(), t - tolerance_s,
                               [](const Stamped& s, double v) { return s.timestamp_s < v; });
    for (; it != color.end() && it->timestamp_s <= t + tolerance_s; ++it) {
      const double difference = std::abs(it->timestamp_s - t);
      if (difference < tolerance_s) {
        candidates.emplace_back(difference, d, static_cast<std::size_t>(it - color.begin()));
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> depth_used(depth.size(), false);
  std::vector<bool> color_used(color.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  for (const auto& [difference, d, c] : candidates) {
    if (depth_used[d] || color_used[c]) continue;
    depth_used[d] = true;
    color_used[c] = true;
    matches.emplace_back(d, c);
  }
  std::sort(matches.begin(), matches.end());
  std::vector<ListedFrame> frames;
  frames.reserve(matches.size());
  for (const auto& [d, c] : matches) {
    frames.push_back({color[c].path, depth[d].path, depth[d].timestamp_s});
  }
  return frames;
}

class TumSource final : public ListedSource {
 public:
  TumSource(std::string name, std::string details, std::vector<ListedFrame> frames,
            const CameraIntrinsics& camera, double depth_per_metre)
      : ListedSource(FrameFormat::kTum, std::move(name), std::move(details), std::move(frames),
                     camera),
        mm_per_unit_(1000.0 / depth_per_metre) {}

 protected:
  cv::Mat readDepth(const std::string& path, const std::string& context) const override {
    return depthFromUnits(readImage(path, context), mm_per_unit_, path, context);
  }

 private:
  double mm_per_unit_;
};

// The ROS default the TUM site gives for its data ("we recommend to use the ROS default
// parameter set ... fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5").
CameraIntrinsics rosDefaultCamera() {
  return CameraIntrinsics{525.0, 525.0, 319.5, 239.5, 640, 480};
}

}  // namespace

// TUM: depth.txt, with rgb.txt or without (depth-only).
bool isTumFolder(const std::string& directory) {
  return isFile((fs::path(directory) / "depth.txt").string());
}

std::unique_ptr<FrameSource> openTumSource(const std::string& directory,
                                           const FrameSourceOptions& options) {
  const fs::path dir(directory);
  // Without rgb.txt the folder is a depth-only recording: every depth image is a frame.
  const bool depth_only = !isFile((dir / "rgb.txt").string());
  const std::vector<Stamped> color =
      depth_only ? std::vector<Stamped>{} : readStampedIndex(dir, "rgb.txt");
  const std::vector<Stamped> depth = readStampedIndex(dir, "depth.txt");
  std::vector<ListedFrame> frames;
  if (depth_only) {
    frames.reserve(depth.size());
    for (const Stamped& d : depth) frames.push_back({"", d.path, d.timestamp_s});
  } else {
    frames = associate(depth, color, options.tum.max_time_difference_s);
  }
  if (frames.empty()) {
    std::ostringstream msg;
    msg << directory << ": no depth image of depth.txt has a colour image of rgb.txt within "
        << options.tum.max_time_difference_s << " s";
    throw InvalidArgument(msg.str());
  }

  CameraIntrinsics camera;
  std::string camera_origin;
  const std::string json_path = (dir / "intrinsics.json").string();
  if (const auto given = overrideCamera(options)) {
    camera = *given;
    camera_origin = "the options";
  } else if (isFile(json_path)) {
    const IntrinsicsFile file = readIntrinsicsFile(json_path);
    const double expected_unit = 1000.0 / options.tum.depth_per_metre;
    if (file.depth_unit_mm &&
        std::abs(*file.depth_unit_mm - expected_unit) > 1e-9 * expected_unit) {
      std::ostringstream msg;
      msg << json_path << ": depth_unit_mm is " << *file.depth_unit_mm
          << " but tum.depth_per_metre = " << options.tum.depth_per_metre << " means "
          << expected_unit << " mm per unit; set FrameSourceOptions::tum.depth_per_metre to "
          << 1000.0 / *file.depth_unit_mm;
      throw InvalidArgument(msg.str());
    }
    camera = file.camera;
    camera_origin = json_path;
  } else {
    camera = rosDefaultCamera();
    camera_origin = "the ROS default of the TUM site";
  }

  std::ostringstream details;
  if (depth_only) {
    details << depth.size() << " depth images, no colour (no rgb.txt)";
  } else {
    details << depth.size() << " depth and " << color.size() << " colour images paired within "
            << options.tum.max_time_difference_s << " s";
  }
  details << "; depth " << options.tum.depth_per_metre << " per metre; intrinsics "
          << describeCamera(camera) << " from " << camera_origin;
  return std::make_unique<TumSource>("TUM RGB-D folder " + directory, details.str(),
                                     std::move(frames), camera, options.tum.depth_per_metre);
}

}  // namespace handtrack::io::detail
