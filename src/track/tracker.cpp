#include <handtrack/errors.hpp>
#include <handtrack/tracker.hpp>

#include "core/option_error.hpp"

#include "solve/swarm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

namespace handtrack {

void TrackerOptions::validate() const {
  auto fail = [](const char* field, double value, const char* need) {
    detail::failOption("TrackerOptions", field, need, value);
  };
  if (particles < 1) fail("particles", particles, ">= 1");
  if (generations < 1) fail("generations", generations, ">= 1");
  if (tile_size < 8 || tile_size > 1024) fail("tile_size", tile_size, "in [8, 1024]");
  auto checkSigma = [&](const char* field, double v) {
    if (!std::isfinite(v) || v < 0.0) fail(field, v, "finite and >= 0");
  };
  checkSigma("sigma_position_mm", sigma_position_mm);
  checkSigma("sigma_quaternion", sigma_quaternion);
  checkSigma("sigma_angle", sigma_angle);
  if (!std::isfinite(position_window_mm) || position_window_mm <= 0.0) {
    fail("position_window_mm", position_window_mm, "finite and > 0");
  }
  if (!(lost_confidence >= 0.0 && lost_confidence <= 1.0)) {
    fail("lost_confidence", lost_confidence, "in [0, 1]");
  }
  if (lost_frames < 1) fail("lost_frames", lost_frames, ">= 1");
  if (min_hand_pixels < 1) fail("min_hand_pixels", min_hand_pixels, ">= 1");
  renderer.validate();
  objective.validate();
  initializer.validate();
}

using detail::Normal;
using detail::normalised;

struct Tracker::Impl {
  HandModel model;
  TrackerOptions options;
  std::unique_ptr<Renderer> renderer;
  Objective objective;
  PSOOptimizer pso;
  detail::PoseScorer scorer;
  PoseInitializer initializer;
  HandPose previous;
  std::int64_t frame = 0;
  bool need_init = true;  // the next frame with a hand initialises
  int poor_fits = 0;      // consecutive frames below lost_confidence
  Eigen::MatrixXd population;
  // Per-frame buffers, reused so that a tracked frame allocates nothing once warm.
  ObservationTile frame_tile;
  std::vector<float> tile_scratch;
  Eigen::VectorXd lower, upper;
  PSOSummary summary;

  Impl(HandModel m, const TrackerOptions& o)
      : model(std::move(m)),
        options((o.validate(), o)),
        renderer(createRenderer(options.renderer)),
        objective(model, *renderer, options.objective),
        pso(psoOptions(options)),
        scorer(objective),
        initializer(model, *renderer, options.initializer, options.objective),
        previous(model.defaultPose()),
        need_init(options.auto_initialize) {}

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

  // One frame tracked from the previous solution (paper Sec. 2.4–2.5).
  void trackFromPrevious(const ObservationTile& tile, TrackResult& r) {
    objective.setObservation(tile);
    // Search box: anatomical bounds, and a window around the previous position.
    const PoseBounds& b = model.bounds();
    lower = b.lower;
    upper = b.upper;
    for (int i = 0; i < 3; ++i) {
      lower[i] = std::max(lower[i], previous[i] - options.position_window_mm);
      upper[i] = std::min(upper[i], previous[i] + options.position_window_mm);
      if (lower[i] > upper[i])
        lower[i] = upper[i] = std::min(std::max(previous[i], b.lower[i]), b.upper[i]);
    }
    // Initial swarm: the previous solution, then Gaussian perturbations of it (seeded per frame).
    const std::uint64_t frame_seed =
        options.seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(frame + 1);
    Normal normal(frame_seed);
    detail::seedPopulation(previous, options.particles, options.sigma_position_mm,
                           options.sigma_quaternion, options.sigma_angle, normal, lower, upper,
                           population);
    pso.minimize(scorer.function(), lower, upper, &population, frame_seed, summary);
    r.pose = normalised(HandPose::fromData(summary.best_position.data(),
                                           static_cast<std::size_t>(summary.best_position.size())));
    EnergyTerms terms;
    objective.evaluateTerms(&r.pose, 1, &terms);
    r.energy = terms.total();
    r.confidence = objective.confidence(terms);
    r.evaluations = summary.evaluations;
  }
};

namespace {

// Observation::validate() without the ROI check: the camera and the image sizes.
void validateImages(const Observation& o) {
  o.camera.validate();
  const std::size_t n =
      static_cast<std::size_t>(o.camera.width) * static_cast<std::size_t>(o.camera.height);
  if (o.depth.size() != n || o.skin.size() != n) {
    throw InvalidArgument("Observation: depth has " + std::to_string(o.depth.size()) +
                          " and skin " + std::to_string(o.skin.size()) + " pixels, the camera's " +
                          std::to_string(o.camera.width) + "x" + std::to_string(o.camera.height) +
                          " image needs " + std::to_string(n));
  }
}

// Pixels of a tile that show skin, and that hold a depth reading.
void countHandPixels(const ObservationTile& tile, int& skin, int& depth) {
  skin = 0;
  depth = 0;
  for (std::size_t p = 0; p < tile.skin.size(); ++p) {
    skin += tile.skin[p] != 0;
    depth += tile.depth[p] > 0.0F;
  }
}

}  // namespace

Tracker::Tracker(const HandModel& model, const TrackerOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

const HandModel& Tracker::model() const { return impl_->model; }
const TrackerOptions& Tracker::options() const { return impl_->options; }
Renderer& Tracker::renderer() { return *impl_->renderer; }
const HandPose& Tracker::current() const { return impl_->previous; }

std::optional<HandPrior> Tracker::handPrior() const {
  // Also none for a pose a builder would reject (a model whose bounds allow z <= 0).
  if (impl_->need_init || !(impl_->previous.position().z() > 0.0)) return std::nullopt;
  return HandPrior::fromPose(impl_->model, impl_->previous);
}

void Tracker::reset(const HandPose& pose) {
  pose.validate();
  impl_->previous = impl_->model.clamp(normalised(pose));
  impl_->frame = 0;
  impl_->need_init = false;
  impl_->poor_fits = 0;
}

void Tracker::reset() {
  impl_->previous = impl_->model.defaultPose();
  impl_->frame = 0;
  impl_->need_init = impl_->options.auto_initialize;
  impl_->poor_fits = 0;
}

TrackResult Tracker::track(const Observation& observation) {
  TrackResult r;
  track(observation, r);
  return r;
}

void Tracker::track(const Observation& observation, TrackResult& r) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  // Every field reset as a fresh TrackResult has it; the keypoints keep their capacity.
  r.frame = s.frame;
  r.state = TrackerState::kNoHand;
  r.confidence = 0.0;
  r.pose = HandPose();
  r.energy = 0.0;
  r.evaluations = 0;
  r.seconds = 0.0;
  // One binding of the renderer for the frame's G score() calls (the GL context stays current).
  const RendererBinding binding = s.renderer->bindThread();

  // A frame without a hand: an empty ROI, or too few skin and depth pixels in the tile.
  bool hand = observation.roi.width > 0 && observation.roi.height > 0;
  ObservationTile& tile = s.frame_tile;
  if (hand) {
    const int T = s.options.tile_size;
    makeTile(observation, T, T, tile, s.tile_scratch);  // validates the observation
    int skin = 0, depth = 0;
    countHandPixels(tile, skin, depth);
    hand = skin >= s.options.min_hand_pixels || depth >= s.options.min_hand_pixels;
  } else {
    validateImages(observation);  // an empty ROI is no hand, but the images must still fit
  }

  if (!hand) {
    r.state = TrackerState::kNoHand;
    r.pose = s.previous;
    // The hand left the view: when it comes back, it may be anywhere.
    if (s.options.auto_initialize) s.need_init = true;
    s.poor_fits = 0;
  } else if (s.need_init) {
    const InitializerResult init = s.initializer.estimate(
        observation, detail::mixSeed(s.options.seed, static_cast<std::uint64_t>(s.frame)));
    r.state = TrackerState::kInitialising;
    r.pose = init.pose;
    r.energy = init.energy;
    r.confidence = init.confidence;
    r.evaluations = init.evaluations;
    s.previous = init.pose;
    // A poor estimate is retried on the next frame.
    s.need_init = init.confidence < s.options.lost_confidence;
    s.poor_fits = 0;
  } else {
    s.trackFromPrevious(tile, r);
    s.previous = r.pose;
    s.poor_fits = r.confidence < s.options.lost_confidence ? s.poor_fits + 1 : 0;
    if (s.poor_fits >= s.options.lost_frames) {
      r.state = TrackerState::kLost;
      s.poor_fits = 0;
      if (s.options.auto_initialize) s.need_init = true;
    } else {
      r.state = TrackerState::kTracking;
    }
  }
  r.keypoints.resize(HandModel::kNumKeypoints);
  s.model.computeKeypoints(&r.pose, 1, r.keypoints.data());
  ++s.frame;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace handtrack
