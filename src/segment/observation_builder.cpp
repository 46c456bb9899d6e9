// ObservationBuilder: checks a frame, converts its depth to millimetres and hands it to its
// HandSegmenter (include/handtrack/observation_builder.hpp, hand_segmenter.hpp,
// docs/observation.md); the built-in segmenters are in skin_segmenter.cpp and
// surface_segmenter.cpp. All scratch images are kept between frames, so a builder that is used
// frame after frame allocates nothing once warm.
#include <handtrack/errors.hpp>
#include <handtrack/observation_builder.hpp>

#include "core/option_error.hpp"

#include "segment/builtin_segmenters.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace handtrack {

namespace {

std::string typeName(const cv::Mat& m) {
  static const char* const kDepths[] = {"8U", "8S", "16U", "16S", "32S", "32F", "64F", "16F"};
  return std::string(kDepths[m.depth()]) + "C" + std::to_string(m.channels());
}

void checkSize(const cv::Mat& image, const char* what, const CameraIntrinsics& camera,
               const char* function) {
  if (image.empty()) throw InvalidArgument(std::string(function) + ": the " + what + " is empty");
  if (image.cols != camera.width || image.rows != camera.height) {
    std::ostringstream msg;
    msg << function << ": the " << what << " is " << image.cols << "x" << image.rows
        << " but the camera is " << camera.width << "x" << camera.height;
    throw InvalidArgument(msg.str());
  }
}

// The depth image in millimetres (32FC1, 0 = no reading); InvalidArgument for a wrong type or
// a float reading that is NaN, infinite or negative.
void convertDepth(const cv::Mat& depth, double depth_unit_mm, cv::Mat& depth_mm) {
  const int w = depth.cols;
  const int h = depth.rows;
  depth_mm.create(h, w, CV_32FC1);
  if (depth.type() == CV_16UC1) {
    const auto unit = static_cast<float>(depth_unit_mm);
    for (int y = 0; y < h; ++y) {
      const std::uint16_t* s = depth.ptr<std::uint16_t>(y);
      float* d = depth_mm.ptr<float>(y);
      for (int x = 0; x < w; ++x) d[x] = static_cast<float>(s[x]) * unit;
    }
    return;
  }
  if (depth.type() == CV_32FC1) {
    for (int y = 0; y < h; ++y) {
      const float* s = depth.ptr<float>(y);
      float* d = depth_mm.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const float v = s[x];
        if (!(v >= 0.0F) || !std::isfinite(v)) {
          std::ostringstream msg;
          msg << "ObservationBuilder: float depth must be finite and >= 0 mm (0 = no reading), got "
              << v << " at pixel (" << x << ", " << y << "); set missing readings to 0";
          throw InvalidArgument(msg.str());
        }
        d[x] = v;
      }
    }
    return;
  }
  throw InvalidArgument(
      "ObservationBuilder: the depth image must be 16UC1 (in depth_unit_mm "
      "units) or 32FC1 (mm), got " +
      typeName(depth) + (depth.depth() == CV_8U ? " (8-bit depth cannot hold millimetres)" : ""));
}

}  // namespace

const char* toString(SegmentationMethod method) {
  switch (method) {
    case SegmentationMethod::kSkin:
      return "skin";
    case SegmentationMethod::kDepth:
      return "depth";
    case SegmentationMethod::kCombined:
      return "combined";
  }
  return "unknown";
}

SegmentationMethod parseSegmentationMethod(const std::string& text) {
  for (SegmentationMethod m :
       {SegmentationMethod::kSkin, SegmentationMethod::kDepth, SegmentationMethod::kCombined}) {
    if (text == toString(m)) return m;
  }
  throw InvalidArgument("unknown segmentation method \"" + text +
                        "\": choose skin, depth or combined");
}

const char* toString(WristCut cut) {
  switch (cut) {
    case WristCut::kNone:
      return "none";
    case WristCut::kPrior:
      return "prior";
    case WristCut::kShape:
      return "shape";
  }
  return "unknown";
}

HandPrior HandPrior::fromPose(const HandModel& model, const HandPose& pose) {
  HandPrior prior(pose.position());
  // On the stack: the tracker asks for a prior every frame, and a frame must not allocate.
  std::array<Eigen::Vector3f, HandModel::kNumKeypoints> k;
  model.computeKeypoints(&pose, 1, k.data());
  const Eigen::Vector3d wrist = k[0].cast<double>();
  const Eigen::Vector3d axis = k[9].cast<double>() - wrist;  // wrist -> middle finger MCP
  if (axis.norm() > 0.0) {
    prior.wrist_mm = wrist;
    prior.wrist_direction = axis.normalized();
  }
  return prior;
}

void HandPrior::validate() const {
  if (!position_mm.allFinite() || !(position_mm.z() > 0.0)) {
    std::ostringstream msg;
    msg << "HandPrior: the previous hand position must be finite with z > 0, got ("
        << position_mm.transpose() << ")";
    throw InvalidArgument(msg.str());
  }
  if (wrist_mm.has_value() != wrist_direction.has_value()) {
    throw InvalidArgument("HandPrior: wrist_mm and wrist_direction must be given together");
  }
  if (wrist_mm) {
    if (!wrist_mm->allFinite()) throw InvalidArgument("HandPrior: wrist_mm is not finite");
    if (!wrist_direction->allFinite() || std::abs(wrist_direction->norm() - 1.0) > 1e-6) {
      std::ostringstream msg;
      msg << "HandPrior: wrist_direction must be a unit vector, got ("
          << wrist_direction->transpose() << ")";
      throw InvalidArgument(msg.str());
    }
  }
}

double handLengthMm(const HandModel& model) {
  const auto length = [](const HandModel& m) {
    const std::vector<Eigen::Vector3f> k = m.keypoints(HandPose());
    return static_cast<double>((k[12] - k[0]).norm());
  };
  static const double default_length = length(HandModel());
  return ObservationBuilderOptions().hand_length_mm * length(model) / default_length;
}

void ObservationBuilderOptions::validate() const {
  skin.validate();
  auto fail = [](const char* field, double value, const char* need) {
    detail::failOption("ObservationBuilderOptions", field, need, value);
  };
  if (dilation_radius_px < 0 || dilation_radius_px > 100) {
    fail("dilation_radius_px", dilation_radius_px, "in [0, 100]");
  }
  if (!(depth_window_mm > 0.0) || !std::isfinite(depth_window_mm)) {
    fail("depth_window_mm", depth_window_mm, "finite and > 0");
  }
  if (roi_margin_px < 0) fail("roi_margin_px", roi_margin_px, ">= 0");
  if (min_blob_pixels < 1) fail("min_blob_pixels", min_blob_pixels, ">= 1");
  if (min_depth_pixels < 1) fail("min_depth_pixels", min_depth_pixels, ">= 1");
  if (!(depth_unit_mm > 0.0) || !std::isfinite(depth_unit_mm)) {
    fail("depth_unit_mm", depth_unit_mm, "finite and > 0");
  }
  if (method != SegmentationMethod::kSkin && method != SegmentationMethod::kDepth &&
      method != SegmentationMethod::kCombined) {
    fail("method", static_cast<double>(static_cast<int>(method)), "skin, depth or combined");
  }
  auto positive = [&](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) fail(field, v, "finite and > 0");
  };
  positive("surface_jump_mm", surface_jump_mm);
  if (!(surface_jump_fraction >= 0.0) || !std::isfinite(surface_jump_fraction)) {
    fail("surface_jump_fraction", surface_jump_fraction, "finite and >= 0");
  }
  if (min_surface_cells < 1) fail("min_surface_cells", min_surface_cells, ">= 1");
  positive("prior_gate_mm", prior_gate_mm);
  positive("hand_radius_mm", hand_radius_mm);
  positive("search_radius_mm", search_radius_mm);
  if (!(min_hand_area_mm2 >= 0.0) || !std::isfinite(min_hand_area_mm2)) {
    fail("min_hand_area_mm2", min_hand_area_mm2, "finite and >= 0");
  }
  if (!(max_hand_area_mm2 > min_hand_area_mm2) || !std::isfinite(max_hand_area_mm2)) {
    fail("max_hand_area_mm2", max_hand_area_mm2, "finite and > min_hand_area_mm2");
  }
  if (!(min_skin_fraction >= 0.0 && min_skin_fraction <= 1.0)) {
    fail("min_skin_fraction", min_skin_fraction, "in [0, 1]");
  }
  if (min_skin_pixels < 1) fail("min_skin_pixels", min_skin_pixels, ">= 1");
  positive("max_frontier_mm", max_frontier_mm);
  if (!(attach_behind_mm >= 0.0) || !std::isfinite(attach_behind_mm)) {
    fail("attach_behind_mm", attach_behind_mm, "finite and >= 0");
  }
  if (!(min_seed_depth_mm >= 0.0) || !std::isfinite(min_seed_depth_mm)) {
    fail("min_seed_depth_mm", min_seed_depth_mm, "finite and >= 0");
  }
  if (max_seeds < 1) fail("max_seeds", max_seeds, ">= 1");
  positive("skin_search_depth_mm", skin_search_depth_mm);
  if (max_skin_candidates < 1) fail("max_skin_candidates", max_skin_candidates, ">= 1");
  if (!(wrist_search_mm >= 0.0 && wrist_search_mm <= 200.0)) {
    fail("wrist_search_mm", wrist_search_mm, "in [0, 200]");
  }
  if (!(wrist_margin_mm >= 0.0) || !std::isfinite(wrist_margin_mm)) {
    fail("wrist_margin_mm", wrist_margin_mm, "finite and >= 0");
  }
  if (!(hand_length_mm > 0.0 && hand_length_mm <= 500.0)) {
    fail("hand_length_mm", hand_length_mm, "in (0, 500]");
  }
  if (min_truncation_pixels < 1) fail("min_truncation_pixels", min_truncation_pixels, ">= 1");
}

HandSegmenter::~HandSegmenter() = default;

const cv::Mat& HandSegmenter::surfaceCells() const {
  static const cv::Mat kEmpty;
  return kEmpty;
}

std::unique_ptr<HandSegmenter> createHandSegmenter(SegmentationMethod method,
                                                   const ObservationBuilderOptions& options,
                                                   const SkinDetector& detector) {
  switch (method) {
    case SegmentationMethod::kSkin:
      return std::make_unique<detail::SkinSegmenter>(options, detector);
    case SegmentationMethod::kDepth:
    case SegmentationMethod::kCombined:
      return std::make_unique<detail::SurfaceSegmenter>(method, options, detector);
  }
  throw InvalidArgument("createHandSegmenter: unknown segmentation method " +
                        std::to_string(static_cast<int>(method)) +
                        ": choose skin, depth or combined");
}

// What a builder keeps between frames: its segmenter, the skin steps for buildFromMask() (made on
// first use), the depth in millimetres, and which of the two ran last (whose stage images the
// last*() accessors return).
struct ObservationBuilder::Impl {
  std::unique_ptr<HandSegmenter> segmenter;
  std::unique_ptr<detail::SkinSegmenter> mask_steps;
  cv::Mat depth_mm;
  const HandSegmenter* last = nullptr;

  const HandSegmenter& lastRun() const { return last != nullptr ? *last : *segmenter; }
};

ObservationBuilder::ObservationBuilder(ObservationBuilderOptions options, SkinDetector detector)
    : options_(options), detector_(std::move(detector)), impl_(std::make_unique<Impl>()) {
  options_.validate();
  impl_->segmenter = createHandSegmenter(options_.method, options_, detector_);
}

ObservationBuilder::ObservationBuilder(ObservationBuilderOptions options,
                                       std::unique_ptr<HandSegmenter> segmenter,
                                       SkinDetector detector)
    : options_(options), detector_(std::move(detector)), impl_(std::make_unique<Impl>()) {
  options_.validate();
  if (!segmenter) throw InvalidArgument("ObservationBuilder: the segmenter is null");
  impl_->segmenter = std::move(segmenter);
}

ObservationBuilder::~ObservationBuilder() = default;
ObservationBuilder::ObservationBuilder(ObservationBuilder&&) noexcept = default;
ObservationBuilder& ObservationBuilder::operator=(ObservationBuilder&&) noexcept = default;

ObservationBuilder::ObservationBuilder(const ObservationBuilder& other)
    : options_(other.options_), detector_(other.detector_), impl_(std::make_unique<Impl>()) {
  impl_->segmenter = other.impl_ ? other.impl_->segmenter->clone()
                                 : createHandSegmenter(options_.method, options_, detector_);
}

ObservationBuilder& ObservationBuilder::operator=(const ObservationBuilder& other) {
  if (this != &other) *this = ObservationBuilder(other);
  return *this;
}

ObservationBuilder::Impl& ObservationBuilder::impl() {
  if (!impl_) {  // a moved-from builder: segments with options.method's built-in again
    impl_ = std::make_unique<Impl>();
    impl_->segmenter = createHandSegmenter(options_.method, options_, detector_);
  }
  return *impl_;
}

const HandSegmenter& ObservationBuilder::segmenter() const {
  if (!impl_) throw InvalidArgument("ObservationBuilder::segmenter: the builder was moved from");
  return *impl_->segmenter;
}

const cv::Mat& ObservationBuilder::lastSkinMask() const {
  static const cv::Mat kEmpty;
  return impl_ ? impl_->lastRun().skinMask() : kEmpty;
}

const cv::Mat& ObservationBuilder::lastBlob() const {
  static const cv::Mat kEmpty;
  return impl_ ? impl_->lastRun().region() : kEmpty;
}

const cv::Mat& ObservationBuilder::lastDilatedBlob() const {
  static const cv::Mat kEmpty;
  return impl_ ? impl_->lastRun().keptRegion() : kEmpty;
}

const cv::Mat& ObservationBuilder::lastSurfaceCells() const {
  static const cv::Mat kEmpty;
  return impl_ ? impl_->segmenter->surfaceCells() : kEmpty;
}

void ObservationBuilder::build(const cv::Mat& color, const cv::Mat& depth,
                               const CameraIntrinsics& camera, Observation& out,
                               const std::optional<HandPrior>& prior, BuildReport* report) {
  camera.validate();
  Impl& st = impl();
  HandSegmenter& segmenter = *st.segmenter;
  if (color.empty() && segmenter.needsColor()) {
    throw InvalidArgument(
        "ObservationBuilder::build: the skin method needs a colour image; for depth-only frames "
        "use the depth or combined method");
  }
  if (!color.empty() && segmenter.usesColor()) {  // kDepth ignores it
    checkSize(color, "colour image", camera, "ObservationBuilder::build");
    if (color.type() != CV_8UC3) {
      throw InvalidArgument("ObservationBuilder::build: the colour image must be 8UC3 (BGR), got " +
                            typeName(color));
    }
  }
  checkSize(depth, "depth image", camera, "ObservationBuilder::build");
  if (prior) prior->validate();
  convertDepth(depth, options_.depth_unit_mm, st.depth_mm);
  BuildReport r;
  segmenter.segment({color, st.depth_mm, camera, prior}, out, r);
  st.last = &segmenter;
  if (report != nullptr) *report = r;
}

Observation ObservationBuilder::build(const cv::Mat& color, const cv::Mat& depth,
                                      const CameraIntrinsics& camera,
                                      const std::optional<HandPrior>& prior, BuildReport* report) {
  Observation out;
  build(color, depth, camera, out, prior, report);
  return out;
}

void ObservationBuilder::buildFromMask(const cv::Mat& hand_mask, const cv::Mat& depth,
                                       const CameraIntrinsics& camera, Observation& out,
                                       const std::optional<HandPrior>& prior, BuildReport* report) {
  camera.validate();
  checkSize(hand_mask, "hand mask", camera, "ObservationBuilder::buildFromMask");
  if (hand_mask.type() != CV_8UC1) {
    throw InvalidArgument("ObservationBuilder::buildFromMask: the hand mask must be 8UC1, got " +
                          typeName(hand_mask));
  }
  checkSize(depth, "depth image", camera, "ObservationBuilder::buildFromMask");
  Impl& st = impl();
  if (!st.mask_steps) st.mask_steps = std::make_unique<detail::SkinSegmenter>(options_, detector_);
  if (prior) prior->validate();
  convertDepth(depth, options_.depth_unit_mm, st.depth_mm);
  const cv::Mat no_color;
  BuildReport r;
  st.mask_steps->segmentCandidates(hand_mask, /*hysteresis=*/false,
                                   {no_color, st.depth_mm, camera, prior}, out, r);
  st.last = st.mask_steps.get();
  if (report != nullptr) *report = r;
}

}  // namespace handtrack
