// ObservationBuilder: turns one registered RGB-D frame into the Observation the tracker fits,
// the paper's Sec. 2.1 (docs/observation.md shows every stage):
//
//  1. skin detection (SkinDetector, hysteresis on P(skin | Cr, Cb)), or a hand mask the caller
//     passes instead;
//  2. the largest 8-connected skin blob is kept, the others dropped;
//  3. the blob is dilated with a circular structuring element of radius dilation_radius_px;
//  4. o_d keeps the depth readings of the dilated blob within ±depth_window_mm of the reference
//     depth: the previous hand position's depth when given, else the median depth of the
//     blob's readings; every other pixel of o_d is 0. o_s is the skin mask of the kept blob;
//  5. the ROI is the bounding box of the kept depth (or of the blob when it has no depth) grown
//     by roi_margin_px and clipped to the image.
//
// o_s is the kept blob less its pixels whose reading lies outside the depth window (skin of
// something else, e.g. a face behind the hand, that touches it in the image).
//
// A frame with no usable blob (none of min_blob_pixels, or fewer than min_depth_pixels kept
// readings) gives an all-zero Observation whose ROI is the whole image, with
// BuildReport::hand_found = false: not an error. Invalid input (wrong image types or sizes, cameras
// that do not match, NaN or negative float depth) throws InvalidArgument naming what was wrong.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/skin_detector.hpp>

namespace handtrack {

/// How the builder finds the hand (docs/observation.md, "Choosing a segmentation").
enum class SegmentationMethod {
  /// The paper's: skin colour, the largest skin blob, a depth window. Needs colour.
  kSkin,
  /// Depth surfaces only: the surface nearest the previous hand, or the nearest hand-sized one.
  /// No colour needed (a colour image, when given, is ignored).
  kDepth,
  /// Depth surfaces with skin evidence per surface (exposure-robust); depth alone where no skin
  /// is seen or no colour image is given. The default.
  kCombined,
};

/// "skin", "depth", "combined".
HANDTRACK_EXPORT const char* toString(SegmentationMethod method);
/// Parses "skin", "depth" or "combined"; throws InvalidArgument naming the text and the choices.
HANDTRACK_EXPORT SegmentationMethod parseSegmentationMethod(const std::string& text);

/// What the builder may know about the hand from the previous frame (mm, camera frame).
/// Converts implicitly from a position, so code that passed the previous hand's position keeps
/// working; fromPose() also gives the wrist plane, which cuts the forearm off while tracking.
struct HANDTRACK_EXPORT HandPrior {
  HandPrior() = default;
  HandPrior(const Eigen::Vector3d& position) : position_mm(position) {}  // NOLINT: implicit

  /// The previous hand's palm centre (HandPose::position()).
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  /// The previous pose's wrist keypoint, when known.
  std::optional<Eigen::Vector3d> wrist_mm;
  /// Unit vector from the wrist toward the middle finger's base (the hand's long axis); the
  /// wrist plane is the plane through wrist_mm normal to it. Given together with wrist_mm.
  std::optional<Eigen::Vector3d> wrist_direction;

  /// The prior of a pose of a model: position, wrist keypoint and long axis.
  static HandPrior fromPose(const HandModel& model, const HandPose& pose);
  /// Throws InvalidArgument for a non-finite position or z <= 0, a wrist without a direction
  /// (or the reverse), or a direction that is not a unit vector.
  void validate() const;
};

struct HANDTRACK_EXPORT ObservationBuilderOptions {
  /// The segmentation method; kCombined works with or without colour.
  SegmentationMethod method = SegmentationMethod::kSkin;
  SkinThresholds skin;           ///< hysteresis thresholds of the skin detector
  int dilation_radius_px = 5;    ///< radius of the circular dilation of the blob (>= 0)
  double depth_window_mm = 250;  ///< kept depth: within ± this of the reference depth (> 0)
  int roi_margin_px = 10;        ///< margin of the ROI around the kept region (>= 0)
  /// Blobs with fewer pixels than this count as no hand (>= 1).
  int min_blob_pixels = 50;
  /// Fewer kept depth readings than this count as no hand (>= 1).
  int min_depth_pixels = 20;
  /// Unit of 16UC1 depth images in mm (1 = millimetres; 0.2 for TUM's 5000 per metre).
  double depth_unit_mm = 1.0;

  /// Throws InvalidArgument naming the bad field.
  void validate() const;
};

/// What the builder found, for diagnostics (handtrack_segment prints it).
struct HANDTRACK_EXPORT BuildReport {
  bool hand_found = false;        ///< false: no blob of min_blob_pixels or more
  std::int64_t skin_pixels = 0;   ///< pixels the detector (or the caller's mask) marked skin
  std::int64_t blob_pixels = 0;   ///< pixels of the largest blob, before dilation
  std::int64_t blobs = 0;         ///< 8-connected skin blobs found
  std::int64_t depth_pixels = 0;  ///< readings kept in o_d
  double reference_depth_mm = 0;  ///< centre of the depth window
  /// 3D centroid (mm, camera frame) of the kept readings; zero when there are none.
  Eigen::Vector3d centroid_mm = Eigen::Vector3d::Zero();
  RegionOfInterest roi;  ///< = observation.roi (the whole image when no hand)
};

class HANDTRACK_EXPORT ObservationBuilder {
 public:
  explicit ObservationBuilder(ObservationBuilderOptions options = {},
                              SkinDetector detector = SkinDetector());

  const ObservationBuilderOptions& options() const { return options_; }
  const SkinDetector& detector() const { return detector_; }

  /// Builds the observation of a frame. color: 8UC3 BGR; depth: 16UC1 (options.depth_unit_mm
  /// per unit, 0 = no reading) or 32FC1 in mm (0 = no reading; NaN or negative is an error),
  /// registered to the colour image; both of camera's size. previous_hand_mm, when given, is
  /// the previous hand position (camera frame, mm) whose depth centres the depth window.
  /// The returned observation owns its images; its buffers are reused from `out` when
  /// building into an existing one (no allocation once warm).
  void build(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
             Observation& out, const std::optional<HandPrior>& previous_hand_mm = {},
             BuildReport* report = nullptr);
  Observation build(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
                    const std::optional<HandPrior>& previous_hand_mm = {},
                    BuildReport* report = nullptr);

  /// The same with the caller's hand mask (8UC1, non-zero = hand, camera's size) in place of
  /// skin detection; steps 2–5 run the same. No colour image is needed.
  void buildFromMask(const cv::Mat& hand_mask, const cv::Mat& depth, const CameraIntrinsics& camera,
                     Observation& out, const std::optional<HandPrior>& previous_hand_mm = {},
                     BuildReport* report = nullptr);

  /// The intermediate images of the last build (8UC1, 0/1): the skin mask, the kept blob
  /// before dilation, the dilated blob. For handtrack_segment and docs/observation.md.
  const cv::Mat& lastSkinMask() const { return skin_; }
  const cv::Mat& lastBlob() const { return blob_; }
  const cv::Mat& lastDilatedBlob() const { return dilated_; }

 private:
  void convertDepth(const cv::Mat& depth);
  // candidates: non-zero = candidate; with hysteresis, components holding a 2 are kept.
  void segment(const cv::Mat& candidates, bool hysteresis, const cv::Mat& depth,
               const CameraIntrinsics& camera, Observation& out,
               const std::optional<HandPrior>& previous_hand_mm, BuildReport* report);

  ObservationBuilderOptions options_;
  SkinDetector detector_;
  cv::Mat classes_, labels_, stats_, centroids_;
  cv::Mat skin_, blob_, dilated_, kernel_, depth_mm_;
  std::vector<std::uint8_t> seeded_;
  std::vector<float> depths_;
};

}  // namespace handtrack
