// Tracker: frame-to-frame tracking of one hand, the method of the paper's Sec. 2.4–2.5 end to
// end. Each call to track() resamples the observation's region of interest to a tile, seeds a
// particle swarm around the previous solution (particle 0 is the previous solution itself, the
// others Gaussian perturbations of it), and minimises the Objective over the 27 parameters
// within anatomical bounds and a position window around the previous solution.
//
// It starts and recovers by itself (docs/method.md, "Tracker states"): on the first frame that
// shows a hand, and again after the hand was lost or left the view, it estimates the pose from
// that frame alone (PoseInitializer) and tracks from there. Every result carries a state
// (no_hand, initialising, tracking, lost) and a confidence in [0, 1] (Objective::confidence).
// Tracking is declared lost when the confidence stays below lost_confidence for lost_frames
// frames in a row; the next frame with a hand re-initialises. A frame without a hand (too few
// skin or depth pixels in the tile, or an empty ROI) gives state no_hand and never throws.
//
// A Tracker owns its HandModel, Renderer, Objective, PSOOptimizer and PoseInitializer. It is
// move-only in practice (it owns a renderer with threads) and must be used from one thread at a
// time. Everything random flows from TrackerOptions::seed: the same observations in the same order
// give the same results.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/pose_initializer.hpp>
#include <handtrack/pso_optimizer.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/track_result.hpp>

namespace handtrack {

struct HANDTRACK_EXPORT TrackerOptions {
  int particles = 64;    ///< PSO swarm size (paper: 64)
  int generations = 25;  ///< PSO generations per frame, the initial one included (paper: 25)
  int tile_size = 64;    ///< hypotheses are rendered into tile_size × tile_size tiles
  /// Renderer options. Unlike RendererOptions' own default (kAuto), the backend defaults to
  /// kCpu here, so that tracker results do not depend on whether the machine has a GPU (the GL
  /// backend's sums differ from the CPU backend's in the last digits, enough to change a PSO
  /// run); set backend = RendererBackend::kAuto (or kGl) to use a GPU: it is honoured as given.
  RendererOptions renderer = [] {
    RendererOptions r;
    r.backend = RendererBackend::kCpu;
    return r;
  }();
  ObjectiveOptions objective;
  /// Standard deviations of the initial swarm around the previous solution (the authors'
  /// public release: 10 mm per position axis, 0.1 per quaternion component, 0.1 rad per angle).
  double sigma_position_mm = 10.0;
  double sigma_quaternion = 0.1;
  double sigma_angle = 0.1;
  /// The search box for the position: ± this around the previous solution (mm), intersected
  /// with the model's position bounds.
  double position_window_mm = 60.0;
  /// Randomise finger angles during the PSO as the paper does (every 3 generations, half of the
  /// particles, one finger angle each).
  bool randomize_fingers = true;
  std::uint64_t seed = 1;

  /// Estimate the pose from the frame alone on the first frame with a hand (unless reset(pose)
  /// gave one) and after a loss. Off: track from reset()'s pose or the model's default pose,
  /// report lost without re-initialising.
  bool auto_initialize = true;
  /// The single-frame estimator's options; its seed is mixed with the frame count.
  InitializerOptions initializer;
  /// Below this confidence a frame counts as a poor fit (in [0, 1]). Good fits score 0.75–0.85
  /// on clean data and 0.53 or more (1st percentile; minimum 0.36) in the realistic synthetic
  /// scenes (face, torso, forearm, clutter, exposure, Kinect-like depth); a hand model fitted to a
  /// face scores 0.09–0.34 in most frames, a hand tracked 15 cm off about 0. Under the paper's
  /// heaviest synthetic noise (σ = 30 mm, 20 % of the skin flipped) fits score 0.33–0.49
  /// (10th percentile – median), so a loss may be declared there (docs/method.md).
  double lost_confidence = 0.35;
  /// This many poor fits in a row declare tracking lost (>= 1).
  int lost_frames = 5;
  /// A tile with fewer skin pixels and fewer depth readings than this shows no hand (>= 1).
  int min_hand_pixels = 20;

  /// Throws InvalidArgument naming the bad field.
  void validate() const;
};

/// Threads: one thread at a time per Tracker (it owns its renderer's threads); distinct Trackers
/// may run concurrently and give the same results as run one after the other
/// (Tracker.TwoTrackersInTwoThreadsMatchTheSameTwoInSequence); handPrior() and the const accessors
/// must not overlap track().
class HANDTRACK_EXPORT Tracker {
 public:
  /// Creates the renderer (throws RuntimeError if the backend is unavailable) and validates
  /// the options. The first frame with a hand initialises (auto_initialize), unless reset(pose)
  /// gives the pose to start from.
  explicit Tracker(const HandModel& model, const TrackerOptions& options = {});
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  const HandModel& model() const;
  const TrackerOptions& options() const;
  Renderer& renderer();

  /// Sets the pose to track from (clamped into the model's bounds) and restarts the frame count.
  void reset(const HandPose& pose);
  /// Starts over: the next frame with a hand initialises (auto_initialize) or tracking restarts
  /// from the model's default pose; the frame count restarts.
  void reset();
  /// The pose the next frame starts from (the last solution).
  const HandPose& current() const;
  /// What the next frame's ObservationBuilder::build should be told about the hand: the
  /// current pose's position and wrist plane while tracking, nothing when the next frame with a
  /// hand initialises (first frame, after no_hand or lost), so that the builder searches the
  /// whole image again. With auto_initialize off the tracker never initialises: this is then
  /// always the current pose's prior (the default pose before the first frame).
  std::optional<HandPrior> handPrior() const;

  /// Solves one frame. Throws InvalidArgument for an invalid observation (images that do not
  /// match the camera); an observation without a hand is valid and gives state no_hand.
  TrackResult track(const Observation& observation);
  /// The same into `result`, reusing its keypoint buffer: with the tracker's own buffers reused
  /// too, a frame tracked from the previous one allocates nothing once warm (the initialiser's
  /// frames may). Every field of `result` is overwritten.
  void track(const Observation& observation, TrackResult& result);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack
