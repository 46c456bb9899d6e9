// Internal: the built-in HandSegmenters (include/handtrack/hand_segmenter.hpp) that
// createHandSegmenter() makes: the paper's skin method (skin_segmenter.cpp) and the depth-surface
// methods, depth and combined (surface_segmenter.cpp). ObservationBuilder also runs the skin
// method's blob steps on a caller's mask (buildFromMask).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <handtrack/hand_segmenter.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/skin_detector.hpp>

#include "segment/depth_segmentation.hpp"
#include "segment/wrist_cut.hpp"

namespace handtrack::detail {

// The end of every method: with at least min_depth_pixels kept readings (r.depth_pixels), the
// hand is found, its centroid is sum / readings and the ROI the box [x0, x1] x [y0, y1] grown by
// the margin; with fewer, the observation is cleared (no hand). Returns whether a hand was found.
inline bool acceptRegion(const ObservationBuilderOptions& o, const Eigen::Vector3d& sum, int x0,
                         int y0, int x1, int y1, Observation& out, BuildReport& r) {
  if (r.depth_pixels < o.min_depth_pixels) {
    std::fill(out.depth.begin(), out.depth.end(), 0.0F);
    std::fill(out.skin.begin(), out.skin.end(), std::uint8_t{0});
    r.depth_pixels = 0;
    return false;
  }
  r.hand_found = true;
  r.centroid_mm = sum / static_cast<double>(r.depth_pixels);
  const int m = o.roi_margin_px;
  const int left = std::max(0, x0 - m);
  const int top = std::max(0, y0 - m);
  const int right = std::min(out.camera.width, x1 + 1 + m);
  const int bottom = std::min(out.camera.height, y1 + 1 + m);
  out.roi = {left, top, right - left, bottom - top};
  return true;
}

// kSkin: skin classes (SkinDetector::classify) → the largest seeded 8-connected blob →
// dilation → depth window → ROI (observation_builder.hpp, kSkin steps 1–5).
class SkinSegmenter final : public HandSegmenter {
 public:
  SkinSegmenter(const ObservationBuilderOptions& options, SkinDetector detector);

  std::unique_ptr<HandSegmenter> clone() const override;
  SegmentationMethod method() const override { return SegmentationMethod::kSkin; }
  bool needsColor() const override { return true; }
  bool usesColor() const override { return true; }
  void segment(const SegmentationFrame& frame, Observation& out, BuildReport& report) override;
  const cv::Mat& skinMask() const override { return skin_; }
  const cv::Mat& region() const override { return blob_; }
  const cv::Mat& keptRegion() const override { return dilated_; }

  // Steps 2–5 on candidates (8UC1, non-zero = candidate); with hysteresis only the components
  // holding a 2 are kept (classify's classes), else every component (a caller's hand mask).
  void segmentCandidates(const cv::Mat& candidates, bool hysteresis, const SegmentationFrame& frame,
                         Observation& out, BuildReport& report);

 private:
  ObservationBuilderOptions options_;
  SkinDetector detector_;
  cv::Mat classes_, labels_, stats_, centroids_;
  cv::Mat skin_, blob_, dilated_, kernel_;
  std::vector<std::uint8_t> seeded_;
  std::vector<float> depths_;
};

// kDepth and kCombined: depth surfaces (DepthSegmenter) → wrist cut (WristCutter) → ROI;
// kCombined weighs skin evidence per surface when a colour image is given.
class SurfaceSegmenter final : public HandSegmenter {
 public:
  SurfaceSegmenter(SegmentationMethod method, const ObservationBuilderOptions& options,
                   SkinDetector detector);

  std::unique_ptr<HandSegmenter> clone() const override;
  SegmentationMethod method() const override { return method_; }
  bool needsColor() const override { return false; }
  bool usesColor() const override { return method_ == SegmentationMethod::kCombined; }
  void segment(const SegmentationFrame& frame, Observation& out, BuildReport& report) override;
  const cv::Mat& skinMask() const override { return skin_; }
  const cv::Mat& region() const override { return blob_; }
  const cv::Mat& keptRegion() const override { return dilated_; }
  const cv::Mat& surfaceCells() const override { return segmenter_.cellLabels(); }

 private:
  SegmentationMethod method_;
  ObservationBuilderOptions options_;
  SkinDetector detector_;
  DepthSegmenter segmenter_;
  WristCutter cutter_;
  cv::Mat skin_, blob_, dilated_;
  cv::Mat empty_;
};

}  // namespace handtrack::detail
