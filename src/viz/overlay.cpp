// OverlayDrawer and drawOverlay: the model's parts and skeleton over the colour frame (or over a
// grey-scale rendering of the depth for a depth-only frame), with a depth view beside it
// (include/handtrack/overlay.hpp).
#include <handtrack/errors.hpp>
#include <handtrack/overlay.hpp>

#include "core/option_error.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace handtrack {

namespace {

constexpr int kParts = 6;

void checkImage(const cv::Mat& image, int type, const char* what, const CameraIntrinsics& camera) {
  if (image.type() != type || image.cols != camera.width || image.rows != camera.height) {
    throw InvalidArgument(std::string("drawOverlay: the ") + what + " must be " +
                          (type == CV_8UC3 ? "8UC3 (BGR)" : "32FC1 (mm)") + " of the camera's " +
                          std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                          ", got " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                          " of OpenCV type " + std::to_string(image.type()));
  }
}

}  // namespace

cv::Scalar partColor(HandPart part) {
  static const cv::Scalar colours[kParts] = {{80, 190, 230}, {60, 80, 220},   {230, 170, 80},
                                             {110, 200, 90}, {210, 110, 200}, {60, 150, 240}};
  return colours[std::min(static_cast<int>(part), kParts - 1)];
}

void OverlayOptions::validate() const {
  if (!(alpha >= 0.0 && alpha <= 1.0)) {
    detail::failOption("OverlayOptions", "alpha", "in [0, 1]", alpha);
  }
  if (!std::isfinite(depth_near_mm)) {
    detail::failOption("OverlayOptions", "depth_near_mm", "finite", depth_near_mm);
  }
  if (!std::isfinite(depth_far_mm)) {
    detail::failOption("OverlayOptions", "depth_far_mm", "finite", depth_far_mm);
  }
}

struct OverlayDrawer::Impl {
  // Full-frame work images, kept between calls: allocating ~10 of them per call made glibc hand
  // the memory back to the OS and page-fault it in again every frame: 13.5-13.9 ms per 640x480
  // overlay on this VM against 2.9-3.1 ms with the buffers reused (BM_DrawOverlay). A member type
  // of Impl, not of an anonymous namespace (gcc's -Wsubobject-linkage in unity builds).
  struct Scratch {
    cv::Mat nearest, part, depth, scaled, valid, invalid, silhouette, outline, colored;
    std::vector<PrimitiveInstance> mine;
  };
  OverlayOptions options;
  Scratch scratch;
};

OverlayDrawer::OverlayDrawer(const OverlayOptions& options)
    : impl_((options.validate(), std::make_unique<Impl>(Impl{options, {}}))) {}
OverlayDrawer::~OverlayDrawer() = default;
OverlayDrawer::OverlayDrawer(OverlayDrawer&&) noexcept = default;
OverlayDrawer& OverlayDrawer::operator=(OverlayDrawer&&) noexcept = default;

const OverlayOptions& OverlayDrawer::options() const { return impl_->options; }

cv::Mat drawOverlay(Renderer& renderer, const HandModel& model, const HandPose& pose,
                    const CameraIntrinsics& camera, const cv::Mat& color_bgr,
                    const cv::Mat& depth_mm, const std::string& caption,
                    const OverlayOptions& options) {
  cv::Mat out;
  OverlayDrawer(options).draw(renderer, model, pose, camera, color_bgr, depth_mm, caption, out);
  return out;
}

void OverlayDrawer::draw(Renderer& renderer, const HandModel& model, const HandPose& pose,
                         const CameraIntrinsics& camera, const cv::Mat& color_bgr,
                         const cv::Mat& depth_mm, const std::string& caption, cv::Mat& out) {
  const OverlayOptions& options = impl_->options;
  camera.validate();
  // No colour (a depth-only frame): the model is drawn over a grey-scale rendering of the depth.
  const bool depth_only = color_bgr.empty();
  if (depth_only && depth_mm.empty()) {
    throw InvalidArgument(
        "drawOverlay: the colour and the depth image are both empty; a depth-only frame needs "
        "its depth image");
  }
  if (!depth_only) checkImage(color_bgr, CV_8UC3, "colour image", camera);
  const bool with_depth = options.depth_view && !depth_mm.empty();
  if (with_depth || depth_only) checkImage(depth_mm, CV_32FC1, "depth image", camera);
  if ((!depth_only && out.data == color_bgr.data) ||
      (!depth_mm.empty() && out.data == depth_mm.data)) {
    throw InvalidArgument("drawOverlay: the output image must not share the input images' memory");
  }
  Impl::Scratch& s = impl_->scratch;

  // The nearest part at every pixel: each part rendered on its own, nearest depth wins.
  const int w = camera.width, h = camera.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const std::vector<PrimitiveInstance> prims = model.primitives(pose);
  s.nearest.create(h, w, CV_32FC1);
  s.nearest.setTo(cv::Scalar(0));
  s.part.create(h, w, CV_8SC1);
  s.part.setTo(cv::Scalar(-1));
  s.depth.create(h, w, CV_32FC1);
  std::vector<PrimitiveInstance>& mine = s.mine;
  if (options.silhouette || with_depth) {
    const RendererBinding binding = renderer.bindThread();  // one per part render follows
    for (int p = 0; p < kParts; ++p) {
      mine.clear();
      for (const PrimitiveInstance& q : prims) {
        if (static_cast<int>(q.part) == p) mine.push_back(q);
      }
      renderer.renderDepth(camera, mine.data(), mine.size(), s.depth.ptr<float>());
      const float* d = s.depth.ptr<float>();
      float* z = s.nearest.ptr<float>();
      auto* k = s.part.ptr<std::int8_t>();
      for (std::size_t i = 0; i < n; ++i) {
        if (d[i] > 0.0F && (z[i] == 0.0F || d[i] < z[i])) {
          z[i] = d[i];
          k[i] = static_cast<std::int8_t>(p);
        }
      }
    }
  }

  // The depth colour range: the options', else the hand's depth ± 150 mm.
  double near = options.depth_near_mm, far = options.depth_far_mm;
  if (!(far > near)) {
    const double z = pose.position().z();
    near = z - 150.0;
    far = z + 150.0;
  }

  out.create(h, with_depth ? 2 * w : w, CV_8UC3);
  cv::Mat left = out(cv::Rect(0, 0, w, h));
  if (depth_only) {
    // Grey levels: 255 at `near` down to kFarGrey at `far` and beyond, 0 where there is no
    // reading, so that the scene behind the hand stays visible and holes stay black.
    constexpr double kFarGrey = 48.0;
    const double gain = -(255.0 - kFarGrey) / (far - near);
    for (int y = 0; y < h; ++y) {
      const float* d = depth_mm.ptr<float>(y);
      auto* px = left.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        const double z = static_cast<double>(d[x]);
        const std::uint8_t g = z > 0.0 ? cv::saturate_cast<std::uint8_t>(
                                             std::clamp(255.0 + gain * (z - near), kFarGrey, 255.0))
                                       : std::uint8_t{0};
        px[x] = cv::Vec3b(g, g, g);
      }
    }
  } else {
    color_bgr.copyTo(left);
  }
  if (options.silhouette) {
    float zmin = 1e9F, zmax = 0.0F;
    for (std::size_t i = 0; i < n; ++i) {
      const float z = s.nearest.ptr<float>()[i];
      if (z > 0.0F) {
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
      }
    }
    const auto a = static_cast<float>(options.alpha);
    for (int y = 0; y < h; ++y) {
      const auto* k = s.part.ptr<std::int8_t>(y);
      const float* z = s.nearest.ptr<float>(y);
      auto* px = left.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        if (k[x] < 0) continue;
        const cv::Scalar c = partColor(static_cast<HandPart>(k[x]));
        const float shade = 1.0F - 0.5F * (z[x] - zmin) / std::max(zmax - zmin, 1.0F);
        for (int ch = 0; ch < 3; ++ch) {
          const float v =
              (1.0F - a) * static_cast<float>(px[x][ch]) + a * shade * static_cast<float>(c[ch]);
          px[x][ch] = cv::saturate_cast<std::uint8_t>(v);
        }
      }
    }
  }
  if (options.skeleton) {
    const std::vector<Eigen::Vector3f> kp = model.keypoints(pose);
    std::vector<cv::Point> uv(kp.size());
    std::vector<bool> visible(kp.size());
    for (std::size_t i = 0; i < kp.size(); ++i) {
      visible[i] = kp[i].z() > 1.0F;
      const Eigen::Vector2d p = camera.project(kp[i].cast<double>());
      uv[i] = cv::Point(static_cast<int>(std::lround(p.x() * 16)),
                        static_cast<int>(std::lround(p.y() * 16)));
    }
    for (const auto& e : HandModel::skeletonEdges()) {
      const auto a = static_cast<std::size_t>(e[0]), b = static_cast<std::size_t>(e[1]);
      if (visible[a] && visible[b])
        cv::line(left, uv[a], uv[b], cv::Scalar(255, 255, 255), 2, cv::LINE_AA, 4);
    }
    for (std::size_t i = 0; i < kp.size(); ++i) {
      if (visible[i])
        cv::circle(left, uv[i], 3 * 16, cv::Scalar(40, 40, 230), cv::FILLED, cv::LINE_AA, 4);
    }
  }
  if (!caption.empty()) {
    cv::putText(left, caption, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(left, caption, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
  }
  if (!with_depth) return;

  // Depth view: the observed depth in false colour around the hand's depth, black where there
  // is no reading, with the model's outline in white.
  depth_mm.convertTo(s.scaled, CV_8UC1, -255.0 / (far - near), 255.0 * far / (far - near));
  cv::applyColorMap(s.scaled, s.colored, cv::COLORMAP_TURBO);
  cv::compare(depth_mm, 0.0, s.valid, cv::CMP_GT);
  cv::bitwise_not(s.valid, s.invalid);
  s.colored.setTo(cv::Scalar(0, 0, 0), s.invalid);
  cv::compare(s.nearest, 0.0, s.silhouette, cv::CMP_GT);
  cv::morphologyEx(s.silhouette, s.outline, cv::MORPH_GRADIENT, cv::Mat::ones(3, 3, CV_8UC1));
  s.colored.setTo(cv::Scalar(255, 255, 255), s.outline);
  s.colored.copyTo(out(cv::Rect(w, 0, w, h)));
}

}  // namespace handtrack
