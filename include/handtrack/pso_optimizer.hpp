// PSOOptimizer: the particle swarm variant of the paper's Sec. 2.4, minimising any function
// over a bounded box of any dimension. It knows nothing about hands: the tracker gives it the
// pose bounds, an initial population and a batch objective that scores a whole generation per
// call (so a renderer can draw all hypotheses of a generation in one pass, Sec. 2.5).
//
// The method (Eq. 3–4 and the text around them), per particle and dimension:
//   v ← w · (v + c1·r1·(P − x) + c2·r2·(G − x)),   x ← x + v,
//   w = 2 / |2 − ψ − sqrt(ψ² − 4ψ)|, ψ = c1 + c2 > 4 (Clerc's constriction; 0.7298 for the
//   paper's c1 = 2.8, c2 = 1.3), r1, r2 uniform in [0, 1) drawn per particle per dimension,
//   P the particle's best position so far, G the swarm's best. Velocities start at zero. A
//   coordinate that leaves the box is moved to the nearest point in it (the bound it crossed).
//
// Choices the paper leaves open (reasons in docs/method.md, "PSO"):
//  - Generation count: `generations` counts the evaluation of the initial population as
//    generation 1, so a run costs exactly particles × generations evaluations (the paper's
//    64 × 25 = 1600 hypotheses per frame). Generations 2..G each do one update, then one
//    evaluation of the whole swarm. Bests (P, G) are updated after every evaluation, in
//    particle order; a cost must be strictly lower to replace a best, so ties keep the earlier.
//  - Velocity after clamping: the velocity component of a coordinate that was clamped is set
//    to zero ("absorbing wall"), so the particle does not keep pushing against the bound.
//  - Randomisation (the paper's remedy for swarm collapse in the finger dimensions): in every
//    generation g ≥ 2 with g % randomization_period == 0 (3, 6, 9, ... by default), after that
//    generation's update and clamping and before its evaluation, k = llround(fraction ×
//    particles) particles (at most particles − 1) are drawn uniformly without replacement
//    from all particles except the owner of G as of the previous evaluation. Each gets ONE
//    dimension drawn uniformly from randomized_dimensions, resampled uniformly within its
//    bounds, with that velocity component zeroed; its P is kept. The resampled positions are
//    evaluated in that same generation, so they can become bests.
//  - Non-finite costs returned by the objective count as +∞: they never replace a best. The
//    initial population is the initial P whatever its costs, so if every cost is non-finite the
//    result is particle 0's initial position with best_cost = +∞.
//
// Determinism: all randomness comes from one std::mt19937_64 (whose output sequence the C++
// standard fixes), re-seeded at every minimize() call, converted to doubles as
// (u >> 11) · 2^−53 in [0, 1) and to indices in [0, n) as floor(u · n), never through the
// standard library's distributions. Draw order: (1) initial population if none is given:
// particle by particle, dimension by dimension; (2) each update generation: particle by
// particle, dimension by dimension, r1 then r2; (3) each randomisation: the k particle draws
// (partial Fisher–Yates over the eligible particles in index order), then per chosen particle,
// in the order chosen, its dimension then its new value. The same inputs and seed therefore
// give bit-identical results on every platform with IEEE doubles.
//
// A PSOOptimizer keeps no state between calls except its buffers (reused, so after the first
// call of a given size a run allocates only its PSOSummary, nothing per generation, and nothing
// at all when minimize() writes into the caller's summary). It is
// therefore not thread-safe and not re-entrant: do not call minimize() concurrently or from
// inside the objective; use one optimizer per thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <handtrack/export.hpp>

namespace handtrack {

/// Scores a whole generation: `positions` holds `count` particles of `dimension` coordinates,
/// row-major (particle i at positions[i·dimension ... (i+1)·dimension)); write the cost of
/// particle i to costs[i] (lower is better). Every position lies inside the box. A cost left
/// unwritten reads as NaN and, like any non-finite cost, counts as +∞. Exceptions propagate out
/// of minimize() and leave the optimizer usable.
using BatchObjective = std::function<void(const double* positions, std::size_t count,
                                          std::size_t dimension, double* costs)>;

struct HANDTRACK_EXPORT PSOOptions {
  int particles = 64;    ///< swarm size, ≥ 1
  int generations = 25;  ///< ≥ 1; includes the initial evaluation (see the file comment)
  double c1 = 2.8;       ///< cognitive component (attraction to P), finite, ≥ 0
  double c2 = 1.3;       ///< social component (attraction to G), finite, ≥ 0; c1 + c2 > 4
  /// Dimensions eligible for randomisation (0-based, distinct, each < the problem's dimension,
  /// checked by minimize()); empty = no randomisation. The tracker passes the 20 finger angles.
  std::vector<int> randomized_dimensions;
  int randomization_period = 3;         ///< randomise in generations period, 2·period, ...; ≥ 1
  double randomization_fraction = 0.5;  ///< share of the swarm randomised each time, in [0, 1]
  std::uint64_t seed = 1;               ///< seed of the generator, re-applied at every call

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;

  /// w = 2 / |2 − ψ − sqrt(ψ² − 4ψ)| with ψ = c1 + c2 (Clerc & Kennedy 2002, the paper's
  /// Sec. 2.4). Throws InvalidArgument unless c1, c2 are finite and c1 + c2 > 4.
  static double constrictionFactor(double c1, double c2);
  /// constrictionFactor(c1, c2) of these options.
  double constrictionFactor() const { return constrictionFactor(c1, c2); }
};

/// One randomisation event (a test and diagnostics hook).
struct PSORandomization {
  int generation = 0;  ///< 1-based generation whose evaluation saw the new value
  int particle = 0;    ///< particle index (never the owner of G at that time)
  int dimension = 0;   ///< an element of PSOOptions::randomized_dimensions
  double value = 0.0;  ///< the new coordinate, within [lower, upper] of that dimension
};

struct HANDTRACK_EXPORT PSOSummary {
  Eigen::VectorXd best_position;  ///< G at the end: the best position ever evaluated
  double best_cost = 0.0;         ///< its cost (+∞ if every cost was non-finite)
  /// Best cost so far after each generation's evaluation; size = generations, non-increasing;
  /// front() is the best of the initial population.
  std::vector<double> best_cost_per_generation;
  std::int64_t evaluations = 0;  ///< objective evaluations = particles × generations
  int particles = 0;
  int generations = 0;
  /// Every randomisation, in the order performed.
  std::vector<PSORandomization> randomizations;

  /// One line, e.g. "PSO: 64 particles x 25 generations, 1600 evaluations, best cost 0.0123
  /// (from 5.67)", followed by ", 256 randomisations" when there were any.
  std::string briefReport() const;
};

/// Threads: one optimizer per thread (its swarm and random engine are members); distinct optimizers
/// may run concurrently.
class HANDTRACK_EXPORT PSOOptimizer {
 public:
  /// Validates the options (throws InvalidArgument naming the bad field).
  explicit PSOOptimizer(PSOOptions options = {});

  const PSOOptions& options() const { return options_; }

  /// Minimises `f` over the box [lower, upper] with the generator seeded from options().seed.
  /// `lower` and `upper`: the box, same size (the dimension) ≥ 1, finite, lower ≤ upper
  /// element-wise (equal bounds pin a dimension). `initial_population`: dimension × particles
  /// (column j = particle j, e.g. column 0 = the previous frame's solution), finite, clamped
  /// into the box; nullptr = uniform samples within the box. Throws InvalidArgument for an
  /// empty `f`, bad bounds, a randomised dimension ≥ the dimension, or a population of the
  /// wrong size or with non-finite entries.
  PSOSummary minimize(const BatchObjective& f, const Eigen::VectorXd& lower,
                      const Eigen::VectorXd& upper,
                      const Eigen::MatrixXd* initial_population = nullptr);

  /// The same with an explicit seed for this call instead of options().seed.
  PSOSummary minimize(const BatchObjective& f, const Eigen::VectorXd& lower,
                      const Eigen::VectorXd& upper, const Eigen::MatrixXd* initial_population,
                      std::uint64_t seed);

  /// The same into `summary`, reusing its buffers: once they have the sizes of a run, a call
  /// allocates nothing (the Tracker keeps one summary for every frame). Every field of
  /// `summary` is overwritten.
  void minimize(const BatchObjective& f, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                const Eigen::MatrixXd* initial_population, std::uint64_t seed, PSOSummary& summary);

 private:
  PSOOptions options_;
  double w_ = 0.0;
  // Buffers, dimension × particles, column-major: positions_.data() is exactly the row-major
  // particles × dimension array the objective expects.
  Eigen::MatrixXd positions_;
  Eigen::MatrixXd velocities_;
  Eigen::MatrixXd personal_best_;
  Eigen::VectorXd personal_best_cost_;
  Eigen::VectorXd costs_;
  std::vector<int> candidates_;
};

}  // namespace handtrack
