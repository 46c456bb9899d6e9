#include <handtrack/errors.hpp>
#include <handtrack/eval/metrics.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <sstream>

namespace handtrack::eval {

namespace {

// Mean distance between keypoints [first, HandModel::kNumKeypoints) of the two poses.
double meanKeypointDistance(const HandModel& estimate_model, const HandPose& estimate,
                            const HandModel& truth_model, const HandPose& truth, int first) {
  std::array<Eigen::Vector3f, HandModel::kNumKeypoints> a;
  std::array<Eigen::Vector3f, HandModel::kNumKeypoints> b;
  estimate_model.computeKeypoints(&estimate, 1, a.data());
  truth_model.computeKeypoints(&truth, 1, b.data());
  double sum = 0.0;
  for (int i = first; i < HandModel::kNumKeypoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    sum += (a[k].cast<double>() - b[k].cast<double>()).norm();
  }
  return sum / static_cast<double>(HandModel::kNumKeypoints - first);
}

// Linear interpolation at position q·(n − 1) of the sorted values.
double sortedPercentile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

}  // namespace

double percentile(std::vector<double> values, double q) {
  if (values.empty()) throw InvalidArgument("eval::percentile: values is empty");
  if (!(q >= 0.0 && q <= 1.0)) {
    throw InvalidArgument("eval::percentile: q must be in [0, 1], got " + std::to_string(q));
  }
  std::sort(values.begin(), values.end());
  return sortedPercentile(values, q);
}

double phalanxEndpointError(const HandModel& model, const HandPose& estimate,
                            const HandPose& truth) {
  // Phalanx end point i is keypoint i + 1, so the end points are keypoints 1..20.
  static_assert(HandModel::phalanxEndpointKeypoint(0) == 1 &&
                    HandModel::phalanxEndpointKeypoint(HandModel::kNumPhalanxEndpoints - 1) ==
                        HandModel::kNumKeypoints - 1,
                "phalanx end points are keypoints 1..20");
  return meanKeypointDistance(model, estimate, model, truth, HandModel::phalanxEndpointKeypoint(0));
}

double keypointError(const HandModel& model, const HandPose& estimate, const HandPose& truth) {
  return meanKeypointDistance(model, estimate, model, truth, 0);
}

double phalanxEndpointError(const HandModel& estimate_model, const HandPose& estimate,
                            const HandModel& truth_model, const HandPose& truth) {
  return meanKeypointDistance(estimate_model, estimate, truth_model, truth,
                              HandModel::phalanxEndpointKeypoint(0));
}

double keypointError(const HandModel& estimate_model, const HandPose& estimate,
                     const HandModel& truth_model, const HandPose& truth) {
  return meanKeypointDistance(estimate_model, estimate, truth_model, truth, 0);
}

SequenceError summarize(const std::vector<double>& per_frame) {
  if (per_frame.empty()) {
    throw InvalidArgument("eval::summarize: per_frame must not be empty, got 0 values");
  }
  for (std::size_t i = 0; i < per_frame.size(); ++i) {
    if (!std::isfinite(per_frame[i]) || per_frame[i] < 0.0) {
      std::ostringstream msg;
      msg << "eval::summarize: per_frame[" << i << "] must be finite and >= 0, got "
          << per_frame[i];
      throw InvalidArgument(msg.str());
    }
  }
  SequenceError out;
  out.per_frame = per_frame;
  std::vector<double> sorted = per_frame;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (double v : sorted) sum += v;
  out.mean = sum / static_cast<double>(sorted.size());
  out.median = sortedPercentile(sorted, 0.5);
  out.p90 = sortedPercentile(sorted, 0.9);
  out.max = sorted.back();
  return out;
}

}  // namespace handtrack::eval
