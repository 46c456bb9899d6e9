// Checks that the hot loop allocates nothing once warm: scoring a generation through the
// Objective (forward kinematics + CPU renderer + energies) performs no heap allocation after the
// first call with the same sizes. A separate executable because it replaces operator new.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <handtrack/objective.hpp>

#include "test_support.hpp"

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
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace handtrack {
namespace {

TEST(Allocations, ScoringAGenerationAllocatesNothingOnceWarm) {
  const HandModel model;
  for (int threads : {1, 2}) {
    RendererOptions o;
    o.backend = "cpu";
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

}  // namespace
}  // namespace handtrack
