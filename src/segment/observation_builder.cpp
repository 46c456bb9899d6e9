// ObservationBuilder: skin detection → largest blob → dilation → depth window → ROI
// (include/handtrack/observation_builder.hpp, docs/observation.md).
//
// Cost per 640 × 480 frame is dominated by one pass of skin classification and one
// connected-component labelling over the whole image; everything after that works inside the
// bounding box of the kept blob. All scratch images are members, so a builder that is used
// frame after frame allocates nothing once warm.
#include <handtrack/errors.hpp>
#include <handtrack/observation_builder.hpp>

#include "segment/depth_segmentation.hpp"
#include "segment/wrist_cut.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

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

// The end of every method: with at least min_depth_pixels kept readings (r.depth_pixels), the
// hand is found, its centroid is sum / readings and the ROI the box [x0, x1] x [y0, y1] grown by
// the margin; with fewer, the observation is cleared (no hand). Returns whether a hand was found.
bool acceptRegion(const ObservationBuilderOptions& o, const Eigen::Vector3d& sum, int x0, int y0,
                  int x1, int y1, Observation& out, BuildReport& r) {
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

void ObservationBuilderOptions::validate() const {
  skin.validate();
  auto fail = [](const char* field, double value, const char* need) {
    std::ostringstream msg;
    msg << "ObservationBuilderOptions::" << field << " must be " << need << ", got " << value;
    throw InvalidArgument(msg.str());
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

struct ObservationBuilder::DepthState {
  detail::DepthSegmenter segmenter;
  detail::WristCutter cutter;
  cv::Mat empty;
};

ObservationBuilder::ObservationBuilder(ObservationBuilderOptions options, SkinDetector detector)
    : options_(options),
      detector_(std::move(detector)),
      depth_state_(std::make_unique<DepthState>()) {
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

ObservationBuilder::~ObservationBuilder() = default;
ObservationBuilder::ObservationBuilder(ObservationBuilder&&) noexcept = default;
ObservationBuilder& ObservationBuilder::operator=(ObservationBuilder&&) noexcept = default;

ObservationBuilder::ObservationBuilder(const ObservationBuilder& other)
    : options_(other.options_),
      detector_(other.detector_),
      kernel_(other.kernel_.clone()),
      depth_state_(std::make_unique<DepthState>()) {}

ObservationBuilder& ObservationBuilder::operator=(const ObservationBuilder& other) {
  if (this != &other) *this = ObservationBuilder(other);
  return *this;
}

const cv::Mat& ObservationBuilder::lastSurfaceCells() const {
  static const cv::Mat kEmpty;
  if (!depth_state_ || options_.method == SegmentationMethod::kSkin) return kEmpty;
  return depth_state_->segmenter.cellLabels();
}

void ObservationBuilder::build(const cv::Mat& color, const cv::Mat& depth,
                               const CameraIntrinsics& camera, Observation& out,
                               const std::optional<HandPrior>& prior, BuildReport* report) {
  camera.validate();
  const bool skin_method = options_.method == SegmentationMethod::kSkin;
  if (color.empty() && skin_method) {
    throw InvalidArgument(
        "ObservationBuilder::build: the skin method needs a colour image; for depth-only frames "
        "use the depth or combined method");
  }
  if (!color.empty() && options_.method != SegmentationMethod::kDepth) {  // kDepth ignores it
    checkSize(color, "colour image", camera, "ObservationBuilder::build");
    if (color.type() != CV_8UC3) {
      throw InvalidArgument("ObservationBuilder::build: the colour image must be 8UC3 (BGR), got " +
                            typeName(color));
    }
  }
  checkSize(depth, "depth image", camera, "ObservationBuilder::build");
  if (!skin_method) {
    if (prior) prior->validate();
    if (!depth_state_) depth_state_ = std::make_unique<DepthState>();  // a moved-from builder
    convertDepth(depth);
    segmentDepth(options_.method == SegmentationMethod::kCombined ? color : depth_state_->empty,
                 camera, out, prior, report);
    return;
  }
  // Classes 0 / 1 / 2 (below low, between, above high): the candidates are the non-zero
  // pixels, and the components holding a 2 are the skin regions (hysteresis).
  detector_.classify(color, options_.skin, classes_);
  segment(classes_, /*hysteresis=*/true, depth, camera, out, prior, report);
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
  segment(hand_mask, /*hysteresis=*/false, depth, camera, out, prior, report);
}

void ObservationBuilder::convertDepth(const cv::Mat& depth) {
  const int w = depth.cols;
  const int h = depth.rows;
  depth_mm_.create(h, w, CV_32FC1);
  if (depth.type() == CV_16UC1) {
    const auto unit = static_cast<float>(options_.depth_unit_mm);
    for (int y = 0; y < h; ++y) {
      const std::uint16_t* s = depth.ptr<std::uint16_t>(y);
      float* d = depth_mm_.ptr<float>(y);
      for (int x = 0; x < w; ++x) d[x] = static_cast<float>(s[x]) * unit;
    }
    return;
  }
  if (depth.type() == CV_32FC1) {
    for (int y = 0; y < h; ++y) {
      const float* s = depth.ptr<float>(y);
      float* d = depth_mm_.ptr<float>(y);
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

void ObservationBuilder::segment(const cv::Mat& candidates, bool hysteresis, const cv::Mat& depth,
                                 const CameraIntrinsics& camera, Observation& out,
                                 const std::optional<HandPrior>& prior, BuildReport* report) {
  if (prior) prior->validate();
  convertDepth(depth);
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
    if (report != nullptr) *report = r;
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
    const float* d = depth_mm_.ptr<float>(y);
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
    const float* d = depth_mm_.ptr<float>(y);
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
  acceptRegion(options_, sum, x0, y0, x1, y1, out, r);
  finish();
}

void ObservationBuilder::segmentDepth(const cv::Mat& color, const CameraIntrinsics& camera,
                                      Observation& out, const std::optional<HandPrior>& prior,
                                      BuildReport* report) {
  const int w = camera.width;
  const int h = camera.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  BuildReport r;
  r.method = options_.method;
  out.camera = camera;
  out.depth.assign(n, 0.0F);
  out.skin.assign(n, 0);
  out.roi = {0, 0, w, h};
  auto finish = [&] {
    r.roi = out.roi;
    if (report != nullptr) *report = r;
  };

  DepthState& st = *depth_state_;
  cv::Rect box;
  detail::SurfaceChoice choice;
  st.segmenter.segment(depth_mm_, color, /*use_skin=*/!color.empty(), detector_, options_.skin,
                       camera, prior, options_, blob_, box, choice);
  r.surfaces = choice.surfaces;
  r.candidates = choice.candidates;
  r.from_prior = choice.from_prior;
  r.skin_seen = choice.skin_seen;
  r.skin_fraction = choice.skin_fraction;
  r.fell_back_to_depth =
      options_.method == SegmentationMethod::kCombined && !choice.from_prior && !choice.skin_seen;
  r.area_mm2 = choice.area_mm2;
  r.blobs = choice.surfaces;
  blob_.copyTo(dilated_);
  if (color.empty()) {
    skin_.release();
  } else {
    skin_.create(h, w, CV_8UC1);
    detail::zeroImage(skin_);
  }
  if (!choice.found) {
    finish();
    return;
  }
  r.blob_pixels = cv::countNonZero(blob_(box));

  detail::WristCutResult cut;
  if (options_.cut_wrist) {
    st.cutter.cut(depth_mm_, camera, prior, choice.from_prior, options_, dilated_, box, cut);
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
    const float* d = depth_mm_.ptr<float>(y);
    const std::uint8_t* k = dilated_.ptr<std::uint8_t>(y);
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    std::uint8_t* sk = color.empty() ? nullptr : skin_.ptr<std::uint8_t>(y);
    const std::uint8_t* c = color.empty() ? nullptr : color.ptr<std::uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (sk != nullptr) {
        const std::uint8_t* p = c + 3 * x;
        sk[x] =
            detail::colorIsInformative(p[0], p[1], p[2]) &&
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

}  // namespace handtrack
