#include <handtrack/errors.hpp>
#include <handtrack/tracker.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

namespace handtrack {

void TrackerOptions::validate() const {
  auto fail = [](const char* field, const std::string& value, const char* need) {
    throw InvalidArgument(std::string("TrackerOptions::") + field + " must be " + need + ", got " +
                          value);
  };
  if (particles < 1) fail("particles", std::to_string(particles), ">= 1");
  if (generations < 1) fail("generations", std::to_string(generations), ">= 1");
  if (tile_size < 8 || tile_size > 1024)
    fail("tile_size", std::to_string(tile_size), "in [8, 1024]");
  auto checkSigma = [&](const char* field, double v) {
    if (!std::isfinite(v) || v < 0.0) fail(field, std::to_string(v), "finite and >= 0");
  };
  checkSigma("sigma_position_mm", sigma_position_mm);
  checkSigma("sigma_quaternion", sigma_quaternion);
  checkSigma("sigma_angle", sigma_angle);
  if (!std::isfinite(position_window_mm) || position_window_mm <= 0.0) {
    fail("position_window_mm", std::to_string(position_window_mm), "finite and > 0");
  }
  renderer.validate();
  objective.validate();
}

std::string TrackResult::briefReport() const {
  std::ostringstream s;
  s << "frame " << frame << ": energy " << energy << ", " << evaluations << " evaluations, "
    << seconds * 1e3 << " ms";
  return s.str();
}

namespace {

// Standard normal draws from raw 64-bit output (Box–Muller), so the swarm does not depend on
// the standard library's distribution implementation.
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

HandPose normalised(const HandPose& pose) {
  HandPose p = pose;
  p.setOrientation(pose.orientation());
  return p;
}

}  // namespace

struct Tracker::Impl {
  HandModel model;
  TrackerOptions options;
  std::unique_ptr<Renderer> renderer;
  Objective objective;
  PSOOptimizer pso;
  HandPose previous;
  std::int64_t frame = 0;
  std::vector<HandPose> poses;  // one generation, reused
  std::vector<char> degenerate;
  Eigen::MatrixXd population;

  Impl(const HandModel& m, const TrackerOptions& o)
      : model(m),
        options((o.validate(), o)),
        renderer(createRenderer(options.renderer)),
        objective(model, *renderer, options.objective),
        pso(psoOptions(options)),
        previous(model.defaultPose()) {}

  static PSOOptions psoOptions(const TrackerOptions& o) {
    PSOOptions p;
    p.particles = o.particles;
    p.generations = o.generations;
    p.seed = o.seed;
    if (o.randomize_fingers) {
      for (int i = HandPose::kFirstFingerAngle; i < HandPose::kNumParameters; ++i) {
        p.randomized_dimensions.push_back(i);
      }
    }
    return p;
  }
};

Tracker::Tracker(const HandModel& model, const TrackerOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

const HandModel& Tracker::model() const { return impl_->model; }
const TrackerOptions& Tracker::options() const { return impl_->options; }
Renderer& Tracker::renderer() { return *impl_->renderer; }
const HandPose& Tracker::current() const { return impl_->previous; }

void Tracker::reset(const HandPose& pose) {
  pose.validate();
  impl_->previous = impl_->model.clamp(normalised(pose));
  impl_->frame = 0;
}

TrackResult Tracker::track(const Observation& observation) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  const int T = s.options.tile_size;
  s.objective.setObservation(makeTile(observation, T, T));

  // Search box: anatomical bounds, and a window around the previous position.
  const PoseBounds& b = s.model.bounds();
  Eigen::VectorXd lower = b.lower, upper = b.upper;
  for (int i = 0; i < 3; ++i) {
    lower[i] = std::max(lower[i], s.previous[i] - s.options.position_window_mm);
    upper[i] = std::min(upper[i], s.previous[i] + s.options.position_window_mm);
    if (lower[i] > upper[i])
      lower[i] = upper[i] = std::min(std::max(s.previous[i], b.lower[i]), b.upper[i]);
  }

  // Initial swarm: the previous solution, then Gaussian perturbations of it (seeded per frame).
  const int n = s.options.particles;
  const std::uint64_t frame_seed =
      s.options.seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(s.frame + 1);
  Normal normal(frame_seed);
  s.population.resize(HandPose::kNumParameters, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < HandPose::kNumParameters; ++i) {
      double v = s.previous[i];
      if (j > 0) {
        const double sigma = i < 3   ? s.options.sigma_position_mm
                             : i < 7 ? s.options.sigma_quaternion
                                     : s.options.sigma_angle;
        v += sigma * normal();
      }
      s.population(i, j) = std::min(std::max(v, lower[i]), upper[i]);
    }
  }

  // The batch objective of one generation. A swarm member can reach a (near-)zero quaternion
  // only at the box's centre; it is scored +inf instead of failing the frame.
  const BatchObjective f = [&s](const double* x, std::size_t count, std::size_t dim,
                                double* costs) {
    if (s.poses.size() < count) s.poses.resize(count);
    if (s.degenerate.size() < count) s.degenerate.resize(count);
    for (std::size_t p = 0; p < count; ++p) {
      s.poses[p] = HandPose::fromData(x + p * dim, dim);
      s.degenerate[p] = !(s.poses[p].quaternion().norm() > 1e-9);
      if (s.degenerate[p]) s.poses[p].setOrientation(Eigen::Quaterniond::Identity());
    }
    s.objective.evaluate(s.poses.data(), count, costs);
    for (std::size_t p = 0; p < count; ++p) {
      if (s.degenerate[p]) costs[p] = std::numeric_limits<double>::infinity();
    }
  };
  const PSOSummary summary = s.pso.minimize(f, lower, upper, &s.population, frame_seed);

  TrackResult r;
  r.frame = s.frame;
  r.pose = normalised(HandPose::fromData(summary.best_position.data(),
                                         static_cast<std::size_t>(summary.best_position.size())));
  r.keypoints = s.model.keypoints(r.pose);
  r.energy = summary.best_cost;
  r.evaluations = summary.evaluations;
  s.previous = r.pose;
  ++s.frame;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace handtrack
