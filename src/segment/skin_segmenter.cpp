// The paper's skin segmentation (Sec. 2.1; include/handtrack/observation_builder.hpp, kSkin):
// skin classes → the largest seeded 8-connected blob → dilation → depth window → ROI.
//
// Cost per 640 × 480 frame is dominated by one pass of skin classification and one
// connected-component labelling over the whole image; everything after that works inside the
// bounding box of the kept blob. All scratch images are members, so a segmenter that is used
// frame after frame allocates nothing once warm.
#include <algorithm>
#include <cstddef>

#include <utility>

#include <opencv2/imgproc.hpp>

#include "segment/builtin_segmenters.hpp"

namespace handtrack::detail {

SkinSegmenter::SkinSegmenter(const ObservationBuilderOptions& options, SkinDetector detector)
    : options_(options), detector_(std::move(detector)) {
  options_.validate();
  const int r = options_.dilation_radius_px;
  kernel_ = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_8UC1);
  // A disc of radius r: every pixel whose centre is within r of the centre (cv::getStructuring-
  // Element's ellipse is not quite round for small sizes).
  for (int y = -r; y <= r; ++y) {
    for (int x = -r; x <= r; ++x) {
      if (x * x + y * y <= r * r) kernel_.at<std::uint8_t>(y + r, x + r) = 1;
    }
  }
}

std::unique_ptr<HandSegmenter> SkinSegmenter::clone() const {
  return std::make_unique<SkinSegmenter>(options_, detector_);
}

void SkinSegmenter::segment(const SegmentationFrame& frame, Observation& out, BuildReport& report) {
  // Classes 0 / 1 / 2 (below low, between, above high): the candidates are the non-zero
  // pixels, and the components holding a 2 are the skin regions (hysteresis).
  detector_.classify(frame.color, options_.skin, classes_);
  segmentCandidates(classes_, /*hysteresis=*/true, frame, out, report);
}

void SkinSegmenter::segmentCandidates(const cv::Mat& candidates, bool hysteresis,
                                      const SegmentationFrame& frame, Observation& out,
                                      BuildReport& report) {
  const CameraIntrinsics& camera = frame.camera;
  const std::optional<HandPrior>& prior = frame.prior;
  const cv::Mat& depth_mm = frame.depth_mm;
  const int w = camera.width;
  const int h = camera.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);

  BuildReport r;
  r.method = SegmentationMethod::kSkin;
  out.camera = camera;
  out.depth.assign(n, 0.0F);
  out.skin.assign(n, 0);
  out.roi = {0, 0, w, h};

  // Blobs: 8-connected components of the candidates (non-zero pixels); with hysteresis only
  // those holding a seed pixel (class 2) are skin.
  const int count =
      cv::connectedComponentsWithStats(candidates, labels_, stats_, centroids_, 8, CV_32S);
  seeded_.assign(static_cast<std::size_t>(count), hysteresis ? 0 : 1);
  if (hysteresis) {
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* c = candidates.ptr<std::uint8_t>(y);
      const int* l = labels_.ptr<int>(y);
      for (int x = 0; x < w; ++x) {
        if (c[x] == 2) seeded_[static_cast<std::size_t>(l[x])] = 1;
      }
    }
  }
  int best = 0;
  for (int label = 1; label < count; ++label) {
    if (seeded_[static_cast<std::size_t>(label)] == 0) continue;
    ++r.blobs;
    const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
    r.skin_pixels += area;
    if (best == 0 || area > stats_.at<int>(best, cv::CC_STAT_AREA)) best = label;
  }

  skin_.create(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const int* l = labels_.ptr<int>(y);
    std::uint8_t* s = skin_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) s[x] = seeded_[static_cast<std::size_t>(l[x])];
  }
  blob_.create(h, w, CV_8UC1);
  detail::zeroImage(blob_);
  dilated_.create(h, w, CV_8UC1);
  detail::zeroImage(dilated_);

  auto finish = [&] {
    r.roi = out.roi;
    report = r;
  };
  if (best == 0 || stats_.at<int>(best, cv::CC_STAT_AREA) < options_.min_blob_pixels) {
    if (best != 0) r.blob_pixels = stats_.at<int>(best, cv::CC_STAT_AREA);
    finish();
    return;
  }
  r.blob_pixels = stats_.at<int>(best, cv::CC_STAT_AREA);

  // The blob and its dilation, inside the blob's box grown by the radius.
  const int rad = options_.dilation_radius_px;
  const cv::Rect box(stats_.at<int>(best, cv::CC_STAT_LEFT), stats_.at<int>(best, cv::CC_STAT_TOP),
                     stats_.at<int>(best, cv::CC_STAT_WIDTH),
                     stats_.at<int>(best, cv::CC_STAT_HEIGHT));
  const cv::Rect grown =
      cv::Rect(box.x - rad, box.y - rad, box.width + 2 * rad, box.height + 2 * rad) &
      cv::Rect(0, 0, w, h);
  depths_.clear();
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* l = labels_.ptr<int>(y);
    const float* d = depth_mm.ptr<float>(y);
    std::uint8_t* b = blob_.ptr<std::uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (l[x] != best) continue;
      b[x] = 1;
      if (d[x] > 0.0F) depths_.push_back(d[x]);
    }
  }
  if (rad > 0) {
    cv::dilate(blob_(grown), dilated_(grown), kernel_, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(0));
  } else {
    blob_(grown).copyTo(dilated_(grown));
  }

  // The depth window's centre: the previous hand's depth, else the median of the blob's readings.
  if (prior) {
    r.reference_depth_mm = prior->position_mm.z();
  } else if (!depths_.empty()) {
    const auto mid = depths_.begin() + static_cast<std::ptrdiff_t>(depths_.size() / 2);
    std::nth_element(depths_.begin(), mid, depths_.end());
    r.reference_depth_mm = static_cast<double>(*mid);
  } else {
    finish();  // a skin blob without a single depth reading: nothing to fit
    return;
  }
  const auto lo = static_cast<float>(r.reference_depth_mm - options_.depth_window_mm);
  const auto hi = static_cast<float>(r.reference_depth_mm + options_.depth_window_mm);

  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int y = grown.y; y < grown.y + grown.height; ++y) {
    const float* d = depth_mm.ptr<float>(y);
    const std::uint8_t* b = blob_.ptr<std::uint8_t>(y);
    const std::uint8_t* g = dilated_.ptr<std::uint8_t>(y);
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = grown.x; x < grown.x + grown.width; ++x) {
      if (g[x] == 0) continue;
      const float z = d[x];
      const bool reading = z > 0.0F;
      const bool in_window = reading && z >= lo && z <= hi;
      // o_d: readings of the dilated blob inside the window. o_s: the blob's pixels, less those
      // whose reading lies outside the window (skin of something else behind or in front).
      if (in_window) {
        out.depth[row + static_cast<std::size_t>(x)] = z;
        ++r.depth_pixels;
        sum += camera.backProject(x, y, static_cast<double>(z));
      }
      const bool skin = b[x] != 0 && (!reading || in_window);
      if (skin) out.skin[row + static_cast<std::size_t>(x)] = 1;
      if (in_window || skin) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  detail::acceptRegion(options_, sum, x0, y0, x1, y1, out, r);
  finish();
}

}  // namespace handtrack::detail
