// Tests of PSOOptimizer: the constants, validation, known minima in 27 dimensions against
// broken-optimiser and random-search baselines, the box, the randomisation rules, determinism,
// and a plain re-implementation of the documented algorithm (update, clamping, draw order).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/pso_optimizer.hpp>

namespace handtrack {
namespace {

constexpr int kDim = 27;
constexpr double kPi = 3.14159265358979323846;

// --- Test functions (all with minimum 0) --------------------------------------------------------

// Minimum at a point that is neither the box centre nor symmetric in it.
double sphereCentre(int i) { return 1.5 + 0.05 * i * (i % 2 == 1 ? -1.0 : 1.0); }
double sphere(const double* x, std::size_t d) {
  double s = 0.0;
  for (std::size_t i = 0; i < d; ++i) {
    const double e = x[i] - sphereCentre(static_cast<int>(i));
    s += e * e;
  }
  return s;
}

// Minimum at (1, ..., 1); box [-2.048, 2.048]^d, so not the centre.
double rosenbrock(const double* x, std::size_t d) {
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < d; ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    s += 100.0 * a * a + b * b;
  }
  return s;
}

// Shifted Rastrigin: minimum at x_i = 0.7 - 0.03 i, box [-5.12, 5.12]^d.
double rastrigin(const double* x, std::size_t d) {
  double s = 10.0 * static_cast<double>(d);
  for (std::size_t i = 0; i < d; ++i) {
    const double y = x[i] - 0.7 + 0.03 * static_cast<double>(i);
    s += y * y - 10.0 * std::cos(2.0 * kPi * y);
  }
  return s;
}

template <typename F>
BatchObjective batch(F f) {
  return [f](const double* p, std::size_t n, std::size_t d, double* costs) {
    for (std::size_t i = 0; i < n; ++i) costs[i] = f(p + i * d, d);
  };
}

double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// The baseline a broken optimiser degenerates to: `evaluations` uniform samples of the box.
template <typename F>
double randomSearch(F f, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                    std::int64_t evaluations, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::VectorXd x(lower.size());
  double best = std::numeric_limits<double>::infinity();
  for (std::int64_t e = 0; e < evaluations; ++e) {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      x[i] = lower[i] + uniform01(rng) * (upper[i] - lower[i]);
    }
    best = std::min(best, f(x.data(), static_cast<std::size_t>(x.size())));
  }
  return best;
}

PSOOptions budget(int particles, int generations) {
  PSOOptions o;
  o.particles = particles;
  o.generations = generations;
  return o;
}

std::vector<int> allDimensions(int d) {
  std::vector<int> v;
  for (int i = 0; i < d; ++i) v.push_back(i);
  return v;
}

// Records every batch the optimiser evaluates (positions as dimension x count, and costs).
struct Recorder {
  BatchObjective inner;
  std::vector<Eigen::MatrixXd> positions;
  std::vector<std::vector<double>> costs;

  BatchObjective objective() {
    return [this](const double* p, std::size_t n, std::size_t d, double* c) {
      inner(p, n, d, c);
      positions.emplace_back(Eigen::Map<const Eigen::MatrixXd>(p, static_cast<Eigen::Index>(d),
                                                               static_cast<Eigen::Index>(n)));
      costs.emplace_back(c, c + n);
    };
  }
};

template <typename Fn>
std::string messageOf(Fn fn) {
  try {
    fn();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no InvalidArgument thrown>";
}

#define EXPECT_MESSAGE_HAS(message, part) \
  EXPECT_NE(std::string(message).find(part), std::string::npos) << (message)

// --- Constants and validation --------------------------------------------------------------------

TEST(PSO, ConstrictionFactorIsClercsValue) {
  const double w = PSOOptions::constrictionFactor(2.8, 1.3);
  EXPECT_NEAR(w, 0.7298, 5e-5);
  EXPECT_NEAR(w, 2.0 / (2.1 + std::sqrt(0.41)), 1e-15);
  EXPECT_DOUBLE_EQ(PSOOptions{}.constrictionFactor(), w);
  EXPECT_MESSAGE_HAS(messageOf([] { PSOOptions::constrictionFactor(2.0, 2.0); }), "c1 + c2");
  EXPECT_THROW(PSOOptions::constrictionFactor(std::nan(""), 2.0), InvalidArgument);
}

TEST(PSO, DefaultsAreThePapers) {
  const PSOOptions o;
  EXPECT_EQ(o.particles, 64);
  EXPECT_EQ(o.generations, 25);
  EXPECT_EQ(o.c1, 2.8);
  EXPECT_EQ(o.c2, 1.3);
  EXPECT_TRUE(o.randomized_dimensions.empty());
  EXPECT_EQ(o.randomization_period, 3);
  EXPECT_EQ(o.randomization_fraction, 0.5);
  EXPECT_NO_THROW(o.validate());
}

TEST(PSO, OptionsValidationNamesTheField) {
  struct Case {
    const char* field;
    const char* value;
    void (*spoil)(PSOOptions&);
  };
  const Case cases[] = {
      {"particles", "0", [](PSOOptions& o) { o.particles = 0; }},
      {"generations", "-2", [](PSOOptions& o) { o.generations = -2; }},
      {"c1", "nan", [](PSOOptions& o) { o.c1 = std::nan(""); }},
      {"c2", "-1", [](PSOOptions& o) { o.c2 = -1.0; }},
      {"c1 + c2", "4",
       [](PSOOptions& o) {
         o.c1 = 2.0;
         o.c2 = 2.0;
       }},
      {"randomized_dimensions", "-1",
       [](PSOOptions& o) {
         o.randomized_dimensions = {3, -1};
       }},
      {"randomized_dimensions", "5",
       [](PSOOptions& o) {
         o.randomized_dimensions = {5, 2, 5};
       }},
      {"randomization_period", "0", [](PSOOptions& o) { o.randomization_period = 0; }},
      {"randomization_fraction", "1.5", [](PSOOptions& o) { o.randomization_fraction = 1.5; }},
      {"randomization_fraction", "nan",
       [](PSOOptions& o) { o.randomization_fraction = std::nan(""); }},
  };
  for (const Case& c : cases) {
    PSOOptions o;
    c.spoil(o);
    const std::string m = messageOf([&] { o.validate(); });
    EXPECT_MESSAGE_HAS(m, std::string("PSOOptions::") + c.field);
    EXPECT_MESSAGE_HAS(m, c.value);
    EXPECT_THROW(PSOOptimizer{o}, InvalidArgument) << c.field;
  }
}

TEST(PSO, RejectsBadArguments) {
  PSOOptimizer opt(budget(4, 2));
  const auto f = batch(sphere);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(3, -1.0);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(3, 1.0);
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(BatchObjective{}, lo, hi); }), "f is an empty");
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, Eigen::VectorXd(), Eigen::VectorXd()); }),
                     "lower must have size >= 1, got size 0");
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, lo, Eigen::VectorXd::Ones(4)); }),
                     "upper must have the size of lower (3), got size 4");
  Eigen::VectorXd bad = hi;
  bad[1] = std::nan("");
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, lo, bad); }), "upper[1] = nan");
  bad[1] = std::numeric_limits<double>::infinity();
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, lo, bad); }), "upper[1] = inf");
  bad = lo;
  bad[2] = 2.0;
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, bad, hi); }), "lower[2] = 2");
  EXPECT_NO_THROW(opt.minimize(f, hi, hi));  // a pinned box is allowed

  PSOOptions o = budget(4, 2);
  o.randomized_dimensions = {0, 3};
  PSOOptimizer with_bad_dimension(o);
  EXPECT_MESSAGE_HAS(messageOf([&] { with_bad_dimension.minimize(f, lo, hi); }),
                     "randomized_dimensions has 3");

  const Eigen::MatrixXd transposed = Eigen::MatrixXd::Zero(4, 3);
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, lo, hi, &transposed); }), "3 x 4, got 4 x 3");
  const Eigen::MatrixXd too_few = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(opt.minimize(f, lo, hi, &too_few), InvalidArgument);
  Eigen::MatrixXd nan_population = Eigen::MatrixXd::Zero(3, 4);
  nan_population(1, 2) = std::nan("");
  EXPECT_MESSAGE_HAS(messageOf([&] { opt.minimize(f, lo, hi, &nan_population); }),
                     "initial_population has a non-finite entry");
}

// --- Known minima in 27 dimensions ------------------------------------------------------------

TEST(PSO, SphereReachesItsShiftedMinimumInAnAsymmetricBox) {
  Eigen::VectorXd lo(kDim), hi(kDim);
  for (int i = 0; i < kDim; ++i) {
    lo[i] = -3.0 - 0.2 * i;
    hi[i] = 7.0 + 0.1 * i;
  }
  // 64 x 300: measured max 8.2e-9 over seeds 1..30 (64 x 200 gives only ~1e-5).
  PSOOptimizer opt(budget(64, 300));
  const PSOSummary s = opt.minimize(batch(sphere), lo, hi);
  EXPECT_LT(s.best_cost, 1e-6) << s.briefReport();
  for (int i = 0; i < kDim; ++i) EXPECT_NEAR(s.best_position[i], sphereCentre(i), 1e-3) << i;
  EXPECT_EQ(s.evaluations, 64 * 300);
  ASSERT_EQ(s.best_cost_per_generation.size(), 300U);
  EXPECT_EQ(s.best_cost_per_generation.back(), s.best_cost);
  EXPECT_TRUE(
      std::is_sorted(s.best_cost_per_generation.rbegin(), s.best_cost_per_generation.rend()));
  EXPECT_DOUBLE_EQ(sphere(s.best_position.data(), kDim), s.best_cost);
  EXPECT_GT(randomSearch(sphere, lo, hi, s.evaluations, 1), 1.0);
}

TEST(PSO, RosenbrockBeatsItsBoundAndBrokenSwarmsFailIt) {
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(kDim, -2.048);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(kDim, 2.048);
  // 64 x 400, measured over seeds 1..30: 12.8 .. 74.8 (the 27-D Rosenbrock valley is long
  // and has a local minimum near x_0 = -1); seed 1 gives 25.6. A swarm without its social term
  // (c2 = 0, c1 = 4.1) never moves (P = x and v = 0 from the start), so it keeps the best of its
  // initial population (>= 3821 over those seeds); uniform random search with the same budget
  // gives 2116. (Forcing w = 1 in the update also fails this bound; checked by hand.)
  constexpr double kBound = 100.0;
  PSOOptimizer opt(budget(64, 400));
  const PSOSummary s = opt.minimize(batch(rosenbrock), lo, hi);
  EXPECT_LT(s.best_cost, kBound) << s.briefReport();

  PSOOptions no_social = budget(64, 400);
  no_social.c1 = 4.1;
  no_social.c2 = 0.0;
  const PSOSummary broken = PSOOptimizer(no_social).minimize(batch(rosenbrock), lo, hi);
  EXPECT_GT(broken.best_cost, 10.0 * kBound) << broken.briefReport();

  const double random = randomSearch(rosenbrock, lo, hi, s.evaluations, 1);
  EXPECT_GT(random, 10.0 * kBound);
  EXPECT_LT(20.0 * s.best_cost, random);
}

TEST(PSO, RastriginBeatsItsBoundAndRandomSearch) {
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(kDim, -5.12);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(kDim, 5.12);
  // 64 x 400, measured over seeds 1..30: 16.9 .. 60.7. A purely social swarm (c1 = 0,
  // c2 = 4.1) measured >= 112.9, a purely cognitive one >= 334, random search 291.
  constexpr double kBound = 80.0;
  PSOOptimizer opt(budget(64, 400));
  const PSOSummary s = opt.minimize(batch(rastrigin), lo, hi);
  EXPECT_LT(s.best_cost, kBound) << s.briefReport();

  PSOOptions social_only = budget(64, 400);
  social_only.c1 = 0.0;
  social_only.c2 = 4.1;
  const PSOSummary broken = PSOOptimizer(social_only).minimize(batch(rastrigin), lo, hi);
  EXPECT_GT(broken.best_cost, kBound) << broken.briefReport();

  const double random = randomSearch(rastrigin, lo, hi, s.evaluations, 1);
  EXPECT_GT(random, 3.0 * kBound);
  EXPECT_LT(4.0 * s.best_cost, random);
}

// --- The box -------------------------------------------------------------------------------------

TEST(PSO, PositionsNeverLeaveTheBoxAndAnOutsideOptimumEndsOnTheBound) {
  constexpr int d = 6;
  Eigen::VectorXd lo(d), hi(d), target(d);
  lo << -1.0, -2.0, 0.0, -3.0, 5.0, 0.5;
  hi << 1.0, 2.0, 4.0, 3.0, 6.0, 0.5;        // the last dimension is pinned
  target << 5.0, -9.0, 2.0, 30.0, 5.5, 0.0;  // outside in dimensions 0, 1, 3, 5
  const auto f = [&](const double* x, std::size_t n) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      s += (x[i] - target[static_cast<Eigen::Index>(i)]) *
           (x[i] - target[static_cast<Eigen::Index>(i)]);
    return s;
  };
  PSOOptions o = budget(16, 60);
  o.randomized_dimensions = {0, 2, 3, 5};
  o.randomization_period = 2;
  Recorder rec{batch(f), {}, {}};
  // An initial population about half outside the box is clamped into it.
  Eigen::MatrixXd initial(d, o.particles);
  std::mt19937_64 rng(7);
  for (Eigen::Index j = 0; j < initial.cols(); ++j) {
    for (Eigen::Index i = 0; i < d; ++i) {
      const double width = hi[i] - lo[i] + 1.0;
      initial(i, j) = lo[i] - 0.5 * width + 2.0 * width * uniform01(rng);
    }
  }
  PSOOptimizer opt(o);
  const PSOSummary s = opt.minimize(rec.objective(), lo, hi, &initial);
  ASSERT_EQ(rec.positions.size(), static_cast<std::size_t>(o.generations));
  for (Eigen::Index j = 0; j < initial.cols(); ++j) {
    for (Eigen::Index i = 0; i < d; ++i) {
      EXPECT_EQ(rec.positions[0](i, j), std::clamp(initial(i, j), lo[i], hi[i]));
    }
  }
  for (const Eigen::MatrixXd& gen : rec.positions) {
    for (Eigen::Index j = 0; j < gen.cols(); ++j) {
      for (Eigen::Index i = 0; i < d; ++i) {
        ASSERT_GE(gen(i, j), lo[i]) << "dimension " << i;
        ASSERT_LE(gen(i, j), hi[i]) << "dimension " << i;
      }
    }
  }
  EXPECT_EQ(s.best_position[0], hi[0]);
  EXPECT_EQ(s.best_position[1], lo[1]);
  EXPECT_NEAR(s.best_position[2], 2.0, 1e-3);
  EXPECT_EQ(s.best_position[3], hi[3]);
  EXPECT_NEAR(s.best_position[4], 5.5, 1e-3);
  EXPECT_EQ(s.best_position[5], 0.5);
}

// --- Randomisation -------------------------------------------------------------------------------

TEST(PSO, RandomizationLogFollowsTheRules) {
  for (const int particles : {64, 5}) {
    PSOOptions o = budget(particles, 25);
    for (int i = 7; i < kDim; ++i) o.randomized_dimensions.push_back(i);  // the finger angles
    const std::set<int> eligible(o.randomized_dimensions.begin(), o.randomized_dimensions.end());
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(kDim, -5.12);
    const Eigen::VectorXd hi = Eigen::VectorXd::Constant(kDim, 5.12);
    Recorder rec{batch(rastrigin), {}, {}};
    const PSOSummary s = PSOOptimizer(o).minimize(rec.objective(), lo, hi);

    // Owner of G after each generation, by the documented rule (strictly lower replaces; the
    // initial population is the initial P).
    std::vector<int> owner;
    std::vector<double> pbest = rec.costs[0];
    int best = static_cast<int>(std::min_element(pbest.begin(), pbest.end()) - pbest.begin());
    owner.push_back(best);
    for (std::size_t g = 1; g < rec.costs.size(); ++g) {
      for (int j = 0; j < particles; ++j) {
        if (rec.costs[g][static_cast<std::size_t>(j)] < pbest[static_cast<std::size_t>(j)]) {
          pbest[static_cast<std::size_t>(j)] = rec.costs[g][static_cast<std::size_t>(j)];
          if (pbest[static_cast<std::size_t>(j)] < pbest[static_cast<std::size_t>(best)]) best = j;
        }
      }
      owner.push_back(best);
    }
    EXPECT_EQ(s.best_cost, pbest[static_cast<std::size_t>(best)]);

    const auto per_event = static_cast<std::size_t>(std::llround(0.5 * particles));  // 32, 3
    std::vector<std::set<int>> chosen(26);
    for (const PSORandomization& r : s.randomizations) {
      ASSERT_GE(r.generation, 2);
      ASSERT_LE(r.generation, 25);
      EXPECT_EQ(r.generation % 3, 0);
      EXPECT_TRUE(eligible.count(r.dimension)) << r.dimension;
      EXPECT_NE(r.particle, owner[static_cast<std::size_t>(r.generation - 2)])
          << "generation " << r.generation;
      EXPECT_TRUE(chosen[static_cast<std::size_t>(r.generation)].insert(r.particle).second);
      EXPECT_GE(r.value, lo[r.dimension]);
      EXPECT_LE(r.value, hi[r.dimension]);
      EXPECT_EQ(rec.positions[static_cast<std::size_t>(r.generation - 1)](r.dimension, r.particle),
                r.value);
    }
    for (int g = 2; g <= 25; ++g) {
      EXPECT_EQ(chosen[static_cast<std::size_t>(g)].size(), g % 3 == 0 ? per_event : 0U) << g;
    }
    EXPECT_EQ(s.randomizations.size(), 8 * per_event);  // generations 3, 6, ..., 24
  }
}

TEST(PSO, RandomizationMovesOnlyEligibleDimensionsAndNeverTheBest) {
  // A swarm collapsed onto the strict minimum x0: without randomisation nothing would move
  // (P = G = x, v = 0). So every change seen is a randomisation or its aftermath, and it must
  // stay in the eligible dimensions and spare the owner of G (particle 0, first of the ties).
  constexpr int d = 8;
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(d, -1.0);
  Eigen::VectorXd hi = Eigen::VectorXd::Constant(d, 2.0);
  Eigen::VectorXd x0(d);
  x0 << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8;
  const auto f = [&](const double* x, std::size_t n) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      s += (x[i] - x0[static_cast<Eigen::Index>(i)]) * (x[i] - x0[static_cast<Eigen::Index>(i)]);
    }
    return s;
  };
  PSOOptions o = budget(10, 30);
  o.randomized_dimensions = {1, 4, 6};
  o.randomization_period = 2;
  o.randomization_fraction = 0.3;
  const Eigen::MatrixXd initial = x0.replicate(1, o.particles);
  Recorder rec{batch(f), {}, {}};
  const PSOSummary s = PSOOptimizer(o).minimize(rec.objective(), lo, hi, &initial);
  std::set<int> moved_dimensions;
  for (const Eigen::MatrixXd& gen : rec.positions) {
    for (Eigen::Index i = 0; i < d; ++i) EXPECT_EQ(gen(i, 0), x0[i]) << "particle 0 moved";
    for (Eigen::Index j = 0; j < gen.cols(); ++j) {
      for (Eigen::Index i = 0; i < d; ++i) {
        if (gen(i, j) != x0[i]) moved_dimensions.insert(static_cast<int>(i));
      }
    }
  }
  EXPECT_EQ(moved_dimensions, (std::set<int>{1, 4, 6}));
  EXPECT_EQ(s.randomizations.size(), 15U * 3U);  // generations 2, 4, ..., 30; llround(3.0)
  for (const PSORandomization& r : s.randomizations) EXPECT_NE(r.particle, 0);
  EXPECT_EQ(s.best_cost, 0.0);
  EXPECT_EQ(s.best_position, x0);
}

TEST(PSO, NoRandomizationWithoutEligibleDimensionsOrWithOneParticle) {
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(3, -1.0);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(3, 1.0);
  EXPECT_TRUE(PSOOptimizer(budget(8, 10)).minimize(batch(sphere), lo, hi).randomizations.empty());
  PSOOptions single = budget(1, 10);
  single.randomized_dimensions = {0, 1, 2};
  single.randomization_fraction = 1.0;
  EXPECT_TRUE(PSOOptimizer(single).minimize(batch(sphere), lo, hi).randomizations.empty());
}

// --- Determinism, counts, costs ------------------------------------------------------------------

TEST(PSO, SameSeedGivesTheSameResultAndAnotherSeedAnother) {
  PSOOptions o = budget(16, 20);
  o.randomized_dimensions = allDimensions(kDim);
  o.seed = 42;
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(kDim, -5.12);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(kDim, 5.12);
  const auto f = batch(rastrigin);
  const auto same = [](const PSOSummary& a, const PSOSummary& b) {
    if (a.best_position != b.best_position || a.best_cost != b.best_cost ||
        a.best_cost_per_generation != b.best_cost_per_generation ||
        a.randomizations.size() != b.randomizations.size()) {
      return false;
    }
    for (std::size_t i = 0; i < a.randomizations.size(); ++i) {
      const PSORandomization& x = a.randomizations[i];
      const PSORandomization& y = b.randomizations[i];
      if (x.generation != y.generation || x.particle != y.particle || x.dimension != y.dimension ||
          x.value != y.value) {
        return false;
      }
    }
    return true;
  };
  PSOOptimizer opt(o);
  const PSOSummary a = opt.minimize(f, lo, hi);
  EXPECT_TRUE(same(a, opt.minimize(f, lo, hi)));  // reused: re-seeded per call
  EXPECT_TRUE(same(a, PSOOptimizer(o).minimize(f, lo, hi)));
  const PSOSummary b = opt.minimize(f, lo, hi, nullptr, 43);
  EXPECT_FALSE(same(a, b));
  EXPECT_NE(a.best_position, b.best_position);
  PSOOptions o43 = o;
  o43.seed = 43;
  EXPECT_TRUE(same(b, PSOOptimizer(o43).minimize(f, lo, hi)));
  EXPECT_TRUE(same(a, opt.minimize(f, lo, hi)));  // a per-call seed does not stick
}

TEST(PSO, EvaluationsAreParticlesTimesGenerationsOneBatchPerGeneration) {
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(kDim, -1.0);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(kDim, 1.0);
  int calls = 0;
  const BatchObjective f = [&](const double* p, std::size_t n, std::size_t d, double* c) {
    ++calls;
    EXPECT_EQ(n, 64U);
    EXPECT_EQ(d, static_cast<std::size_t>(kDim));
    batch(sphere)(p, n, d, c);
  };
  const PSOSummary s = PSOOptimizer().minimize(f, lo, hi);
  EXPECT_EQ(calls, 25);
  EXPECT_EQ(s.evaluations, 1600);
  EXPECT_EQ(s.particles, 64);
  EXPECT_EQ(s.generations, 25);
  EXPECT_EQ(s.best_cost_per_generation.size(), 25U);
  EXPECT_LT(s.best_cost, s.best_cost_per_generation.front());
  const std::string report = s.briefReport();
  EXPECT_MESSAGE_HAS(report, "PSO: 64 particles x 25 generations, 1600 evaluations, best cost ");
  EXPECT_MESSAGE_HAS(report, " (from ");

  // One generation = the initial population only: the best of it is the answer.
  Eigen::MatrixXd initial = Eigen::MatrixXd::Constant(kDim, 4, 0.9);
  initial.col(2).setConstant(1.5);  // clamped to 1.0: nearer the sphere's centre (~1.5)
  const PSOSummary one = PSOOptimizer(budget(4, 1)).minimize(batch(sphere), lo, hi, &initial);
  EXPECT_EQ(one.evaluations, 4);
  EXPECT_EQ(one.best_position, Eigen::VectorXd::Constant(kDim, 1.0));
}

TEST(PSO, NonFiniteCostsNeverBecomeTheBest) {
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(4, -1.0);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(4, 1.0);
  // NaN where x0 > 0, +inf where x1 > 0.5, nothing written where x2 > 0.5; the true
  // minimum of the sphere (~1.5) is out there, so a leak would show.
  const BatchObjective f = [](const double* p, std::size_t n, std::size_t d, double* c) {
    for (std::size_t i = 0; i < n; ++i) {
      const double* x = p + i * d;
      if (x[2] > 0.5) continue;
      c[i] = x[0] > 0.0   ? std::nan("")
             : x[1] > 0.5 ? std::numeric_limits<double>::infinity()
                          : sphere(x, d);
    }
  };
  const PSOSummary s = PSOOptimizer(budget(16, 30)).minimize(f, lo, hi);
  EXPECT_TRUE(std::isfinite(s.best_cost));
  EXPECT_LE(s.best_position[0], 0.0);
  EXPECT_LE(s.best_position[1], 0.5);
  EXPECT_LE(s.best_position[2], 0.5);

  Eigen::MatrixXd initial = Eigen::MatrixXd::Zero(4, 8);
  for (Eigen::Index j = 0; j < 8; ++j) initial.col(j).setConstant(0.1 * static_cast<double>(j));
  const BatchObjective all_nan = [](const double*, std::size_t n, std::size_t, double* c) {
    std::fill(c, c + n, std::nan(""));
  };
  const PSOSummary none = PSOOptimizer(budget(8, 5)).minimize(all_nan, lo, hi, &initial);
  EXPECT_EQ(none.best_cost, std::numeric_limits<double>::infinity());
  EXPECT_EQ(none.best_position, initial.col(0));
}

// --- The documented algorithm, re-implemented as plainly as possible -----------------------------

struct Reference {
  std::vector<double> best_costs;
  std::vector<double> best_position;
};

Reference referencePSO(const PSOOptions& o, const std::vector<double>& lo,
                       const std::vector<double>& hi, double (*f)(const double*, std::size_t)) {
  const std::size_t n = static_cast<std::size_t>(o.particles);
  const std::size_t d = lo.size();
  std::mt19937_64 rng(o.seed);
  const double w = 2.0 / std::abs(2.0 - (o.c1 + o.c2) -
                                  std::sqrt((o.c1 + o.c2) * (o.c1 + o.c2) - 4.0 * (o.c1 + o.c2)));
  std::vector<std::vector<double>> x(n, std::vector<double>(d)), v(n, std::vector<double>(d, 0.0));
  for (auto& p : x) {
    for (std::size_t i = 0; i < d; ++i) p[i] = lo[i] + uniform01(rng) * (hi[i] - lo[i]);
  }
  std::vector<std::vector<double>> pb = x;
  std::vector<double> pc(n);
  for (std::size_t j = 0; j < n; ++j) pc[j] = f(x[j].data(), d);
  std::size_t g_owner = 0;
  for (std::size_t j = 1; j < n; ++j) {
    if (pc[j] < pc[g_owner]) g_owner = j;
  }
  Reference ref;
  ref.best_costs.push_back(pc[g_owner]);
  const auto index = [&](std::size_t m) {
    return std::min(static_cast<std::size_t>(uniform01(rng) * static_cast<double>(m)), m - 1);
  };
  for (int g = 2; g <= o.generations; ++g) {
    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t i = 0; i < d; ++i) {
        const double r1 = uniform01(rng);
        const double r2 = uniform01(rng);
        v[j][i] = w * (v[j][i] + o.c1 * r1 * (pb[j][i] - x[j][i]) +
                       o.c2 * r2 * (pb[g_owner][i] - x[j][i]));
        x[j][i] += v[j][i];
        if (x[j][i] < lo[i] || x[j][i] > hi[i]) {
          x[j][i] = std::clamp(x[j][i], lo[i], hi[i]);
          v[j][i] = 0.0;
        }
      }
    }
    if (!o.randomized_dimensions.empty() && g % o.randomization_period == 0) {
      std::vector<std::size_t> cand;
      for (std::size_t j = 0; j < n; ++j) {
        if (j != g_owner) cand.push_back(j);
      }
      const auto k = std::min(
          static_cast<std::size_t>(std::llround(o.randomization_fraction * static_cast<double>(n))),
          n - 1);
      for (std::size_t c = 0; c < k; ++c) std::swap(cand[c], cand[c + index(cand.size() - c)]);
      for (std::size_t c = 0; c < k; ++c) {
        const auto dim = static_cast<std::size_t>(
            o.randomized_dimensions[index(o.randomized_dimensions.size())]);
        x[cand[c]][dim] = lo[dim] + uniform01(rng) * (hi[dim] - lo[dim]);
        v[cand[c]][dim] = 0.0;
      }
    }
    for (std::size_t j = 0; j < n; ++j) {
      const double c = f(x[j].data(), d);
      if (c < pc[j]) {
        pc[j] = c;
        pb[j] = x[j];
        if (c < pc[g_owner]) g_owner = j;
      }
    }
    ref.best_costs.push_back(pc[g_owner]);
  }
  ref.best_position = pb[g_owner];
  return ref;
}

TEST(PSO, MatchesAPlainImplementationOfTheDocumentedAlgorithm) {
  PSOOptions o = budget(12, 15);
  o.randomized_dimensions = {1, 3, 4};
  o.seed = 5;
  // A narrow box around an outside optimum, so clamping (and velocity absorption) happens.
  const std::vector<double> lo = {-1.0, -0.5, 0.0, -2.0, 1.0};
  const std::vector<double> hi = {1.0, 0.5, 0.2, 2.0, 1.4};
  const Reference ref = referencePSO(o, lo, hi, sphere);
  const PSOSummary s =
      PSOOptimizer(o).minimize(batch(sphere), Eigen::Map<const Eigen::VectorXd>(lo.data(), 5),
                               Eigen::Map<const Eigen::VectorXd>(hi.data(), 5));
  ASSERT_EQ(s.best_cost_per_generation.size(), ref.best_costs.size());
  // Not bit-for-bit only because this file may be compiled with FMA contraction.
  for (std::size_t g = 0; g < ref.best_costs.size(); ++g) {
    EXPECT_NEAR(s.best_cost_per_generation[g], ref.best_costs[g], 1e-9) << "generation " << g + 1;
  }
  for (std::size_t i = 0; i < lo.size(); ++i) {
    EXPECT_NEAR(s.best_position[static_cast<Eigen::Index>(i)], ref.best_position[i], 1e-9);
  }
}

}  // namespace
}  // namespace handtrack
