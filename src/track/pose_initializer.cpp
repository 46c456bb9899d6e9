// PoseInitializer: single-frame pose estimation from many PSO starts around the observed
// hand (include/handtrack/pose_initializer.hpp; docs/method.md, "Initialisation").
#include <handtrack/errors.hpp>
#include <handtrack/pose_initializer.hpp>

#include "core/option_error.hpp"

#include "solve/swarm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

namespace handtrack {

void InitializerOptions::validate() const {
  auto fail = [](const char* field, double value, const char* need) {
    detail::failOption("InitializerOptions", field, need, value);
  };
  if (particles < 2) fail("particles", particles, ">= 2");
  if (screening_generations < 1) fail("screening_generations", screening_generations, ">= 1");
  if (refined_starts < 1) fail("refined_starts", refined_starts, ">= 1");
  if (refinement_generations < 1) fail("refinement_generations", refinement_generations, ">= 1");
  if (roll_steps < 1) fail("roll_steps", roll_steps, ">= 1");
  if (mirror_generations < 1) fail("mirror_generations", mirror_generations, ">= 1");
  if (!(position_window_mm > 0.0) || !std::isfinite(position_window_mm)) {
    fail("position_window_mm", position_window_mm, "finite and > 0");
  }
  auto sigma = [&](const char* field, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(field, v, "finite and >= 0");
  };
  sigma("sigma_position_mm", sigma_position_mm);
  sigma("sigma_quaternion", sigma_quaternion);
  sigma("sigma_angle", sigma_angle);
  if (tile_size < 8 || tile_size > 1024) fail("tile_size", tile_size, "in [8, 1024]");
}

int InitializerOptions::starts() const {
  return roll_steps * (both_sides ? 2 : 1) * (closed_hands ? 2 : 1);
}

std::int64_t InitializerOptions::evaluations() const {
  const std::int64_t p = particles;
  const std::int64_t refined = std::min(refined_starts, starts());
  return p * (static_cast<std::int64_t>(starts()) * screening_generations +
              refined * refinement_generations + (test_mirrored ? 2 * mirror_generations : 0));
}

namespace {

// A closed hand: fingers curled into the palm, the thumb folded across.
void closeHand(HandPose& pose) {
  for (Finger f : {Finger::kIndex, Finger::kMiddle, Finger::kRing, Finger::kPinky}) {
    pose.setAngle(f, FingerAngle::kBaseFlexion, 1.3);
    pose.setAngle(f, FingerAngle::kMiddleFlexion, 1.4);
    pose.setAngle(f, FingerAngle::kDistalFlexion, 0.9);
  }
  pose.setAngle(Finger::kThumb, FingerAngle::kBaseFlexion, 0.4);
  pose.setAngle(Finger::kThumb, FingerAngle::kBaseAbduction, 0.3);
  pose.setAngle(Finger::kThumb, FingerAngle::kMiddleFlexion, 0.6);
  pose.setAngle(Finger::kThumb, FingerAngle::kDistalFlexion, 0.6);
}

struct Candidate {
  HandPose pose;
  double cost = 0.0;
};

}  // namespace

struct PoseInitializer::Impl {
  const HandModel& model;
  InitializerOptions options;
  Renderer& renderer;
  Objective objective;
  detail::PoseScorer scorer;
  PSOOptimizer screening, refinement, mirror;
  Eigen::MatrixXd population;

  Impl(const HandModel& m, Renderer& r, const InitializerOptions& o, const ObjectiveOptions& p)
      : model(m),
        options((o.validate(), o)),
        renderer(r),
        objective(m, r, p),
        scorer(objective),
        screening(psoOptions(o.particles, o.screening_generations)),
        refinement(psoOptions(o.particles, o.refinement_generations)),
        mirror(psoOptions(o.particles, o.mirror_generations)) {}

  static PSOOptions psoOptions(int particles, int generations) {
    PSOOptions p;
    p.particles = particles;
    p.generations = generations;
    for (int i = HandPose::kFirstFingerAngle; i < HandPose::kNumParameters; ++i) {
      p.randomized_dimensions.push_back(i);
    }
    return p;
  }

  // One PSO run seeded around `start` (σ scaled by `spread`), in the box.
  Candidate run(PSOOptimizer& pso, const HandPose& start, double spread, std::uint64_t seed,
                const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                std::int64_t& evaluations) {
    detail::Normal normal(seed);
    detail::seedPopulation(start, options.particles, spread * options.sigma_position_mm,
                           spread * options.sigma_quaternion, spread * options.sigma_angle, normal,
                           lower, upper, population);
    const PSOSummary s = pso.minimize(scorer.function(), lower, upper, &population, seed);
    evaluations += s.evaluations;
    Candidate c;
    c.pose = detail::normalised(HandPose::fromData(
        s.best_position.data(), static_cast<std::size_t>(s.best_position.size())));
    c.cost = s.best_cost;
    return c;
  }
};

PoseInitializer::PoseInitializer(const HandModel& model, Renderer& renderer,
                                 const InitializerOptions& options,
                                 const ObjectiveOptions& objective)
    : impl_(std::make_unique<Impl>(model, renderer, options, objective)) {}
PoseInitializer::~PoseInitializer() = default;

const InitializerOptions& PoseInitializer::options() const { return impl_->options; }

InitializerResult PoseInitializer::estimate(const Observation& observation) {
  return estimate(observation, impl_->options.seed);
}

InitializerResult PoseInitializer::estimate(const Observation& observation, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  observation.validate();
  Impl& s = *impl_;
  const InitializerOptions& o = s.options;
  const RendererBinding binding = s.renderer.bindThread();  // ~530 score() calls follow
  InitializerResult result;
  result.pose = s.model.defaultPose();

  // 1. The centroid of the depth readings inside the ROI.
  const CameraIntrinsics& cam = observation.camera;
  const int x0 = std::max(0, observation.roi.x);
  const int y0 = std::max(0, observation.roi.y);
  const int x1 = std::min(cam.width, observation.roi.x + observation.roi.width);
  const int y1 = std::min(cam.height, observation.roi.y + observation.roi.height);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::int64_t readings = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const float z = observation.depth[static_cast<std::size_t>(y) * cam.width + x];
      if (!(z > 0.0F) || !std::isfinite(z)) continue;
      sum += cam.backProject(x, y, static_cast<double>(z));
      ++readings;
    }
  }
  if (readings == 0) {
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }
  result.hand_found = true;
  Eigen::Vector3d centroid = sum / static_cast<double>(readings);
  centroid += 10.0 * centroid.normalized();  // the palm centre lies behind the visible surface
  result.centroid_mm = centroid;

  s.objective.setObservation(makeTile(observation, o.tile_size, o.tile_size));

  // The broad box: position around the centroid, any orientation, the full joint ranges.
  const PoseBounds& b = s.model.bounds();
  Eigen::VectorXd lower = b.lower, upper = b.upper;
  for (int i = 0; i < 3; ++i) {
    lower[i] = std::max(lower[i], centroid[i] - o.position_window_mm);
    upper[i] = std::min(upper[i], centroid[i] + o.position_window_mm);
    if (lower[i] > upper[i]) lower[i] = upper[i] = std::clamp(centroid[i], b.lower[i], b.upper[i]);
  }

  // 2–3. Starts and their screening runs.
  std::vector<Candidate> screened;
  std::uint64_t stream = 0;
  for (int closed = 0; closed < (o.closed_hands ? 2 : 1); ++closed) {
    for (int side = 0; side < (o.both_sides ? 2 : 1); ++side) {
      for (int k = 0; k < o.roll_steps; ++k) {
        const double roll = 2.0 * M_PI * k / o.roll_steps;
        Eigen::Quaterniond q(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()));
        if (side == 1)
          q = q * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()));
        HandPose start = s.model.defaultPose();
        start.setOrientation(q);
        if (closed == 1) closeHand(start);
        // +y of the hand frame points from the fingers toward the wrist.
        const double toward_wrist = closed == 1 ? 0.0 : 30.0;
        start.setPosition(centroid + q * Eigen::Vector3d(0.0, toward_wrist, 0.0));
        start = s.model.clamp(start);
        screened.push_back(s.run(s.screening, start, 1.0, detail::mixSeed(seed, stream++), lower,
                                 upper, result.evaluations));
      }
    }
  }

  // 4. Refinement of the best few.
  std::vector<std::size_t> order(screened.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) {
    return screened[a].cost < screened[c].cost;
  });
  Candidate best;
  best.cost = std::numeric_limits<double>::infinity();
  const std::size_t refined = std::min(order.size(), static_cast<std::size_t>(o.refined_starts));
  for (std::size_t r = 0; r < refined; ++r) {
    const Candidate c = s.run(s.refinement, screened[order[r]].pose, 0.5,
                              detail::mixSeed(seed, stream++), lower, upper, result.evaluations);
    if (c.cost < best.cost || r == 0) best = c;
  }

  // 5. The mirror test: the winner turned over about its long axis, and about the view axis.
  if (o.test_mirrored) {
    const Eigen::Quaterniond q = best.pose.orientation();
    const Eigen::Quaterniond turns[2] = {
        q * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())),
        Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, best.pose.position().normalized())) * q};
    const Candidate winner = best;
    for (const Eigen::Quaterniond& turned : turns) {
      HandPose start = winner.pose;
      start.setOrientation(turned);
      const Candidate c = s.run(s.mirror, s.model.clamp(start), 0.5,
                                detail::mixSeed(seed, stream++), lower, upper, result.evaluations);
      if (c.cost < best.cost) {
        best = c;
        result.mirrored = true;
      }
    }
  }

  result.pose = best.pose;
  s.objective.evaluateTerms(&result.pose, 1, &result.terms);
  result.energy = result.terms.total();
  result.confidence = s.objective.confidence(result.terms);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace handtrack
