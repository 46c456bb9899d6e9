#include <handtrack/errors.hpp>
#include <handtrack/pso_optimizer.hpp>

#include "core/option_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

namespace handtrack {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

[[noreturn]] void failOption(const char* field, const std::string& value, const char* need) {
  detail::throwBadOption("PSOOptions", field, need, value);
}

template <typename T>
std::string str(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Uniform draws with a fixed, documented conversion, so results do not depend on the standard
// library's distribution implementations (mt19937_64's own sequence is fixed by the standard).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1): the top 53 bits of one 64-bit output.
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform in [lo, hi] (hi only when lo == hi).
  double uniform(double lo, double hi) { return lo + uniform() * (hi - lo); }
  /// Uniform index in [0, n), n ≥ 1: floor(u · n), bias below 2^-53 · n.
  std::size_t index(std::size_t n) {
    const auto i = static_cast<std::size_t>(uniform() * static_cast<double>(n));
    return std::min(i, n - 1);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace

double PSOOptions::constrictionFactor(double c1, double c2) {
  if (!std::isfinite(c1)) failOption("c1", str(c1), "finite");
  if (!std::isfinite(c2)) failOption("c2", str(c2), "finite");
  const double psi = c1 + c2;
  if (!(psi > 4.0)) failOption("c1 + c2", str(psi), "> 4 for the constriction factor");
  return 2.0 / std::abs(2.0 - psi - std::sqrt(psi * psi - 4.0 * psi));
}

void PSOOptions::validate() const {
  if (particles < 1) failOption("particles", str(particles), ">= 1");
  if (generations < 1) failOption("generations", str(generations), ">= 1");
  if (!std::isfinite(c1) || c1 < 0.0) failOption("c1", str(c1), "finite and >= 0");
  if (!std::isfinite(c2) || c2 < 0.0) failOption("c2", str(c2), "finite and >= 0");
  if (!(c1 + c2 > 4.0)) failOption("c1 + c2", str(c1 + c2), "> 4 (constriction, paper Sec. 2.4)");
  for (std::size_t i = 0; i < randomized_dimensions.size(); ++i) {
    const int d = randomized_dimensions[i];
    if (d < 0) {
      failOption("randomized_dimensions", "element " + str(i) + " = " + str(d), ">= 0");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (randomized_dimensions[j] == d) {
        failOption("randomized_dimensions", "dimension " + str(d) + " twice", "distinct");
      }
    }
  }
  if (randomization_period < 1) {
    failOption("randomization_period", str(randomization_period), ">= 1");
  }
  if (!(randomization_fraction >= 0.0 && randomization_fraction <= 1.0)) {
    failOption("randomization_fraction", str(randomization_fraction), "in [0, 1]");
  }
}

std::string PSOSummary::briefReport() const {
  std::ostringstream s;
  s << "PSO: " << particles << " particles x " << generations << " generations, " << evaluations
    << " evaluations, best cost " << best_cost;
  if (!best_cost_per_generation.empty()) s << " (from " << best_cost_per_generation.front() << ")";
  if (!randomizations.empty()) s << ", " << randomizations.size() << " randomisations";
  return s.str();
}

PSOOptimizer::PSOOptimizer(PSOOptions options) : options_(std::move(options)) {
  options_.validate();
  w_ = options_.constrictionFactor();
}

PSOSummary PSOOptimizer::minimize(const BatchObjective& f, const Eigen::VectorXd& lower,
                                  const Eigen::VectorXd& upper,
                                  const Eigen::MatrixXd* initial_population) {
  return minimize(f, lower, upper, initial_population, options_.seed);
}

PSOSummary PSOOptimizer::minimize(const BatchObjective& f, const Eigen::VectorXd& lower,
                                  const Eigen::VectorXd& upper,
                                  const Eigen::MatrixXd* initial_population, std::uint64_t seed) {
  PSOSummary summary;
  minimize(f, lower, upper, initial_population, seed, summary);
  return summary;
}

void PSOOptimizer::minimize(const BatchObjective& f, const Eigen::VectorXd& lower,
                            const Eigen::VectorXd& upper, const Eigen::MatrixXd* initial_population,
                            std::uint64_t seed, PSOSummary& summary) {
  // --- Contract checks ---------------------------------------------------------------------
  if (!f) throw InvalidArgument("PSOOptimizer::minimize: f is an empty BatchObjective");
  if (lower.size() < 1) {
    throw InvalidArgument("PSOOptimizer::minimize: lower must have size >= 1, got size " +
                          str(lower.size()));
  }
  if (upper.size() != lower.size()) {
    throw InvalidArgument("PSOOptimizer::minimize: upper must have the size of lower (" +
                          str(lower.size()) + "), got size " + str(upper.size()));
  }
  const Eigen::Index dim = lower.size();
  for (Eigen::Index d = 0; d < dim; ++d) {
    if (!std::isfinite(lower[d]) || !std::isfinite(upper[d]) || lower[d] > upper[d]) {
      std::ostringstream msg;
      msg << "PSOOptimizer::minimize: bounds must be finite with lower <= upper, got lower[" << d
          << "] = " << lower[d] << ", upper[" << d << "] = " << upper[d];
      throw InvalidArgument(msg.str());
    }
  }
  for (const int d : options_.randomized_dimensions) {
    if (d >= dim) {
      throw InvalidArgument("PSOOptimizer::minimize: PSOOptions::randomized_dimensions has " +
                            str(d) + ", which is not < the dimension " + str(dim));
    }
  }
  const Eigen::Index n = options_.particles;
  if (initial_population != nullptr) {
    if (initial_population->rows() != dim || initial_population->cols() != n) {
      std::ostringstream msg;
      msg << "PSOOptimizer::minimize: initial_population must be dimension x particles = " << dim
          << " x " << n << ", got " << initial_population->rows() << " x "
          << initial_population->cols();
      throw InvalidArgument(msg.str());
    }
    if (!initial_population->allFinite()) {
      throw InvalidArgument("PSOOptimizer::minimize: initial_population has a non-finite entry");
    }
  }

  // --- Buffers (resizing to the same size does not allocate) -------------------------------
  positions_.resize(dim, n);
  velocities_.resize(dim, n);
  personal_best_.resize(dim, n);
  personal_best_cost_.resize(n);
  costs_.resize(n);
  candidates_.resize(static_cast<std::size_t>(n));

  const int generations = options_.generations;
  const std::vector<int>& eligible = options_.randomized_dimensions;
  const auto n_randomized = static_cast<Eigen::Index>(
      std::min<long long>(std::llround(options_.randomization_fraction * static_cast<double>(n)),
                          static_cast<long long>(n - 1)));
  const bool randomize = !eligible.empty() && n_randomized > 0;

  // The caller's summary, reset; clear() keeps the vectors' capacity.
  summary.best_cost = 0.0;
  summary.evaluations = 0;
  summary.best_cost_per_generation.clear();
  summary.randomizations.clear();
  summary.particles = options_.particles;
  summary.generations = generations;
  summary.best_cost_per_generation.reserve(static_cast<std::size_t>(generations));
  if (randomize) {
    int events = 0;
    for (int g = 2; g <= generations; ++g) {
      if (g % options_.randomization_period == 0) ++events;
    }
    summary.randomizations.reserve(static_cast<std::size_t>(events) *
                                   static_cast<std::size_t>(n_randomized));
  }

  Random rng(seed);

  // --- Generation 1: the initial population -------------------------------------------------
  if (initial_population != nullptr) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index d = 0; d < dim; ++d) {
        positions_(d, j) = std::clamp((*initial_population)(d, j), lower[d], upper[d]);
      }
    }
  } else {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index d = 0; d < dim; ++d) positions_(d, j) = rng.uniform(lower[d], upper[d]);
    }
  }
  velocities_.setZero();

  auto evaluate = [&]() {
    costs_.setConstant(std::numeric_limits<double>::quiet_NaN());
    f(positions_.data(), static_cast<std::size_t>(n), static_cast<std::size_t>(dim), costs_.data());
    summary.evaluations += n;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!std::isfinite(costs_[j])) costs_[j] = kInfinity;
    }
  };

  evaluate();
  personal_best_ = positions_;
  personal_best_cost_ = costs_;
  Eigen::Index best = 0;  // owner of G: G = personal_best_.col(best)
  for (Eigen::Index j = 1; j < n; ++j) {
    if (personal_best_cost_[j] < personal_best_cost_[best]) best = j;
  }
  summary.best_cost_per_generation.push_back(personal_best_cost_[best]);

  // --- Generations 2..G: update (Eq. 3-4), clamp, maybe randomise, evaluate -----------------
  const double w = w_;
  const double c1 = options_.c1;
  const double c2 = options_.c2;
  for (int g = 2; g <= generations; ++g) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index d = 0; d < dim; ++d) {
        const double r1 = rng.uniform();
        const double r2 = rng.uniform();
        const double x = positions_(d, j);
        double v = w * (velocities_(d, j) + c1 * r1 * (personal_best_(d, j) - x) +
                        c2 * r2 * (personal_best_(d, best) - x));
        double moved = x + v;
        // Nearest point of the box; the clamped component's velocity is absorbed so the
        // particle does not keep pushing outward (docs/method.md, "PSO").
        if (moved < lower[d]) {
          moved = lower[d];
          v = 0.0;
        } else if (moved > upper[d]) {
          moved = upper[d];
          v = 0.0;
        }
        positions_(d, j) = moved;
        velocities_(d, j) = v;
      }
    }

    if (randomize && g % options_.randomization_period == 0) {
      // Eligible particles: all but the owner of G, in index order; a partial Fisher-Yates
      // shuffle picks n_randomized of them uniformly without replacement.
      std::size_t m = 0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j != best) candidates_[m++] = static_cast<int>(j);
      }
      for (Eigen::Index k = 0; k < n_randomized; ++k) {
        const auto pick = static_cast<std::size_t>(k) + rng.index(m - static_cast<std::size_t>(k));
        std::swap(candidates_[static_cast<std::size_t>(k)], candidates_[pick]);
      }
      for (Eigen::Index k = 0; k < n_randomized; ++k) {
        const int j = candidates_[static_cast<std::size_t>(k)];
        const int d = eligible[rng.index(eligible.size())];
        const double value = rng.uniform(lower[d], upper[d]);
        positions_(d, j) = value;
        velocities_(d, j) = 0.0;
        summary.randomizations.push_back(PSORandomization{g, j, d, value});
      }
    }

    evaluate();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (costs_[j] < personal_best_cost_[j]) {
        personal_best_cost_[j] = costs_[j];
        personal_best_.col(j) = positions_.col(j);
        if (costs_[j] < personal_best_cost_[best]) best = j;
      }
    }
    summary.best_cost_per_generation.push_back(personal_best_cost_[best]);
  }

  summary.best_position = personal_best_.col(best);
  summary.best_cost = personal_best_cost_[best];
}

}  // namespace handtrack
