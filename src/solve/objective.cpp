#include <handtrack/errors.hpp>
#include <handtrack/objective.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace handtrack {

void ObjectiveParams::validate() const {
  auto fail = [](const char* field, double v, const char* need) {
    std::ostringstream msg;
    msg << "ObjectiveParams::" << field << " must be " << need << ", got " << v;
    throw InvalidArgument(msg.str());
  };
  if (!std::isfinite(lambda) || lambda < 0.0) fail("lambda", lambda, "finite and >= 0");
  if (!std::isfinite(lambda_collision) || lambda_collision < 0.0) {
    fail("lambda_collision", lambda_collision, "finite and >= 0");
  }
  if (!std::isfinite(d_m) || d_m <= 0.0F) fail("d_m", static_cast<double>(d_m), "finite and > 0");
  if (!std::isfinite(d_M) || d_M <= 0.0F) fail("d_M", static_cast<double>(d_M), "finite and > 0");
  if (d_m > d_M) fail("d_m", static_cast<double>(d_m), "<= d_M");
  if (!std::isfinite(epsilon) || epsilon <= 0.0) fail("epsilon", epsilon, "finite and > 0");
}

Objective::Objective(const HandModel& model, Renderer& renderer, const ObjectiveParams& params)
    : model_(model), renderer_(renderer), params_(params) {
  params_.validate();
}

void Objective::setObservation(const ObservationTile& tile) {
  renderer_.setObservation(tile, CompareThresholds{params_.d_m, params_.d_M});
  has_observation_ = true;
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
  e.depth = s.depth_difference / (either + params_.epsilon);
  e.skin = both + either > 0.0 ? params_.lambda * (1.0 - 2.0 * both / (both + either)) : 0.0;
  e.collision = params_.lambda_collision * collisionPenalty(pose);
  return e;
}

void Objective::evaluateTerms(const HandPose* poses, std::size_t count, EnergyTerms* terms) {
  if (!has_observation_) {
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
  if (sums_.size() < count) sums_.resize(count);
  // Forward kinematics runs inside the renderer, per hypothesis, on its worker threads.
  struct Poser final : InstanceSource {
    const HandModel& model;
    const HandPose* poses;
    Poser(const HandModel& m, const HandPose* p) : model(m), poses(p) {}
    void produce(std::size_t h, PrimitiveInstance* out) const override {
      model.computePrimitives(poses + h, 1, out);
    }
  };
  renderer_.score(Poser(model_, poses), HandModel::kNumPrimitives, count, sums_.data());
  for (std::size_t i = 0; i < count; ++i) terms[i] = energyFromSums(sums_[i], poses[i]);
}

void Objective::evaluate(const HandPose* poses, std::size_t count, double* energies) {
  if (count == 0) return;
  if (energies == nullptr) throw InvalidArgument("Objective::evaluate: energies is null");
  if (terms_.size() < count) terms_.resize(count);
  evaluateTerms(poses, count, terms_.data());
  for (std::size_t i = 0; i < count; ++i) energies[i] = terms_[i].total();
}

double Objective::confidence(const EnergyTerms& terms) const {
  const double skin = params_.lambda > 0.0 ? 1.0 - terms.skin / params_.lambda : 1.0;
  const double depth = 1.0 - terms.depth / static_cast<double>(params_.d_M);
  return std::clamp(skin, 0.0, 1.0) * std::clamp(depth, 0.0, 1.0);
}

}  // namespace handtrack
