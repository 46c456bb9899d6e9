// Objective: the paper's energy E(h, O) = D(O, h, C) + λ_k · k_c(h) (Eq. 1–2) for whole
// batches of hand hypotheses.
//
//   D = Σ min(|o_d − r_d|, d_M) / (Σ (o_s ∨ r_m) + ε)
//       + λ · (1 − 2 Σ (o_s ∧ r_m) / (Σ (o_s ∧ r_m) + Σ (o_s ∨ r_m)))
//   k_c(h) = Σ over the pairs (index, middle), (middle, ring), (ring, pinky) of −min(φ, 0),
//            φ = abduction of the finger nearer the thumb − abduction of its neighbour
//            (radians; negative exactly when the two cross, see hand_pose.hpp).
//
// When both skin sums are zero (no skin observed and nothing matched) the second term is 0:
// the hypothesis and the observation agree on an empty hand.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>

namespace handtrack {

/// The constants of Eq. 1 and 2 (paper Sec. 2.5; docs/method.md).
struct HANDTRACK_EXPORT ObjectiveOptions {
  double lambda = 20.0;            ///< λ, weight of the skin term
  double lambda_collision = 10.0;  ///< λ_k, weight of k_c
  /// d_m and d_M (mm): the one place they are set; the Objective hands them to the renderer.
  CompareThresholds thresholds;
  double epsilon = 1e-6;  ///< ε of the first term's denominator

  /// Throws InvalidArgument naming the first bad field (negative weights, thresholds.d_m or
  /// thresholds.d_M not finite and > 0, d_m > d_M, ε not finite and > 0).
  void validate() const;
};

/// Per-hypothesis terms, for diagnostics and tests.
struct EnergyTerms {
  double depth = 0.0;      ///< first term of D
  double skin = 0.0;       ///< second term of D (including λ)
  double collision = 0.0;  ///< λ_k · k_c
  double total() const { return depth + skin + collision; }
};

/// Threads: keeps the model and renderer by reference and scratch buffers of its own: one thread at
/// a time, and not concurrently with other users of the same renderer; Objectives on distinct
/// renderers may run concurrently.
class HANDTRACK_EXPORT Objective {
 public:
  /// Keeps references to `model` and `renderer`, which must outlive the Objective.
  /// Throws InvalidArgument (options.validate()).
  Objective(const HandModel& model, Renderer& renderer, const ObjectiveOptions& options = {});
  ~Objective();
  Objective(Objective&&) noexcept;
  Objective(const Objective&) = delete;
  Objective& operator=(const Objective&) = delete;
  Objective& operator=(Objective&&) = delete;

  const ObjectiveOptions& options() const;
  const HandModel& model() const;

  /// Sets the frame's observation tile on the renderer.
  void setObservation(const ObservationTile& tile);

  /// E for `count` poses into energies[0 .. count). Allocates only when count grows.
  void evaluate(const HandPose* poses, std::size_t count, double* energies);
  /// Same with the separate terms.
  void evaluateTerms(const HandPose* poses, std::size_t count, EnergyTerms* terms);

  /// E from the three sums of one hypothesis and its pose (no rendering).
  EnergyTerms energyFromSums(const HypothesisSums& sums, const HandPose& pose) const;

  /// How well a fit explains the observation, in [0, 1] (1 = perfectly): the product of the
  /// skin agreement 2·Σ(o_s ∧ r_m) / (Σ(o_s ∧ r_m) + Σ(o_s ∨ r_m)) = 1 − terms.skin / λ and the
  /// depth agreement 1 − terms.depth / d_M (terms.depth is the mean clamped depth difference
  /// over the union of observed skin and matched model pixels). The Tracker declares tracking
  /// lost when it stays low; docs/method.md gives the figures.
  double confidence(const EnergyTerms& terms) const;

  /// k_c(h) of the paper (radians, ≥ 0), without λ_k.
  static double collisionPenalty(const HandPose& pose);

 private:
  struct Impl;  // the references, the options and the scratch sums and terms
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack
