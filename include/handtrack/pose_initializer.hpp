// PoseInitializer: the hand's pose from a single observation with no prior, the paper's last
// experiment (Sec. 3, Fig. 4), which the Tracker uses to start and to recover by itself.
//
// The method (choices and the figures behind the defaults: docs/method.md, "Initialisation"):
//  1. Where: the 3D centroid of the observation's depth readings inside its ROI (the kept
//     depth of the largest skin blob), pushed 10 mm back along the viewing axis.
//  2. Starts: hand poses spread around it: roll_steps rotations about the viewing axis, the
//     palm facing the camera and facing away (both_sides), an open and a closed hand
//     (closed_hands); an open hand's palm centre is put 30 mm from the centroid toward the
//     wrist, since the fingers pull the centroid away from the palm.
//  3. Screening: a short PSO run (particles × screening_generations) from each start, in a
//     broad box (position ± position_window_mm around the centroid, any orientation, the full
//     joint ranges), the swarm seeded around the start.
//  4. Refinement: the refined_starts best screened poses each get a long run
//     (particles × refinement_generations); the best energy wins.
//  5. Mirror test (test_mirrored): the paper's single-frame estimates show a secondary error
//     mode near 8 cm from poses that look alike from the camera but are turned over (palm for
//     back). The winner turned by π about its own long axis, and about the viewing axis, is
//     refined (particles × mirror_generations) and replaces the winner when it scores lower.
// Every random draw comes from the seed; the same observation and seed give the same result.
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>

namespace handtrack {

struct HANDTRACK_EXPORT InitializerOptions {
  int particles = 64;              ///< swarm size of every run
  int screening_generations = 10;  ///< generations of each start's screening run
  int refined_starts = 4;          ///< best screened starts refined with a long run
  int refinement_generations = 40;
  int roll_steps = 8;        ///< rotations about the viewing axis (360° / roll_steps apart)
  bool both_sides = true;    ///< starts with the palm toward and away from the camera
  bool closed_hands = true;  ///< starts with open and with closed hands
  bool test_mirrored = true;
  int mirror_generations = 25;
  double position_window_mm = 80.0;  ///< the position box: ± this around the centroid
  /// Spread of each swarm around its start (mm; quaternion components; radians).
  double sigma_position_mm = 15.0;
  double sigma_quaternion = 0.2;
  double sigma_angle = 0.3;
  int tile_size = 64;  ///< hypotheses are rendered into tile_size × tile_size tiles
  std::uint64_t seed = 1;

  /// Throws InvalidArgument naming the bad field.
  void validate() const;
  /// Number of starts: roll_steps × (both_sides ? 2 : 1) × (closed_hands ? 2 : 1).
  int starts() const;
  /// Hypotheses scored by one estimate().
  std::int64_t evaluations() const;
};

struct HANDTRACK_EXPORT InitializerResult {
  bool hand_found = false;  ///< false: the observation holds no depth reading in its ROI
  HandPose pose;            ///< the estimate (unit quaternion); the model's default if none
  double energy = 0.0;      ///< E(pose, O)
  EnergyTerms terms;        ///< its terms
  double confidence = 0.0;  ///< Objective::confidence(terms)
  Eigen::Vector3d centroid_mm = Eigen::Vector3d::Zero();  ///< where the starts were placed
  bool mirrored = false;                                  ///< the mirror test replaced the winner
  std::int64_t evaluations = 0;                           ///< hypotheses scored
  double seconds = 0.0;                                   ///< wall time
};

/// Threads: keeps the renderer by reference and its own swarm: one thread at a time, under the
/// renderer's rule (it holds a Renderer::bindThread() binding during estimate()); distinct
/// initialisers on distinct renderers may run concurrently.
class HANDTRACK_EXPORT PoseInitializer {
 public:
  /// Keeps references to `model` and `renderer`, which must outlive it. Throws InvalidArgument
  /// for bad options.
  PoseInitializer(const HandModel& model, Renderer& renderer,
                  const InitializerOptions& options = {}, const ObjectiveOptions& objective = {});
  ~PoseInitializer();
  PoseInitializer(const PoseInitializer&) = delete;
  PoseInitializer& operator=(const PoseInitializer&) = delete;

  const InitializerOptions& options() const;

  /// Estimates the pose seen in `observation` with options().seed. Throws InvalidArgument for
  /// an invalid observation; one without a hand gives hand_found = false.
  InitializerResult estimate(const Observation& observation);
  /// The same with an explicit seed (repetitions, re-initialisation in a tracker).
  InitializerResult estimate(const Observation& observation, std::uint64_t seed);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack
