// Forward kinematics of a PSO generation (64 poses): the per-generation cost the tracker pays
// before rendering. Reports time per pose through the items-per-second counter.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include <handtrack/hand_model.hpp>
#include <handtrack/shape_calibrator.hpp>

namespace {

std::vector<handtrack::HandPose> randomPoses(const handtrack::HandModel& model, int n) {
  std::mt19937 rng(42);
  std::vector<handtrack::HandPose> poses;
  for (int k = 0; k < n; ++k) {
    handtrack::HandPose p = model.defaultPose();
    for (int i = handtrack::HandPose::kFirstFingerAngle; i < handtrack::HandPose::kNumParameters;
         ++i) {
      p[i] = std::uniform_real_distribution<double>(model.bounds().lower[i],
                                                    model.bounds().upper[i])(rng);
    }
    std::normal_distribution<double> g(0.0, 1.0);
    p.setOrientation(Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)));
    poses.push_back(p);
  }
  return poses;
}

void BM_ForwardKinematicsPrimitives(benchmark::State& state) {
  const handtrack::HandModel model;
  const int n = static_cast<int>(state.range(0));
  const auto poses = randomPoses(model, n);
  std::vector<handtrack::PrimitiveInstance> out(poses.size() *
                                                handtrack::HandModel::kNumPrimitives);
  for (auto _ : state) {
    model.computePrimitives(poses.data(), poses.size(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ForwardKinematicsPrimitives)->Arg(64);

void BM_ForwardKinematicsAll(benchmark::State& state) {
  const handtrack::HandModel model;
  const int n = static_cast<int>(state.range(0));
  const auto poses = randomPoses(model, n);
  std::vector<handtrack::PrimitiveInstance> prims(poses.size() *
                                                  handtrack::HandModel::kNumPrimitives);
  std::vector<Eigen::Vector3f> kps(poses.size() * handtrack::HandModel::kNumKeypoints);
  for (auto _ : state) {
    model.forwardKinematics(poses.data(), poses.size(), prims.data(), kps.data());
    benchmark::DoNotOptimize(prims.data());
    benchmark::DoNotOptimize(kps.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ForwardKinematicsAll)->Arg(64);

// What the shape calibrator pays per hypothesis before rendering: a HandDescription with the
// hypothesis' shape factors applied, and a HandModel built from it (both validate).
handtrack::ShapeParameters someShape() {
  handtrack::ShapeParameters shape;
  shape.scale = 0.93;
  shape.finger_length = {1.02, 0.97, 1.05, 0.99, 0.95};
  return shape;
}

void BM_ShapedModelBuild(benchmark::State& state) {
  const handtrack::HandDescription base = handtrack::HandDescription::defaultRight();
  const handtrack::ShapeParameters shape = someShape();
  for (auto _ : state) {
    const handtrack::HandModel model(shape.apply(base));
    benchmark::DoNotOptimize(&model);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ShapedModelBuild);

void BM_ShapeApply(benchmark::State& state) {
  const handtrack::HandDescription base = handtrack::HandDescription::defaultRight();
  const handtrack::ShapeParameters shape = someShape();
  for (auto _ : state) {
    handtrack::HandDescription d = shape.apply(base);
    benchmark::DoNotOptimize(&d);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ShapeApply);

void BM_DescriptionValidate(benchmark::State& state) {
  const handtrack::HandDescription base = handtrack::HandDescription::defaultRight();
  for (auto _ : state) {
    base.validate();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DescriptionValidate);

}  // namespace
