// HandSegmenter: the segmentation step of ObservationBuilder, the one seam a new way of finding
// the hand plugs into. Given one frame (depth in millimetres, colour when the recording has it,
// the camera and, while tracking, what is known of the previous hand), a segmenter writes the
// Observation: the hand's depth readings o_d, its mask o_s and the region of interest, and fills
// the BuildReport with what it found.
//
// The built-in segmenters are the methods of SegmentationMethod (docs/observation.md, "Choosing a
// segmentation"): kSkin (the paper's Sec. 2.1: skin colour, the largest skin blob, a depth
// window), kDepth (depth surfaces) and kCombined (depth surfaces weighed by skin evidence).
// createHandSegmenter() (observation_builder.hpp, next to their options) makes one;
// ObservationBuilder makes the one its options name, or takes the caller's.
//
// Contract of segment(): the builder has checked the frame before the call (colour 8UC3 of the
// camera's size or empty, depth converted to 32FC1 mm with 0 = no reading, camera and prior
// valid), so a segmenter sees only valid input. It sets out.camera, sizes out.depth and out.skin
// to camera.width × camera.height, and for a frame without a hand leaves them all zero with the
// whole image as ROI and report.hand_found = false: not an error. Results must be a pure
// function of the input (bit-identical run to run: the determinism tests hold the built-ins to
// that).
//
// Threads: a segmenter keeps scratch buffers between frames (no allocation once warm) and the
// last frame's stage images: one per thread, as its builder; clone() gives an independent copy.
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
#include <handtrack/observation.hpp>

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
  template <typename Derived>
  HandPrior(const Eigen::MatrixBase<Derived>& position)  // NOLINT: implicit, from any 3-vector
      : position_mm(position) {}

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

/// How the forearm was cut off (depth and combined methods).
enum class WristCut {
  kNone,   ///< not cut: the region is no longer than a hand, or cutting is off
  kPrior,  ///< at the previous pose's wrist plane (HandPrior::wrist_mm)
  kShape,  ///< where the region narrows to a wrist along its principal axis
};

/// "none", "prior", "shape".
HANDTRACK_EXPORT const char* toString(WristCut cut);

/// What the builder found, for diagnostics (handtrack_segment prints it).
struct HANDTRACK_EXPORT BuildReport {
  bool hand_found = false;  ///< false: no blob of min_blob_pixels or more
  /// Pixels the detector (or the caller's mask) marked skin; kCombined: within the kept
  /// region's box only (P(skin) >= skin.high on informative pixels), 0 without colour.
  std::int64_t skin_pixels = 0;
  std::int64_t blob_pixels = 0;   ///< pixels of the largest blob, before dilation
  std::int64_t blobs = 0;         ///< kSkin: 8-connected skin blobs; else = surfaces
  std::int64_t depth_pixels = 0;  ///< readings kept in o_d
  double reference_depth_mm = 0;  ///< centre of the depth window
  /// 3D centroid (mm, camera frame) of the kept readings; zero when there are none.
  Eigen::Vector3d centroid_mm = Eigen::Vector3d::Zero();
  RegionOfInterest roi;  ///< = observation.roi (the whole image when no hand)

  // Depth and combined methods:
  SegmentationMethod method = SegmentationMethod::kSkin;  ///< the method that ran
  bool from_prior = false;          ///< the surface was chosen as the one nearest the previous hand
  bool skin_seen = false;           ///< combined: the chosen surface showed skin
  bool fell_back_to_depth = false;  ///< combined: no candidate showed skin (or no colour given)
  std::int64_t surfaces = 0;        ///< depth surfaces of min_surface_cells or more
  std::int64_t candidates = 0;      ///< hand-sized candidate surfaces (no prior)
  double area_mm2 = 0.0;            ///< metric area of the chosen part of the surface
  double skin_fraction = -1.0;  ///< combined: skin share of its informative pixels; -1 unmeasured
  WristCut wrist_cut = WristCut::kNone;
  /// The wrist plane the region was cut at (mm, camera frame) and its normal toward the hand.
  Eigen::Vector3d wrist_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist_direction = Eigen::Vector3d::Zero();
  std::int64_t forearm_pixels = 0;  ///< readings the wrist cut removed
};

/// One frame as a segmenter sees it (checked by the builder; see the file comment). Views only:
/// the images stay the caller's.
struct HANDTRACK_EXPORT SegmentationFrame {
  const cv::Mat& color;     ///< 8UC3 BGR registered to the depth, or empty (depth-only frame)
  const cv::Mat& depth_mm;  ///< 32FC1 millimetres, 0 = no reading, finite and >= 0
  const CameraIntrinsics& camera;         ///< both images are of its size
  const std::optional<HandPrior>& prior;  ///< the previous frame's hand, validated, when known
};

/// Finds the hand in a frame (file comment). Implementations: the built-in methods
/// (createHandSegmenter()), or the caller's, passed to ObservationBuilder.
class HANDTRACK_EXPORT HandSegmenter {
 public:
  virtual ~HandSegmenter();
  HandSegmenter() = default;
  HandSegmenter(const HandSegmenter&) = delete;
  HandSegmenter& operator=(const HandSegmenter&) = delete;

  /// A segmenter of the same kind and settings with its own scratch buffers (ObservationBuilder's
  /// copies call it).
  virtual std::unique_ptr<HandSegmenter> clone() const = 0;

  /// The method reported in BuildReport::method (a segmenter of the caller's reports the built-in
  /// it is closest to, or kSkin).
  virtual SegmentationMethod method() const = 0;
  /// Whether the segmenter needs a colour image (the builder refuses a depth-only frame with an
  /// InvalidArgument then) ...
  virtual bool needsColor() const = 0;
  /// ... and whether it looks at one when given (the builder checks its type and size only then).
  virtual bool usesColor() const = 0;

  /// Segments `frame` into `out` and fills `report` (file comment: what it must set). May throw
  /// InvalidArgument naming what was wrong for input it cannot segment.
  virtual void segment(const SegmentationFrame& frame, Observation& out, BuildReport& report) = 0;

  /// The stage images of the last segment() (8UC1, 0/1, the camera's size; empty before the first
  /// frame, or where the method has no such stage): the skin mask, the hand's region as first
  /// found (kSkin: the kept blob), and as kept (kSkin: the dilated blob; depth methods: after the
  /// wrist cut). ObservationBuilder::lastSkinMask() and the others return them.
  virtual const cv::Mat& skinMask() const = 0;
  virtual const cv::Mat& region() const = 0;
  virtual const cv::Mat& keptRegion() const = 0;
  /// The depth surface of every 4 × 4-pixel cell of the last frame (CV_32SC1, -1 = no reading),
  /// for segmenters that split the depth into surfaces; empty otherwise (the default).
  virtual const cv::Mat& surfaceCells() const;
};

}  // namespace handtrack
