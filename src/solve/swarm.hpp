// Internal pieces shared by the Tracker and the PoseInitializer: seeded normal draws, and the
// adapter that turns a PSO generation (rows of 27 doubles) into HandPoses scored by the
// Objective.
#pragma once

#include <handtrack/hand_pose.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/pso_optimizer.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace handtrack::detail {

// Standard normal draws from raw 64-bit output (Box–Muller), so results do not depend on the
// standard library's distribution implementation.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// A seed derived from a base seed and a counter (golden-ratio increments, then splitmix64), so
// neighbouring counters give unrelated streams.
inline std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t counter) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (counter + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

inline HandPose normalised(const HandPose& pose) {
  HandPose p = pose;
  p.setOrientation(pose.orientation());
  return p;
}

// Scores PSO generations with an Objective. A swarm member can reach a (near-)zero quaternion
// only near the centre of the quaternion box; it is scored +inf instead of failing the frame.
class PoseScorer {
 public:
  explicit PoseScorer(Objective& objective) : objective_(objective) {}

  BatchObjective function() {
    return [this](const double* x, std::size_t count, std::size_t dim, double* costs) {
      if (poses_.size() < count) poses_.resize(count);
      if (degenerate_.size() < count) degenerate_.resize(count);
      for (std::size_t p = 0; p < count; ++p) {
        poses_[p] = HandPose::fromData(x + p * dim, dim);
        degenerate_[p] = static_cast<char>(!(poses_[p].quaternion().norm() > 1e-9));
        if (degenerate_[p]) poses_[p].setOrientation(Eigen::Quaterniond::Identity());
      }
      objective_.evaluate(poses_.data(), count, costs);
      for (std::size_t p = 0; p < count; ++p) {
        if (degenerate_[p]) costs[p] = std::numeric_limits<double>::infinity();
      }
    };
  }

 private:
  Objective& objective_;
  std::vector<HandPose> poses_;
  std::vector<char> degenerate_;
};

// Fills `population` (27 × n) with `centre` as particle 0 and Gaussian perturbations of it
// (σ per position axis, per quaternion component, per angle) for the others, clamped to the box.
inline void seedPopulation(const HandPose& centre, int n, double sigma_position,
                           double sigma_quaternion, double sigma_angle, Normal& normal,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           Eigen::MatrixXd& population) {
  population.resize(HandPose::kNumParameters, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < HandPose::kNumParameters; ++i) {
      double v = centre[i];
      if (j > 0) {
        const double sigma = i < 3 ? sigma_position : i < 7 ? sigma_quaternion : sigma_angle;
        v += sigma * normal();
      }
      population(i, j) = std::min(std::max(v, lower[i]), upper[i]);
    }
  }
}

}  // namespace handtrack::detail
