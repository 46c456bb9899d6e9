// Pictures of a fit: the model's silhouette (one colour per hand part, shaded by depth) and its
// keypoint skeleton drawn over the colour frame, optionally beside a false-colour view of the
// depth image with the model's outline. A depth-only frame (no colour image) gets the model drawn
// over a grey-scale rendering of its depth instead. What the examples write with --overlay and
// what the docs show.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/renderer.hpp>

namespace handtrack {

struct HANDTRACK_EXPORT OverlayOptions {
  double alpha = 0.5;      ///< opacity of the silhouette over the colour image, [0, 1]
  bool silhouette = true;  ///< draw the rendered model, one colour per part
  bool skeleton = true;    ///< draw the 21 keypoints and the bones between them
  bool depth_view = true;  ///< put a false-colour depth image (with the outline) on the right
  /// Depth colour range of the depth view and of the grey-scale view of a depth-only frame;
  /// 0 / 0 (or far <= near) = the hand's depth ± 150 mm. Both finite.
  double depth_near_mm = 0;
  double depth_far_mm = 0;

  /// Throws InvalidArgument naming the bad field (alpha outside [0, 1], a range not finite).
  void validate() const;
};

/// Draws overlays frame after frame with work images of its own (~6 MB at 640x480), kept between
/// calls: 2.9-3.1 ms per 640x480 overlay against 13.5-13.9 ms when they are allocated per call
/// (page faults of memory glibc returned to the OS; docs/examples.md). Keep one per loop.
/// Threads: one thread at a time per drawer (distinct drawers on distinct renderers may run
/// concurrently); each call holds the renderer under its rule (Renderer::bindThread()).
class HANDTRACK_EXPORT OverlayDrawer {
 public:
  /// Throws InvalidArgument (options.validate()).
  explicit OverlayDrawer(const OverlayOptions& options = {});
  ~OverlayDrawer();
  OverlayDrawer(OverlayDrawer&&) noexcept;
  OverlayDrawer& operator=(OverlayDrawer&&) noexcept;
  OverlayDrawer(const OverlayDrawer&) = delete;
  OverlayDrawer& operator=(const OverlayDrawer&) = delete;

  const OverlayOptions& options() const;

  /// Draws into `out` (8UC3 BGR; reallocated only when its size or type differs): color_bgr
  /// (8UC3, camera's size) with the model in `pose` drawn over it, and when options().depth_view
  /// and depth_mm (32FC1 mm, camera's size) is not empty, the depth view beside it (the image is
  /// then twice as wide). An EMPTY color_bgr (a depth-only frame, io::RgbdFrame::color) draws the
  /// model over a grey-scale rendering of depth_mm instead, which is then required: grey 255 at
  /// depth_near_mm down to 48 at depth_far_mm and beyond (the hand's depth ± 150 mm by default),
  /// 0 where there is no reading. `caption` (e.g. "frame 12  tracking  0.83") is printed in the
  /// top-left corner when not empty. The model is rendered with `renderer` (renderDepth, once per
  /// hand part). Throws InvalidArgument for images of the wrong type or size, when color_bgr and
  /// depth_mm are both empty, and when `out` shares memory with the input images.
  void draw(Renderer& renderer, const HandModel& model, const HandPose& pose,
            const CameraIntrinsics& camera, const cv::Mat& color_bgr, const cv::Mat& depth_mm,
            const std::string& caption, cv::Mat& out);

 private:
  struct Impl;  // the options and the work images
  std::unique_ptr<Impl> impl_;
};

/// One overlay image, as OverlayDrawer(options).draw() returns it, for a single picture (a loop
/// keeps an OverlayDrawer instead: this allocates the work images on every call).
HANDTRACK_EXPORT cv::Mat drawOverlay(Renderer& renderer, const HandModel& model,
                                     const HandPose& pose, const CameraIntrinsics& camera,
                                     const cv::Mat& color_bgr, const cv::Mat& depth_mm = {},
                                     const std::string& caption = {},
                                     const OverlayOptions& options = {});

/// The hand part colours of the overlays (BGR), index = HandPart.
HANDTRACK_EXPORT cv::Scalar partColor(HandPart part);

}  // namespace handtrack
