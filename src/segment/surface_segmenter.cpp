// The depth-surface segmentations (include/handtrack/observation_builder.hpp, kDepth and
// kCombined; docs/observation.md, "Real scenes"): depth surfaces → the hand's part (weighed by
// skin evidence for kCombined) → wrist cut → ROI.
#include <cstddef>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "segment/builtin_segmenters.hpp"

namespace handtrack::detail {

SurfaceSegmenter::SurfaceSegmenter(SegmentationMethod method,
                                   const ObservationBuilderOptions& options, SkinDetector detector)
    : method_(method), options_(options), detector_(std::move(detector)) {
  options_.validate();
}

std::unique_ptr<HandSegmenter> SurfaceSegmenter::clone() const {
  return std::make_unique<SurfaceSegmenter>(method_, options_, detector_);
}

void SurfaceSegmenter::segment(const SegmentationFrame& frame, Observation& out,
                               BuildReport& report) {
  const CameraIntrinsics& camera = frame.camera;
  const std::optional<HandPrior>& prior = frame.prior;
  const cv::Mat& depth_mm = frame.depth_mm;
  const cv::Mat& color = usesColor() ? frame.color : empty_;
  const int w = camera.width;
  const int h = camera.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  BuildReport r;
  r.method = method_;
  out.camera = camera;
  out.depth.assign(n, 0.0F);
  out.skin.assign(n, 0);
  out.roi = {0, 0, w, h};
  auto finish = [&] {
    r.roi = out.roi;
    report = r;
  };

  cv::Rect box;
  SurfaceChoice choice;
  segmenter_.segment(depth_mm, color, /*use_skin=*/!color.empty(), detector_, options_.skin, camera,
                     prior, options_, blob_, box, choice);
  r.surfaces = choice.surfaces;
  r.candidates = choice.candidates;
  r.from_prior = choice.from_prior;
  r.skin_seen = choice.skin_seen;
  r.skin_fraction = choice.skin_fraction;
  r.fell_back_to_depth =
      method_ == SegmentationMethod::kCombined && !choice.from_prior && !choice.skin_seen;
  r.area_mm2 = choice.area_mm2;
  r.blobs = choice.surfaces;
  blob_.copyTo(dilated_);
  if (color.empty()) {
    skin_.release();
  } else {
    skin_.create(h, w, CV_8UC1);
    zeroImage(skin_);
  }
  if (!choice.found) {
    finish();
    return;
  }
  r.blob_pixels = cv::countNonZero(blob_(box));

  WristCutResult cut;
  if (options_.cut_wrist) {
    cutter_.cut(depth_mm, camera, prior, choice.from_prior, options_, dilated_, box, cut);
  }
  // The pictures are 0/1 (the segmenter marks the frontier of the grown part with 2).
  cv::threshold(blob_(box), blob_(box), 0, 1, cv::THRESH_BINARY);
  cv::threshold(dilated_(box), dilated_(box), 0, 1, cv::THRESH_BINARY);
  r.wrist_cut = cut.kind;
  r.wrist_mm = cut.point;
  r.wrist_direction = cut.direction;
  r.forearm_pixels = cut.removed;

  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int y = box.y; y < box.y + box.height; ++y) {
    const float* d = depth_mm.ptr<float>(y);
    const std::uint8_t* k = dilated_.ptr<std::uint8_t>(y);
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    std::uint8_t* sk = color.empty() ? nullptr : skin_.ptr<std::uint8_t>(y);
    const std::uint8_t* c = color.empty() ? nullptr : color.ptr<std::uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (sk != nullptr && c != nullptr) {
        const std::uint8_t* p = c + 3 * x;
        sk[x] =
            colorIsInformative(p[0], p[1], p[2]) &&
            static_cast<double>(detector_.probabilityOfBgr(p[0], p[1], p[2])) >= options_.skin.high;
      }
      if (k[x] == 0) continue;
      out.depth[row + static_cast<std::size_t>(x)] = d[x];
      out.skin[row + static_cast<std::size_t>(x)] = 1;
      ++r.depth_pixels;
      sum += camera.backProject(x, y, static_cast<double>(d[x]));
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  if (acceptRegion(options_, sum, x0, y0, x1, y1, out, r)) {
    r.skin_pixels = color.empty() ? 0 : cv::countNonZero(skin_(box));
    r.reference_depth_mm = choice.from_prior ? prior->position_mm.z() : choice.centre.z();
  }
  finish();
}

}  // namespace handtrack::detail
