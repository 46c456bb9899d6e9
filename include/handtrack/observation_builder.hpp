// ObservationBuilder: turns one RGB-D (or depth-only) frame into the Observation the tracker
// fits: the hand's depth readings o_d, its mask o_s and a region of interest. Three methods
// (SegmentationMethod; docs/observation.md shows every stage and says which to pick when):
//
// kCombined (default) and kDepth: depth surfaces (docs/observation.md, "Real scenes").
//  1. The depth map is split into connected surfaces: neighbouring readings further apart than
//     a few cm (surface_jump_mm, surface_jump_fraction) belong to different surfaces.
//  2. The hand is the surface nearest the previous hand (HandPrior), within hand_radius_mm of
//     it; without a prior, the nearest surface whose part within search_radius_mm of its
//     nearest reading has the metric area of a hand with some forearm. kCombined weighs the
//     colour: the nearest such surface that shows skin wins (saturated, near-white and very dark
//     pixels are unknown, not non-skin, so bad exposure does not hide the hand), and when none
//     does or no colour image is given the best by depth alone (fully in view, then nearest;
//     BuildReport::fell_back_to_depth). A skin
//     region spanning two surfaces (the face behind the hand) is thereby split by depth.
//  3. The region is cut at the wrist (WristCut): at the previous pose's wrist plane while
//     tracking, else where it narrows to a wrist along its principal axis.
//  4. o_d holds the region's readings, o_s the region itself; the ROI is its bounding box grown
//     by roi_margin_px.
//
// kSkin: the paper's Sec. 2.1, for colour frames of a hand alone:
//  1. skin detection (SkinDetector, hysteresis on P(skin | Cr, Cb)), or a hand mask the caller
//     passes instead (buildFromMask, whatever the method);
//  2. the largest 8-connected skin blob is kept, the others dropped;
//  3. the blob is dilated with a circular structuring element of radius dilation_radius_px;
//  4. o_d keeps the depth readings of the dilated blob within ±depth_window_mm of the reference
//     depth: the previous hand position's depth when given, else the median depth of the
//     blob's readings; every other pixel of o_d is 0. o_s is the skin mask of the kept blob,
//     less its pixels whose reading lies outside the depth window (skin of something else, e.g. a
//     face behind the hand, that touches it in the image);
//  5. the ROI is the bounding box of the kept depth (or of the blob when it has no depth) grown
//     by roi_margin_px and clipped to the image.
//
// A frame with no hand (no surface or blob of the minimum size, or fewer than min_depth_pixels
// kept readings) gives an all-zero Observation whose ROI is the whole image, with
// BuildReport::hand_found = false: not an error. Invalid input (wrong image types or sizes, cameras
// that do not match, NaN or negative float depth, no colour image for kSkin) throws
// InvalidArgument naming what was wrong.
//
// The segmentation step is a HandSegmenter (hand_segmenter.hpp): the builder checks the frame,
// converts the depth to millimetres and hands it to the segmenter of options.method
// (createHandSegmenter()), or to the caller's.
//
// A builder keeps scratch buffers between frames (no allocation once warm): use one per thread.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/hand_segmenter.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/skin_detector.hpp>

namespace handtrack {

struct HANDTRACK_EXPORT ObservationBuilderOptions {
  /// The segmentation method; kCombined works with or without colour.
  SegmentationMethod method = SegmentationMethod::kCombined;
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

  // ---- Depth surfaces (methods depth and combined; docs/observation.md, "Real scenes") ----
  /// Neighbouring 4 × 4-pixel cells whose nearest readings differ by more than
  /// max(surface_jump_mm, surface_jump_fraction · z) belong to different surfaces (> 0).
  double surface_jump_mm = 40.0;
  double surface_jump_fraction = 0.05;  ///< (>= 0) 50 mm at 1 m
  /// Surfaces of fewer cells are noise (>= 1).
  int min_surface_cells = 12;
  /// With a prior: the previous palm centre must be within this of a surface, else the whole
  /// image is searched as without one (> 0).
  double prior_gate_mm = 120.0;
  /// With a prior: the hand is the part of that surface within this geodesic distance (along
  /// the surface) of the cell nearest the previous palm centre, plus that cell's distance from
  /// it (> 0).
  double hand_radius_mm = 250.0;
  /// Without a prior: a surface's candidate part is within this geodesic distance of its nearest
  /// reading (> 0), times hand_length_mm / 185 where that is more than 1 (a longer hand reaches
  /// further). Geodesic, so a forearm that joins the torso far from the hand does not bring
  /// the torso in.
  double search_radius_mm = 250.0;
  /// A candidate's metric area must lie in [min_hand_area_mm2, max_hand_area_mm2] (a hand seen
  /// edge-on to an open hand with some forearm; a wall or a torso is larger).
  double min_hand_area_mm2 = 4000.0;
  double max_hand_area_mm2 = 60000.0;
  /// ... and the surface may go on beyond it (or beyond the image border) along at most this
  /// much frontier: a hand is an extremity that the surface leaves only through the forearm (> 0).
  double max_frontier_mm = 150.0;
  /// ... and its seed (nearest reading) must be at least this far (geodesic) from that frontier:
  /// the fingers are far from where the forearm leaves, while a chunk of a body cut off by the
  /// image border starts at the border (>= 0).
  double min_seed_depth_mm = 80.0;
  /// Cells of surfaces no larger than max_hand_area_mm2 touching the hand's part join it when
  /// they lie at most this far behind the cell they touch (any amount in front): fingers
  /// separated from the palm by a depth jump (a fist, the thumb across the palm) stay with the
  /// hand. A reading is kept when at most max(surface jump, this) behind its cell's nearest
  /// reading (the palm behind a finger in one cell) (>= 0).
  double attach_behind_mm = 90.0;
  /// Without a prior: at most this many seeds (local depth minima, nearest first) are grown
  /// before giving up (>= 1).
  int max_seeds = 16;
  /// Combined: a candidate shows skin when at least this fraction of its informative pixels
  /// (not saturated, near-white or very dark) has P(skin) >= skin.high ...
  double min_skin_fraction = 0.25;
  /// ... out of at least this many informative pixels (>= 1).
  int min_skin_pixels = 50;
  /// Combined: skin evidence is weighed for at most this many candidates, nearest first (>= 1).
  int max_skin_candidates = 4;
  /// Combined: candidates further than this behind the nearest one are not looked at (> 0): a
  /// skin-coloured wall or table far behind is not the hand held up to the camera.
  double skin_search_depth_mm = 300.0;
  /// Cut the region at the wrist (depth and combined methods).
  bool cut_wrist = true;
  /// While tracking: the cut is at the narrowest 5 mm slice within this of the previous wrist
  /// plane, along the previous pose's long axis (in [0, 200]; 0 = the slice at the plane) ...
  double wrist_search_mm = 30.0;
  /// ... and readings up to this far behind the cut are kept (>= 0).
  double wrist_margin_mm = 0.0;
  /// The hand's length, wrist to the middle fingertip, for the shape-based cut (in (0, 500];
  /// the default model's is 185 mm times its scale).
  double hand_length_mm = 185.0;
  /// Shape-based cut: the forearm's end is where at least this many readings lie at the
  /// frontier of the grown part or on the image border (>= 1).
  int min_truncation_pixels = 10;

  /// Throws InvalidArgument naming the bad field.
  void validate() const;
};

/// The hand length of `model` in the convention of ObservationBuilderOptions::hand_length_mm:
/// 185 mm times the ratio of its wrist-to-middle-fingertip distance at the rest pose (keypoints 0
/// and 12, HandPose()) to the default hand's. The default right or left hand gives 185 (at scale
/// 1), a model 1.2 × as large 222, a calibrated model (ShapeCalibrator) its own length. Set it on
/// the builder of the frames tracked with that model.
HANDTRACK_EXPORT double handLengthMm(const HandModel& model);

/// The built-in segmenter of `method` (kSkin, kDepth or kCombined; options.method is ignored),
/// with the settings of `options` (validated: InvalidArgument naming the bad field) and the skin
/// model `detector`. ObservationBuilder makes its segmenter with it.
HANDTRACK_EXPORT std::unique_ptr<HandSegmenter> createHandSegmenter(
    SegmentationMethod method, const ObservationBuilderOptions& options,
    const SkinDetector& detector = SkinDetector());

/// Threads: keeps scratch buffers (and the last frame's stage images) between calls: one builder
/// per thread; distinct builders may run concurrently; the const accessors read the scratch and
/// must not overlap build().
class HANDTRACK_EXPORT ObservationBuilder {
 public:
  /// Segments with createHandSegmenter(options.method, options, detector).
  explicit ObservationBuilder(ObservationBuilderOptions options = {},
                              SkinDetector detector = SkinDetector());
  /// Segments with the caller's `segmenter` (InvalidArgument when null); options still give
  /// depth_unit_mm, and options and detector the skin steps of buildFromMask().
  ObservationBuilder(ObservationBuilderOptions options, std::unique_ptr<HandSegmenter> segmenter,
                     SkinDetector detector = SkinDetector());
  ~ObservationBuilder();
  /// Copies have their own scratch buffers (and a clone() of the segmenter).
  ObservationBuilder(const ObservationBuilder& other);
  ObservationBuilder& operator=(const ObservationBuilder& other);
  ObservationBuilder(ObservationBuilder&&) noexcept;
  ObservationBuilder& operator=(ObservationBuilder&&) noexcept;

  const ObservationBuilderOptions& options() const { return options_; }
  const SkinDetector& detector() const { return detector_; }
  /// The segmenter build() runs.
  const HandSegmenter& segmenter() const;

  /// Builds the observation of a frame. color: 8UC3 BGR registered to the depth, or an empty
  /// cv::Mat for a depth-only frame (kDepth ignores colour; kCombined uses depth alone without
  /// it; kSkin needs it: generally, as segmenter().needsColor() / usesColor() say); depth: 16UC1
  /// (options.depth_unit_mm per unit, 0 = no reading) or 32FC1 in mm (0 = no reading; NaN or
  /// negative is an error); both of camera's size. prior, when given, is what is known of the
  /// previous frame's hand (Tracker::handPrior() gives it; a position converts implicitly): the
  /// surface nearest it is the hand, and its wrist plane cuts the forearm; kSkin uses only its
  /// depth, as the depth window's centre. Without a prior the whole image is searched. The returned
  /// observation owns its images; its buffers are reused from `out` when building into an existing
  /// one (no allocation once warm).
  void build(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
             Observation& out, const std::optional<HandPrior>& prior = {},
             BuildReport* report = nullptr);
  Observation build(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
                    const std::optional<HandPrior>& prior = {}, BuildReport* report = nullptr);

  /// The same with the caller's hand mask (8UC1, non-zero = hand, camera's size) in place of
  /// segmentation: the kSkin steps 2–5 run on it, whatever the method. No colour image is needed.
  void buildFromMask(const cv::Mat& hand_mask, const cv::Mat& depth, const CameraIntrinsics& camera,
                     Observation& out, const std::optional<HandPrior>& prior = {},
                     BuildReport* report = nullptr);

  /// The intermediate images of the last build (8UC1, 0/1), for handtrack_segment and
  /// docs/observation.md. kSkin: the skin mask, the kept blob before dilation, the dilated
  /// blob. kDepth / kCombined: the skin mask (inside the kept region's box only; empty
  /// without colour or for kDepth), the hand's surface region before the wrist cut, the region
  /// after it.
  /// (The segmenter's stage images, HandSegmenter::skinMask(), region(), keptRegion(); those of
  /// the skin steps after buildFromMask().)
  const cv::Mat& lastSkinMask() const;
  const cv::Mat& lastBlob() const;
  const cv::Mat& lastDilatedBlob() const;
  /// kDepth / kCombined: the depth surface of every 4 × 4-pixel cell of the last build
  /// (CV_32SC1, (width + 3) / 4 × (height + 3) / 4, -1 = no reading); empty after kSkin
  /// (HandSegmenter::surfaceCells()).
  const cv::Mat& lastSurfaceCells() const;

 private:
  struct Impl;  // the segmenters, the millimetre depth and which segmenter ran last
  Impl& impl();

  ObservationBuilderOptions options_;
  SkinDetector detector_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack
