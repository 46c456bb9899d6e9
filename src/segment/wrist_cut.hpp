// The wrist cut: the model ends at the wrist, so the observation must too (docs/observation.md,
// "The forearm"). Two ways, by what is known:
//
//  - prior: while tracking, the previous pose's wrist plane (HandPrior::wrist_mm,
//    wrist_direction); readings further than wrist_margin_mm behind it (on the forearm side) are
//    dropped.
//  - shape: without a prior, along the region's principal axis (PCA of its 3D readings). The
//    forearm's end is the end where the region was truncated (readings at the frontier of the
//    grown part of the surface, or at the image border: the arm goes on there); with no truncation,
//    a region no longer than 1.2 hand lengths is left whole, a longer one loses its deeper end.
//    From the other end (the fingertips), the wrist is the narrowest 5 mm slice (width across the
//    second principal axis, smoothed over three slices) between 0.45 and 1.15 hand lengths: the
//    palm and the fingers are wider than the wrist, and the forearm widens toward the elbow.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/observation_builder.hpp>

namespace handtrack::detail {

struct WristCutResult {
  WristCut kind = WristCut::kNone;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< on the cut plane, mm
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< the plane's normal, toward the hand
  std::int64_t removed = 0;                             ///< readings dropped
};

class WristCutter {
 public:
  /// Cuts `region` (8UC1: 0 = not the hand, 1 = the hand, 2 = the hand at the frontier where the
  /// surface went on, all inside `box`) in place, setting the dropped readings to 0. use_prior:
  /// the region was chosen from the prior, so its wrist plane applies.
  void cut(const cv::Mat& depth_mm, const CameraIntrinsics& camera,
           const std::optional<HandPrior>& prior, bool use_prior,
           const ObservationBuilderOptions& options, cv::Mat& region, const cv::Rect& box,
           WristCutResult& result);

 private:
  // The width profile: per 5 mm slice along an axis, the extent of the readings across it.
  void resetProfile(int slices);
  void addToProfile(int k, float across);
  // Width of a slice averaged with its two neighbours; infinite where a slice has < 3 readings.
  double smoothedWidth(int k) const;

  std::vector<Eigen::Vector3f> points_;
  std::vector<int> pixels_;
  std::vector<float> lo_, hi_;
  std::vector<int> count_;
};

}  // namespace handtrack::detail
