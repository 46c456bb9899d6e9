// The shared reading loop of the file-based frame sources.
#include "io/listed_source.hpp"

#include <utility>

#include "io/file_reading.hpp"
#include "io/frame_checks.hpp"

namespace handtrack::io::detail {

ListedSource::ListedSource(FrameFormat format, std::string name, std::string details,
                           std::vector<ListedFrame> frames, const CameraIntrinsics& camera)
    : format_(format),
      name_(std::move(name)),
      details_(std::move(details)),
      frames_(std::move(frames)),
      camera_(camera) {}

bool ListedSource::next(RgbdFrame& frame) {
  if (next_ >= frames_.size()) return false;
  const std::size_t position = next_++;  // past this frame even if it turns out bad
  const ListedFrame& listed = frames_[position];
  const auto index = static_cast<std::int64_t>(position);
  const std::string context = frameContext(name_, index);
  // Depth-only frames (no colour path) keep an empty colour image.
  cv::Mat color;
  if (!listed.color_path.empty()) color = readColorImage(listed.color_path, context);
  cv::Mat depth = readDepth(listed.depth_path, context);
  checkGeometry(color, depth, camera_, listed.color_path, listed.depth_path, context);
  frame.index = index;
  frame.timestamp_s = listed.timestamp_s;
  frame.color = std::move(color);
  frame.depth = std::move(depth);
  frame.camera = camera_;
  frame.color_path = listed.color_path;
  frame.depth_path = listed.depth_path;
  return true;
}

std::string ListedSource::description() const {
  return name_ + " (" + std::to_string(frames_.size()) + " frames" +
         (details_.empty() ? "" : "; " + details_) + ")";
}

std::optional<std::int64_t> ListedSource::size() const {
  return static_cast<std::int64_t>(frames_.size());
}

FrameFormat ListedSource::format() const { return format_; }

}  // namespace handtrack::io::detail
