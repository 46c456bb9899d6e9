// Checks that the hot loop allocates nothing once warm: scoring a generation through the
// Objective (forward kinematics + CPU renderer + energies) performs no heap allocation after the
// first call with the same sizes, and neither does a whole tracked frame (ObservationBuilder +
// Tracker, as examples/handtrack_demo.cpp runs them). The calls that write into the caller's
// buffers give what the value-returning ones give, whatever the buffers held. A separate
// executable because it replaces operator new (operator new only: handtrack_bench --mode soak
// counts malloc too).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <handtrack/objective.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/pso_optimizer.hpp>
#include <handtrack/synth/sequence.hpp>
#include <handtrack/tracker.hpp>

#include "support/test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// GCC 12 with sanitizers flags free() on memory from this operator new as mismatched; it is
// not (both sides are malloc/free).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (libstdc++'s std::stable_sort takes its buffer so): memory from the
// runtime's own nothrow new freed by the delete above is a mismatch ASan reports.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& tag) noexcept {
  return operator new(n, tag);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace handtrack {
namespace {

TEST(Allocations, ScoringAGenerationAllocatesNothingOnceWarm) {
  const HandModel model;
  for (int threads : {1, 2}) {
    RendererOptions o;
    o.backend = RendererBackend::kCpu;
    o.threads = threads;
    auto renderer = createRenderer(o);
    std::mt19937 rng(5);
    const HandPose gt = test::randomPose(model, rng);
    Objective objective(model, *renderer);
    objective.setObservation(test::renderedTile(*renderer, model, gt, test::vgaCamera(), 64));
    std::vector<HandPose> poses;
    for (int i = 0; i < 64; ++i) poses.push_back(test::perturb(model, gt, rng, 10, 0.1, 0.1));
    std::vector<double> energies(poses.size());
    objective.evaluate(poses.data(), poses.size(), energies.data());  // warm-up
    const long before = g_allocations.load();
    for (int g = 0; g < 25; ++g) objective.evaluate(poses.data(), poses.size(), energies.data());
    EXPECT_EQ(g_allocations.load() - before, 0) << threads << " thread(s)";
  }
}

// A tracked frame, colour + depth through the builder told the tracker's prior, then the tracker:
// after a warm-up, every frame of the synthetic sequence is tracked without an allocation.
TEST(Allocations, ATrackedFrameAllocatesNothingOnceWarm) {
  const HandModel model;
  auto frame_renderer = createRenderer();
  synth::SequenceOptions so;
  so.camera = CameraIntrinsics::kinectV1().scaled(0.5);  // 320 x 240: a faster test
  synth::SyntheticSequence sequence(model, *frame_renderer, so);
  Tracker tracker(model);  // default options: 64 x 25, the CPU renderer
  ObservationBuilder builder;
  Observation observation;
  TrackResult result;
  synth::SyntheticFrame frame;
  long allocations = 0;
  int tracked = 0;
  for (int i = 0; i < 60; ++i) {
    sequence.frame(i, frame);  // frame generation is not counted
    const CameraIntrinsics& cam = frame.observation.camera;
    const cv::Mat color(cam.height, cam.width, CV_8UC3, frame.color_bgr.data());
    const cv::Mat depth(cam.height, cam.width, CV_32FC1, frame.observation.depth.data());
    const long before = g_allocations.load();
    builder.build(color, depth, cam, observation, tracker.handPrior());
    tracker.track(observation, result);
    if (i >= 20) {
      allocations += g_allocations.load() - before;
      tracked += result.state == TrackerState::kTracking;
    }
  }
  EXPECT_EQ(tracked, 40) << "the frames counted must be tracked ones";
  EXPECT_EQ(allocations, 0) << "in 40 tracked frames";
}

TEST(Allocations, TrackingIntoAResultGivesWhatTrackReturns) {
  const HandModel model;
  auto frame_renderer = createRenderer();
  synth::SequenceOptions so;
  so.camera = CameraIntrinsics::kinectV1().scaled(0.5);
  so.frames = 12;
  synth::SyntheticSequence sequence(model, *frame_renderer, so);
  TrackerOptions to;
  to.particles = 16;
  to.generations = 6;
  Tracker by_value(model, to), into(model, to);
  TrackResult result;
  result.energy = 123.0;  // stale fields must be overwritten
  result.evaluations = 77;
  result.keypoints.assign(3, Eigen::Vector3f::Constant(9.0F));
  Observation empty;  // a no_hand frame in the middle: every field reset
  empty.camera = so.camera;
  empty.depth.assign(static_cast<std::size_t>(so.camera.width * so.camera.height), 0.0F);
  empty.skin.assign(empty.depth.size(), 0);
  empty.roi = {0, 0, so.camera.width, so.camera.height};
  synth::SyntheticFrame frame;
  for (int i = 0; i < so.frames; ++i) {
    sequence.frame(i, frame);
    const Observation& obs = i == 6 ? empty : frame.observation;
    const TrackResult expected = by_value.track(obs);
    into.track(obs, result);
    EXPECT_EQ(result.frame, expected.frame);
    EXPECT_EQ(result.state, expected.state) << "frame " << i;
    EXPECT_EQ(result.confidence, expected.confidence) << "frame " << i;
    EXPECT_EQ(result.energy, expected.energy) << "frame " << i;
    EXPECT_EQ(result.evaluations, expected.evaluations) << "frame " << i;
    EXPECT_EQ(result.pose.vector(), expected.pose.vector()) << "frame " << i;
    ASSERT_EQ(result.keypoints.size(), expected.keypoints.size());
    for (std::size_t k = 0; k < expected.keypoints.size(); ++k) {
      EXPECT_EQ(result.keypoints[k], expected.keypoints[k]) << "frame " << i << ", keypoint " << k;
    }
  }
}

TEST(Allocations, MinimizingIntoASummaryGivesWhatMinimizeReturns) {
  PSOOptions o;
  o.particles = 12;
  o.generations = 9;
  o.randomized_dimensions = {1, 2};
  PSOOptimizer pso(o);
  const BatchObjective sphere = [](const double* x, std::size_t count, std::size_t dim,
                                   double* costs) {
    for (std::size_t p = 0; p < count; ++p) {
      double c = 0.0;
      for (std::size_t d = 0; d < dim; ++d) c += (x[p * dim + d] - 0.3) * (x[p * dim + d] - 0.3);
      costs[p] = c;
    }
  };
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(3, -1.0);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(3, 2.0);
  PSOSummary summary;
  // A summary left by a larger run (other sizes, more randomisations) is reused.
  PSOOptions big = o;
  big.particles = 30;
  big.generations = 20;
  PSOOptimizer(big).minimize(sphere, lower, upper, nullptr, 5, summary);
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    const PSOSummary expected = pso.minimize(sphere, lower, upper, nullptr, seed);
    pso.minimize(sphere, lower, upper, nullptr, seed, summary);
    EXPECT_EQ(summary.best_position, expected.best_position) << "seed " << seed;
    EXPECT_EQ(summary.best_cost, expected.best_cost);
    EXPECT_EQ(summary.best_cost_per_generation, expected.best_cost_per_generation);
    EXPECT_EQ(summary.evaluations, expected.evaluations);
    EXPECT_EQ(summary.particles, expected.particles);
    EXPECT_EQ(summary.generations, expected.generations);
    ASSERT_EQ(summary.randomizations.size(), expected.randomizations.size());
    for (std::size_t k = 0; k < expected.randomizations.size(); ++k) {
      EXPECT_EQ(summary.randomizations[k].particle, expected.randomizations[k].particle);
      EXPECT_EQ(summary.randomizations[k].value, expected.randomizations[k].value);
    }
  }
}

TEST(Allocations, MakingATileIntoATileGivesWhatMakeTileReturns) {
  const HandModel model;
  auto renderer = createRenderer();
  std::mt19937 rng(11);
  ObservationTile tile;
  std::vector<float> scratch;
  // Larger first, then smaller: the reused buffers must not leak the previous tile.
  for (int size : {96, 64, 17}) {
    const Observation obs = test::renderedObservation(
        *renderer, model, test::randomPose(model, rng), test::vgaCamera());
    const ObservationTile expected = makeTile(obs, size, size);
    makeTile(obs, size, size, tile, scratch);
    EXPECT_EQ(tile.depth, expected.depth) << size;
    EXPECT_EQ(tile.skin, expected.skin) << size;
    EXPECT_EQ(tile.camera.fx, expected.camera.fx);
    EXPECT_EQ(tile.camera.cx, expected.camera.cx);
    EXPECT_EQ(tile.camera.width, size);
  }
}

}  // namespace
}  // namespace handtrack
