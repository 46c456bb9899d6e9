#include <handtrack/errors.hpp>
#include <handtrack/objective.hpp>

#include "core/option_error.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace handtrack {

void ObjectiveOptions::validate() const {
  auto fail = [](const char* field, double v, const char* need) {
    detail::failOption("ObjectiveOptions", field, need, v);
  };
  if (!std::isfinite(lambda) || lambda < 0.0) fail("lambda", lambda, "finite and >= 0");
  if (!std::isfinite(lambda_collision) || lambda_collision < 0.0) {
    fail("lambda_collision", lambda_collision, "finite and >= 0");
  }
  const float d_m = thresholds.d_m, d_M = thresholds.d_M;
  if (!std::isfinite(d_m) || d_m <= 0.0F) {
    fail("thresholds.d_m", static_cast<double>(d_m), "finite and > 0");
  }
  if (!std::isfinite(d_M) || d_M <= 0.0F) {
    fail("thresholds.d_M", static_cast<double>(d_M), "finite and > 0");
  }
  if (d_m > d_M) fail("thresholds.d_m", static_cast<double>(d_m), "<= thresholds.d_M");
  if (!std::isfinite(epsilon) || epsilon <= 0.0) fail("epsilon", epsilon, "finite and > 0");
}

struct Objective::Impl {
  Impl(const HandModel& m, Renderer& r, const ObjectiveOptions& o)
      : model(m), renderer(r), options(o) {}
  const HandModel& model;
  Renderer& renderer;
  ObjectiveOptions options;
  bool has_observation = false;
  std::vector<HypothesisSums> sums;
  std::vector<EnergyTerms> terms;
};

Objective::Objective(const HandModel& model, Renderer& renderer, const ObjectiveOptions& options)
    : impl_((options.validate(), std::make_unique<Impl>(model, renderer, options))) {}

Objective::~Objective() = default;
Objective::Objective(Objective&&) noexcept = default;

const ObjectiveOptions& Objective::options() const { return impl_->options; }
const HandModel& Objective::model() const { return impl_->model; }

void Objective::setObservation(const ObservationTile& tile) {
  impl_->renderer.setObservation(tile, impl_->options.thresholds);
  impl_->has_observation = true;
}

double Objective::collisionPenalty(const HandPose& pose) {
  // Eq. 1's k_c over adjacent non-thumb fingers: abduction is measured toward the thumb, so the
  // finger nearer the thumb must have the larger angle; φ < 0 means the two cross.
  double penalty = 0.0;
  for (int f = static_cast<int>(Finger::kIndex); f < static_cast<int>(Finger::kPinky); ++f) {
    const double phi = pose.angle(static_cast<Finger>(f), FingerAngle::kBaseAbduction) -
                       pose.angle(static_cast<Finger>(f + 1), FingerAngle::kBaseAbduction);
    penalty += -std::min(phi, 0.0);
  }
  return penalty;
}

EnergyTerms Objective::energyFromSums(const HypothesisSums& s, const HandPose& pose) const {
  EnergyTerms e;
  const double both = static_cast<double>(s.skin_and_match);
  const double either = static_cast<double>(s.skin_or_match);
  const ObjectiveOptions& o = impl_->options;
  e.depth = s.depth_difference / (either + o.epsilon);
  e.skin = both + either > 0.0 ? o.lambda * (1.0 - 2.0 * both / (both + either)) : 0.0;
  e.collision = o.lambda_collision * collisionPenalty(pose);
  return e;
}

void Objective::evaluateTerms(const HandPose* poses, std::size_t count, EnergyTerms* terms) {
  if (!impl_->has_observation) {
    throw InvalidArgument("Objective::evaluate: no observation set; call setObservation() first");
  }
  if (count == 0) return;
  if (poses == nullptr || terms == nullptr) {
    throw InvalidArgument("Objective::evaluate: poses or output is null for count " +
                          std::to_string(count));
  }
  // Validate here, on the calling thread, so a bad pose is reported before any rendering.
  for (std::size_t i = 0; i < count; ++i) {
    try {
      poses[i].validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("Objective::evaluate: pose " + std::to_string(i) + ": " + e.what());
    }
  }
  std::vector<HypothesisSums>& sums = impl_->sums;
  if (sums.size() < count) sums.resize(count);
  // Forward kinematics runs inside the renderer, per hypothesis, on its worker threads.
  struct Poser final : InstanceSource {
    const HandModel& model;
    const HandPose* poses;
    Poser(const HandModel& m, const HandPose* p) : model(m), poses(p) {}
    void produce(std::size_t h, PrimitiveInstance* out) const override {
      model.computePrimitives(poses + h, 1, out);
    }
  };
  impl_->renderer.score(Poser(impl_->model, poses), HandModel::kNumPrimitives, count, sums.data());
  for (std::size_t i = 0; i < count; ++i) terms[i] = energyFromSums(sums[i], poses[i]);
}

void Objective::evaluate(const HandPose* poses, std::size_t count, double* energies) {
  if (count == 0) return;
  if (energies == nullptr) throw InvalidArgument("Objective::evaluate: energies is null");
  std::vector<EnergyTerms>& scratch = impl_->terms;
  if (scratch.size() < count) scratch.resize(count);
  evaluateTerms(poses, count, scratch.data());
  for (std::size_t i = 0; i < count; ++i) energies[i] = scratch[i].total();
}

double Objective::confidence(const EnergyTerms& terms) const {
  const ObjectiveOptions& o = impl_->options;
  const double skin = o.lambda > 0.0 ? 1.0 - terms.skin / o.lambda : 1.0;
  const double depth = 1.0 - terms.depth / static_cast<double>(o.thresholds.d_M);
  return std::clamp(skin, 0.0, 1.0) * std::clamp(depth, 0.0, 1.0);
}

}  // namespace handtrack
