// The wrist cut (wrist_cut.hpp).
#include "segment/wrist_cut.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace handtrack::detail {

namespace {
// Slices within this of the narrowest one's width count as equally narrow, mm.
constexpr double kWidthTolerance = 5.0;
// The region's end on the arm side narrows where the grown part ends (it is cut out by a
// geodesic disc): slices this close to that end are not candidates, mm.
constexpr double kEndMarginMm = 40.0;
// While tracking, the region must reach this far behind the previous wrist plane to hold a
// forearm worth cutting, mm.
constexpr double kForearmEvidenceMm = 15.0;
}  // namespace

void WristCutter::resetProfile(int slices) {
  lo_.assign(static_cast<std::size_t>(slices), std::numeric_limits<float>::infinity());
  hi_.assign(static_cast<std::size_t>(slices), -std::numeric_limits<float>::infinity());
  count_.assign(static_cast<std::size_t>(slices), 0);
}

void WristCutter::addToProfile(int k, float across) {
  if (k < 0 || k >= static_cast<int>(count_.size())) return;
  const auto i = static_cast<std::size_t>(k);
  lo_[i] = std::min(lo_[i], across);
  hi_[i] = std::max(hi_[i], across);
  ++count_[i];
}

double WristCutter::smoothedWidth(int k) const {
  auto width = [&](int j) -> double {
    if (j < 0 || j >= static_cast<int>(count_.size()) || count_[static_cast<std::size_t>(j)] < 3) {
      return std::numeric_limits<double>::infinity();
    }
    return static_cast<double>(hi_[static_cast<std::size_t>(j)] - lo_[static_cast<std::size_t>(j)]);
  };
  return (width(k - 1) + width(k) + width(k + 1)) / 3.0;
}

void WristCutter::cut(const cv::Mat& depth_mm, const CameraIntrinsics& camera,
                      const std::optional<HandPrior>& prior, bool use_prior,
                      const ObservationBuilderOptions& options, cv::Mat& region,
                      const cv::Rect& box, WristCutResult& result) {
  result = WristCutResult();
  if (box.empty()) return;
  const int w = camera.width;
  const int h = camera.height;

  // The region's readings as 3D points (mm) and pixel indices. Reserved for the whole image
  // once per image size (address space only: untouched pages stay out of resident memory), so
  // that a region larger than any before does not allocate in the middle of a run.
  const auto image_pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (points_.capacity() < image_pixels) {
    points_.reserve(image_pixels);
    pixels_.reserve(image_pixels);
  }
  points_.clear();
  pixels_.clear();
  for (int y = box.y; y < box.y + box.height; ++y) {
    const float* d = depth_mm.ptr<float>(y);
    const std::uint8_t* r = region.ptr<std::uint8_t>(y);
    const float v = static_cast<float>((y - camera.cy) / camera.fy);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (r[x] == 0) continue;
      const float z = d[x];
      const float u = static_cast<float>((x - camera.cx) / camera.fx);
      points_.emplace_back(u * z, v * z, z);
      pixels_.push_back(y * w + x);
    }
  }
  if (points_.size() < 10) return;

  auto drop = [&](auto keep) {
    std::uint8_t* base = region.ptr<std::uint8_t>(0);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (!keep(points_[i])) {
        base[pixels_[i]] = 0;
        ++result.removed;
      }
    }
  };

  if (use_prior && prior && prior->wrist_mm) {
    // Along the previous pose's long axis, the narrowest 5 mm slice within wrist_search_mm of
    // its wrist plane: the plane alone would follow an estimate that slid down the forearm (the
    // forearm it uncovers pulls the next estimate further), the narrowing is anatomical.
    const Eigen::Vector3f wp = prior->wrist_mm->cast<float>();
    const Eigen::Vector3f n = prior->wrist_direction->cast<float>();
    // The width is measured across n within the plane seen by the camera.
    Eigen::Vector3f across = n.cross(wp.normalized());
    if (across.norm() < 1e-3F) across = n.unitOrthogonal();
    across.normalize();
    constexpr float kSlice = 5.0F;
    const auto reach = static_cast<float>(options.wrist_search_mm);
    const int slices = 2 * static_cast<int>(std::ceil(reach / kSlice)) + 1;
    resetProfile(slices);
    const int middle = slices / 2;
    // Nothing to cut when the region ends at the previous wrist: no forearm in view.
    float reach_back = 0.0F;
    for (const auto& p : points_) reach_back = std::min(reach_back, (p - wp).dot(n));
    if (reach_back > -static_cast<float>(kForearmEvidenceMm)) return;
    for (const auto& p : points_) {
      const float along = (p - wp).dot(n);
      if (std::abs(along) > reach + kSlice) continue;  // (also keeps the cast below in range)
      const int k = middle + static_cast<int>(std::floor(along / kSlice + 0.5F));
      addToProfile(k, (p - wp).dot(across));
    }
    auto smoothed = [&](int k) { return smoothedWidth(k); };
    int best = middle;
    double best_width = std::numeric_limits<double>::infinity();
    for (int k = 0; k < slices; ++k) {
      if (smoothed(k) < best_width) {
        best_width = smoothed(k);
        best = k;
      }
    }
    if (!std::isfinite(best_width)) return;  // no slice near the previous wrist: no cut
    // A forearm narrows only slowly toward the wrist: of the slices as narrow as the narrowest
    // (within kWidthTolerance), the cut is at the one nearest the hand, where the palm begins.
    while (best + 1 < slices && smoothed(best + 1) <= best_width + kWidthTolerance) ++best;
    // The plane between that slice and the wider one toward the hand.
    const float cut = (static_cast<float>(best - middle) + 0.5F) * kSlice -
                      static_cast<float>(options.wrist_margin_mm);
    result.kind = WristCut::kPrior;
    result.point = (wp + (cut + static_cast<float>(options.wrist_margin_mm)) * n).cast<double>();
    result.direction = *prior->wrist_direction;
    drop([&](const Eigen::Vector3f& p) { return (p - wp).dot(n) >= cut; });
    return;
  }

  // Shape: principal axes of the readings.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points_) mean += p.cast<double>();
  mean /= static_cast<double>(points_.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points_) {
    const Eigen::Vector3d q = p.cast<double>() - mean;
    cov += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d a = eig.eigenvectors().col(2);  // largest eigenvalue last
  const Eigen::Vector3d b = eig.eigenvectors().col(1);
  const Eigen::Vector3f af = a.cast<float>();
  const Eigen::Vector3f bf = b.cast<float>();
  const Eigen::Vector3f mf = mean.cast<float>();

  float s_min = std::numeric_limits<float>::infinity();
  float s_max = -s_min;
  double trunc_sum = 0.0;
  std::int64_t trunc_count = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const float s = (points_[i] - mf).dot(af);
    s_min = std::min(s_min, s);
    s_max = std::max(s_max, s);
    const int px = pixels_[i] % w;
    const int py = pixels_[i] / w;
    const bool border = px == 0 || py == 0 || px == w - 1 || py == h - 1;
    if (border || region.ptr<std::uint8_t>(0)[pixels_[i]] == 2) {
      trunc_sum += static_cast<double>(s);
      ++trunc_count;
    }
  }
  const double extent = static_cast<double>(s_max - s_min);
  const double L = options.hand_length_mm;
  if (extent < 0.8 * L) return;  // shorter than a hand: nothing to cut
  double sign;                   // +1: the arm is at the s_max end
  if (trunc_count >= options.min_truncation_pixels) {
    sign = trunc_sum / static_cast<double>(trunc_count) > 0.5 * static_cast<double>(s_min + s_max)
               ? 1.0
               : -1.0;
  } else {
    if (extent <= 1.2 * L) return;
    // The deeper end is the arm's (it goes back toward the body).
    sign = a.z() > 0.0 ? 1.0 : -1.0;
  }
  const double tip = static_cast<double>(sign > 0 ? s_min : s_max);  // the fingertip end

  // Width profile from the tip: 5 mm slices.
  constexpr double kSlice = 5.0;
  const double reach = std::min(extent, 1.3 * L);
  const int slices = static_cast<int>(std::ceil(reach / kSlice)) + 1;
  resetProfile(slices);
  for (const auto& p : points_) {
    const auto s = static_cast<double>((p - mf).dot(af));
    const double from_tip = sign * (s - tip);
    const int k = static_cast<int>(from_tip / kSlice);
    addToProfile(k, (p - mf).dot(bf));
  }
  const int k_first = static_cast<int>(0.45 * L / kSlice);
  const int k_last = std::min(static_cast<int>(1.15 * L / kSlice),
                              static_cast<int>((extent - kEndMarginMm) / kSlice));
  auto smoothed = [&](int k) { return smoothedWidth(k); };
  int best = -1;
  double best_width = std::numeric_limits<double>::infinity();
  for (int k = k_first; k <= k_last; ++k) {
    if (smoothed(k) < best_width) {
      best_width = smoothed(k);
      best = k;
    }
  }
  if (best < 0 || !std::isfinite(best_width)) return;
  // As above: the narrow slice nearest the fingertips.
  while (best - 1 >= k_first && smoothed(best - 1) <= best_width + kWidthTolerance) --best;
  // The plane between that slice and the wider one toward the fingertips.
  const double cut_from_tip = best * kSlice;
  const double s_cut = tip + sign * cut_from_tip;
  result.kind = WristCut::kShape;
  result.direction = -sign * a;  // toward the fingertips
  // The cut plane's point: the mean of the readings of the wrist slice.
  Eigen::Vector3d wsum = Eigen::Vector3d::Zero();
  int wcount = 0;
  for (const auto& p : points_) {
    const double from_tip = sign * (static_cast<double>((p - mf).dot(af)) - tip);
    if (std::abs(from_tip - cut_from_tip) <= kSlice) {
      wsum += p.cast<double>();
      ++wcount;
    }
  }
  result.point = wcount > 0 ? Eigen::Vector3d(wsum / wcount) : Eigen::Vector3d(mean + s_cut * a);
  const auto s_cut_f = static_cast<float>(s_cut);
  const auto sign_f = static_cast<float>(sign);
  drop([&](const Eigen::Vector3f& p) { return sign_f * ((p - mf).dot(af) - s_cut_f) <= 0.0F; });
}

}  // namespace handtrack::detail
