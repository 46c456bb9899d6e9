// ShapeCalibrator: fits the hand model's shape to the person in front of the camera, after
// Makris & Argyros, "Model-based 3D hand tracking with on-line hand shape adaptation"
// (BMVC 2015): from a set of observations of one hand it estimates a HandDescription whose
// dimensions explain all of them at once, so that the Tracker can then track with the user's
// own hand instead of the default adult hand.
//
// The shape (ShapeParameters), all factors applied to a base HandDescription
// (ShapeCalibratorOptions::base: the default right hand unless set; give defaultLeft() for a
// left hand); docs/calibration.md gives the reasons:
//   scale          the description's global `scale` (every length, radius, base, the wrist)
//   palm_width     × palm.half_width and × every finger base's x (the knuckle line widens)
//   palm_length    × palm.length, palm.cap_length, the wrist's y and every finger base's y
//   finger_length  per finger (thumb, index, middle, ring, pinky): × its three segment lengths
//   thickness      × every radius and palm.half_thickness (only with fit_thickness)
// Global scale and the relative factors are redundant for lengths (0.9 × 1.0 = 1.0 × 0.9): a
// weak prior (prior_weight) pulls the relative factors toward 1, so a uniformly smaller hand is
// explained by `scale`, and the radii (which only `scale` changes unless fit_thickness is on)
// tell the two apart.
//
// The method, alternating as in Makris & Argyros (docs/calibration.md gives the reasons):
//  0. Outline: each frame's hand pixels are closed (close_outline): a depth sensor's dropped
//     outline readings would otherwise shrink the fitted hand; each frame's tile is then made by
//     area (makeCoverageTile: makeTile's tile is 1–2 % too large). Poses: the frames are tracked in
//     order by a Tracker with the base model (pose_particles × final_pose_generations; it
//     initialises itself on the first frame with a hand; a frame it fits below its
//     lost_confidence, following the frame before, is tracked again from its own initialisation
//     and the better fit kept), unless the caller gives a pose per frame.
//  1. Frame choice: frames with a hand whose initial fit reaches min_confidence are usable; the
//     better-fitting half of them (at least min_frames) are candidates. Of these, the frame with
//     the largest silhouette (an open hand facing the camera) is taken first, then, up to
//     max_frames, each time the candidate whose pose (20 finger angles and the palm normal) is
//     farthest from those already taken, so that different articulations enter.
//  2. Rounds (rounds times), coarse to fine (round 1 frees the global scale only, round 2 adds
//     the palm, later rounds everything):
//     a. in every chosen frame a joint search of that frame's pose and the shape (one PSO of
//        pose_particles × pose_generations over the 27 pose parameters and the shape, seeded
//        around the frame's last pose and the current shape, the Tracker's search box and
//        finger randomisation, half of the swarm proposing straightened fingers of other
//        lengths), scored by E plus the shape prior plus the DIP–PIP coupling;
//     b. a search of the shape over all chosen frames at once (PSO, shape_particles ×
//        shape_generations, seeded with the current shape and the frames' own estimates) that
//        minimises Σ_frames E(h_k(shape), O_k) / frames + prior with every frame's pose held:
//        the paper's Eq. 1 summed over the frames.
//  3. A last pose search per frame with the final shape pinned (final_pose_generations, without
//     the coupling) gives the reported per-frame fits.
//  4. Passes (passes, 3): the frames are tracked again in order with the fit (the Tracker of
//     step 0, re-initialising a frame it cannot follow as step 0 does), and 1–3 run again from
//     those poses with the fit as the base; the last pass's fit is the result.
// Going on tracking with the fit (online calibration): give a Tracker the fitted description and
// let it track the calibration frames again in order before the next frame, so that it starts
// from a pose of its own; a pose tracked with the base model is no such start (a default model
// on a smaller hand curls its fingers to fit, and the fit started there can keep the curl or
// lose the hand: docs/calibration.md, "The hand-over after --calibrate").
// OnlineShapeCalibration (below) does both, and handtrack_track --calibrate N and the live
// programs' --calibrate N use it.
// Units: mm, camera frame; factors are dimensionless. Everything random flows from
// ShapeCalibratorOptions::seed: the same frames, poses and options give the same result.
// A ShapeCalibrator owns a renderer (threads) and must be used from one thread at a time.
// Errors: InvalidArgument for bad options, invalid observations, a pose count that does not
// match the frame count; RuntimeError when too few frames show a hand (or fit well enough) to
// calibrate, naming how many did and how many are needed.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <handtrack/export.hpp>
#include <handtrack/hand_description.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/track_result.hpp>

namespace handtrack {

class Tracker;

/// The calibrated quantities (see the file comment for what each one multiplies).
struct HANDTRACK_EXPORT ShapeParameters {
  double scale = 1.0;
  double palm_width = 1.0;
  double palm_length = 1.0;
  std::array<double, kNumFingers> finger_length = {1.0, 1.0, 1.0, 1.0, 1.0};
  double thickness = 1.0;

  /// Number of parameters in the vector form: 8 + (thickness ? 1 : 0).
  static int dimension(bool thickness);
  /// Vector form: scale, palm_width, palm_length, 5 finger lengths[, thickness].
  std::vector<double> toVector(bool thickness) const;
  static ShapeParameters fromVector(const double* v, bool thickness);

  /// `base` with these factors applied; the result is validated (InvalidArgument for
  /// non-positive or non-finite factors).
  HandDescription apply(const HandDescription& base) const;
};

/// The shape measured on a description in mm (after `scale`): what the calibration's errors are
/// reported in.
struct HANDTRACK_EXPORT ShapeMeasures {
  /// Per finger, the sum of its three segment lengths × scale (thumb: CMC to tip), mm.
  std::array<double, kNumFingers> finger_length_mm = {};
  double palm_width_mm = 0.0;   ///< 2 × palm.half_width × scale
  double palm_length_mm = 0.0;  ///< (palm.length + 2 × cap_length) × scale
  double scale = 1.0;

  static ShapeMeasures of(const HandDescription& description);
};

/// Anatomical bounds of the search, [lower, upper] per quantity; each must contain 1.
struct HANDTRACK_EXPORT ShapeBounds {
  /// 0.7–1.3 × the default's 185 mm hand length is 130–240 mm: past both ends of the adult
  /// range (Greiner 1991: 1st–99th percentile about 165–215 mm), older children included.
  double scale_lower = 0.7, scale_upper = 1.3;
  double palm_lower = 0.85, palm_upper = 1.15;    ///< palm width and length, relative
  double finger_lower = 0.8, finger_upper = 1.2;  ///< each finger's length, relative
  double thickness_lower = 0.8, thickness_upper = 1.2;
};

struct HANDTRACK_EXPORT ShapeCalibratorOptions {
  /// The description whose shape is calibrated; its handedness, rest angles and bounds are
  /// kept. Default: the default right hand.
  HandDescription base = HandDescription::defaultRight();
  ShapeBounds bounds;
  bool fit_thickness = false;  ///< also fit the radii and palm thickness (thickness factor)
  int min_frames = 5;          ///< fewer usable frames than this: RuntimeError (>= 1)
  int max_frames = 15;         ///< frames the rounds work on (>= min_frames)
  /// A frame is usable when its initial fit's confidence reaches this (in [0, 1)).
  double min_confidence = 0.2;
  /// Share of the usable frames, the best-fitting first, that are candidates for the frame
  /// choice (at least min_frames), in (0, 1].
  double candidate_fraction = 0.5;
  /// The candidates are ranked by confidence × (silhouette area / the largest one's)^this: 0
  /// ranks by fit alone; larger values prefer open hands facing the camera (>= 0).
  double candidate_area_exponent = 0.0;
  int rounds = 6;  ///< pose search + shape search alternations (>= 1)
  /// Passes (>= 1): each pass after the first tracks the frames again, in order, with the last
  /// pass's fit (better poses) and calibrates again from those poses, with that fit as its base
  /// (its prior is centred there; the bounds stay those of the factors relative to `base`).
  /// The frames should then be consecutive, as a tracker sees them; a frame that this
  /// re-tracking, following the frame before, fits below the tracker's lost_confidence (0.35)
  /// is tracked again from its own initialisation (the better fit kept), and a frame whose
  /// followed fit was poor, or that still fits below lost_confidence (or min_confidence if that
  /// is higher), keeps the last pass's pose where that fits the new shape better, so frames
  /// far apart still calibrate.
  int passes = 3;
  int pose_particles = 64;
  /// Generations of the joint pose-and-shape searches of the rounds (step 2a). Twice the
  /// Tracker's 25: with 25 the shape was fitted to poses whose energy was about twice that of the
  /// true poses with the same shape, and 50 fits better over the shape experiment's three seeds
  /// (docs/calibration.md, "Session 11").
  int pose_generations = 50;
  /// Generations of the pose searches with the shape held (>= 1): the tracking of the frames
  /// (step 0 and each further pass) and the last search per frame with the final shape.
  int final_pose_generations = 25;
  int shape_particles = 32;
  int shape_generations = 30;
  /// Weight of the prior Σ ((f − 1) / 0.1)² over the relative factors (palm width and length,
  /// finger lengths, thickness), in units of the per-frame energy. >= 0.
  double prior_weight = 0.02;
  /// The prior's spread of each relative factor (> 0): prior_weight · Σ ((f − 1) / sigma)². The
  /// fingers' is wider: a finger's length varies more between people than the palm's
  /// proportions do, and a tight finger prior pulls the scale toward the fingers' mean.
  double palm_prior_sigma = 0.1;
  double finger_prior_sigma = 0.2;
  double thickness_prior_sigma = 0.1;
  /// Weight of the anatomical coupling of each finger's distal to its middle joint (DIP ≈ 2/3
  /// PIP, a soft penalty over index to pinky, in units of the per-frame energy; its form under
  /// dip_pip_tolerance) during the calibration's pose searches. Without it a finger model that is
  /// too long fits nearly as well as the right one by curling its distal phalanx toward the
  /// camera (docs/calibration.md). 0 = off; >= 0.
  double dip_pip_coupling = 4.0;
  /// The coupling's free band (rad, >= 0): |DIP − 2/3·PIP| up to this costs nothing, beyond it
  /// the penalty grows as ((|DIP − 2/3·PIP| − tolerance) / 0.25 rad)². People flex the distal
  /// joint on its own within about this band (a hook grip, a pinch); the curl that hides a too
  /// long finger lies far outside it (DIP 1.3–1.6 rad at PIP 0.1).
  double dip_pip_tolerance = 0.5;
  /// Close the outline of each frame's hand pixels (a 3 × 3 morphological closing) before
  /// fitting: depth sensors lose about half of the readings on the hand's outline, and a
  /// segmentation that keeps only pixels with a reading loses them from the silhouette too,
  /// which would shrink the calibrated hand. Filled pixels get their neighbours' mean depth.
  bool close_outline = true;
  /// Spread of the initial shape swarm around the current shape (factor units, > 0).
  double shape_sigma = 0.04;
  int tile_size = 64;
  /// Renderer options. Unlike RendererOptions' own default (kAuto), the backend defaults to
  /// kCpu here, so that calibration results do not depend on whether the machine has a GPU (the GL
  /// backend's sums differ from the CPU backend's in the last digits, enough to change a PSO
  /// run); set backend = RendererBackend::kAuto (or kGl) to use a GPU: it is honoured as given.
  RendererOptions renderer = [] {
    RendererOptions r;
    r.backend = RendererBackend::kCpu;
    return r;
  }();
  ObjectiveOptions objective;
  std::uint64_t seed = 1;

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
};

/// One chosen frame's fit with the final shape (the frames chosen by the last pass).
struct HANDTRACK_EXPORT CalibrationFrame {
  int index = 0;            ///< index into the frames given to calibrate()
  HandPose pose;            ///< the pose with the final shape
  double energy = 0.0;      ///< E of that pose with the final shape
  double confidence = 0.0;  ///< Objective::confidence with the final shape
  /// The same with the last pass's base and its starting pose (with one pass: the base shape
  /// and the given pose).
  double initial_confidence = 0.0;
};

struct HANDTRACK_EXPORT CalibrationResult {
  HandDescription description;  ///< the base with `shape` applied (validated)
  ShapeParameters shape;
  ShapeMeasures measures;                ///< of `description`, mm
  std::vector<CalibrationFrame> frames;  ///< the chosen frames, in the order chosen
  int usable_frames = 0;                 ///< frames with a hand whose fit reached min_confidence
  /// Mean energy / confidence over the chosen frames: with the base shape and the initial
  /// poses (the first pass's frames), and with the final shape and poses (the last pass's).
  double initial_energy = 0.0, final_energy = 0.0;
  double initial_confidence = 0.0, final_confidence = 0.0;
  /// Mean objective of the shape search (energy + prior) after each round, every pass's rounds
  /// in order (rounds × passes values; each pass's prior is centred on its own base).
  std::vector<double> round_objective;
  /// Parameters that ended within 0.5 % of the search range of a bound ("scale", ...): the
  /// data asked for more than the bounds allow.
  std::vector<std::string> at_bound;
  std::int64_t evaluations = 0;  ///< hypotheses rendered, the initial tracking included
  double seconds = 0.0;          ///< wall time of calibrate()

  /// A few lines: the shape, the measures (mm), the fit before and after, frames, bounds hit,
  /// evaluations and time; and a warning line when the final confidence is below the initial
  /// one (the fit scores lower than the base model did).
  std::string briefReport() const;
};

/// How far a calibration has come: what ShapeCalibrator::setProgress()'s callback is given,
/// after each frame tracked, each frame's joint search of a round, each round's shape search and
/// each chosen frame's last pose search.
struct HANDTRACK_EXPORT CalibrationProgress {
  enum class Stage {
    kTracking,  ///< the frames tracked in order (calibrate(frames)' first tracking; a later
                ///< pass's re-tracking)
    kRounds,    ///< the rounds' pose and shape searches (step 2 of the method)
    kFinal,     ///< the last pose search per chosen frame with the shape pinned (step 3)
  };
  int pass = 1;    ///< the pass under way, 1 .. passes
  int passes = 1;  ///< ShapeCalibratorOptions::passes
  Stage stage = Stage::kTracking;
  /// Done of this stage so far, of `steps`: frames tracked (kTracking), rounds (kRounds: a round
  /// counts once its shape search is done), chosen frames searched (kFinal).
  int step = 0;
  int steps = 0;
  /// Share of the whole calibration done, in [0, 1], by the hypotheses it plans to render (an
  /// estimate: it plans for the most frames the choice can take, and not for the frames that a
  /// tracking initialises again). Never decreases; 1 only in the last report of a calibration
  /// that succeeds.
  double fraction = 0.0;
  double seconds = 0.0;  ///< since calibrate() started
};

/// What trackCalibrationFrame() did with one frame.
struct HANDTRACK_EXPORT FrameTrack {
  TrackResult result;  ///< the fit kept
  /// The tracker followed the frame before (state kTracking or kLost) and fitted the frame below
  /// its lost_confidence, whichever fit was kept.
  bool poor_followed_fit = false;
  bool reinitialised = false;    ///< `result` is the fit from the frame's own initialisation
  std::int64_t evaluations = 0;  ///< hypotheses rendered, both trackings
};

/// One frame of a calibration's tracking in order, as ShapeCalibrator::calibrate (the first
/// tracking and every pass's) and handtrack_calibrate do it: `tracker.track(frame)`; a fit that
/// followed the frame before but is below the tracker's lost_confidence is tracked again from
/// the frame's own initialisation (Tracker::reset()), on `fresh()`'s observation if `fresh` is
/// given (say the frame segmented again without a prior; called once, only then) and on
/// `frame` otherwise, and the better fit kept. Where the followed fit stays, the tracker goes on
/// from it, or initialises on the next frame if it was kLost, as it would have. Frames may lie
/// farther apart than a tracker follows (every 20th of a recording), and a Tracker
/// re-initialises by itself only after lost_frames poor fits in a row (docs/calibration.md,
/// "Session 19" and "Session 20"). Errors: those of Tracker::track.
HANDTRACK_EXPORT FrameTrack
trackCalibrationFrame(Tracker& tracker, const Observation& frame,
                      const std::function<const Observation&()>& fresh = {});

/// Threads: owns a renderer: one thread at a time; distinct calibrators may run concurrently.
class HANDTRACK_EXPORT ShapeCalibrator {
 public:
  /// Validates the options (InvalidArgument) and creates the renderer (RuntimeError if the
  /// backend is unavailable).
  explicit ShapeCalibrator(const ShapeCalibratorOptions& options = {});
  ~ShapeCalibrator();
  ShapeCalibrator(ShapeCalibrator&&) noexcept;
  ShapeCalibrator& operator=(ShapeCalibrator&&) noexcept;
  ShapeCalibrator(const ShapeCalibrator&) = delete;
  ShapeCalibrator& operator=(const ShapeCalibrator&) = delete;

  const ShapeCalibratorOptions& options() const;

  /// Calls `callback` as each calibrate() goes on (CalibrationProgress says when), on the
  /// thread that runs calibrate(), between renders: a progress line, or a way to stop. An
  /// exception the callback throws ends the calibration and propagates out of calibrate()
  /// unchanged; the calibrator can calibrate again. Empty (the default): no reports. It does not
  /// change the result. Not to be called from the callback itself.
  void setProgress(std::function<void(const CalibrationProgress&)> callback);

  /// Calibrates on `frames` (consecutive frames of one hand, as a tracker would see them). The
  /// poses to start from come from tracking the frames in order with the base model; a frame
  /// that tracking fits below TrackerOptions::lost_confidence is tracked again from its own
  /// initialisation and the better fit kept (frames farther apart than the tracker follows).
  CalibrationResult calibrate(const std::vector<Observation>& frames);
  /// The same starting from the caller's pose of each frame (e.g. the tracker's results; one
  /// per frame, of the base model's parameters). `confidences`, if not empty, one per frame,
  /// say which frames are usable (a frame with an empty ROI never is); empty = computed.
  CalibrationResult calibrate(const std::vector<Observation>& frames,
                              const std::vector<HandPose>& poses,
                              const std::vector<double>& confidences = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Options of OnlineShapeCalibration.
struct HANDTRACK_EXPORT OnlineCalibrationOptions {
  /// The tracked frames to calibrate on: the first `frames` the caller adds (>= 1). At least
  /// calibrator.min_frames of them must show a hand that fits, or calibrate() throws; 120 (4 s at
  /// 30 fps: show the open hand, then flex each finger) is what docs/calibration.md measured.
  int frames = 120;
  /// Keep the frames after calibrate() for handOver() (the frames' images stay in memory until
  /// then). Turn it off when the next frame does not follow the N-th: a live sensor whose frames
  /// go on while the fit runs (seconds; after a 3 s gap the hand-over's pose is stale: 6.26 mm
  /// mean keypoint error against 4.96 for the fit initialising itself, docs/calibration.md
  /// "Live"; better, fit with startCalibration() while the old model tracks on and let
  /// takeOver() start the fit: 4.84), or every frame tracked from its own initialisation
  /// (Tracker::reset() before each). The frames are then freed at once. Where the next frame
  /// does follow (a recording), keep it on: 4.37 against 5.09.
  bool hand_over = true;
  /// The calibration; its `base` must be the description of the model the frames were tracked
  /// with (the poses are that model's).
  ShapeCalibratorOptions calibrator;

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
};

/// Calibration while tracking (handtrack_track --calibrate N, the live programs' --calibrate N):
/// the caller tracks with a model, add()s every tracked frame until due(), calibrate()s, makes a
/// Tracker with the fit's description, and lets handOver() track the kept frames again with it
/// before the next frame, so that the new tracker goes on from a pose of its own (a live sensor,
/// whose frames go on during the fit: startCalibration() and takeOver() instead, with hand_over
/// off):
///
///   OnlineCalibrationOptions oc;
///   oc.calibrator.base = model.description();
///   OnlineShapeCalibration calibration(oc);
///   for (each frame) {
///     const TrackResult r = tracker.track(observation);   // (use r)
///     if (calibration.add(observation, r)) {              // the N-th frame
///       const CalibrationResult fit = calibration.calibrate();   // seconds; fit.description
///       tracker = Tracker(HandModel(fit.description), tracker.options());
///       calibration.handOver(tracker);                    // from the first tracker's start
///       // (and ObservationBuilderOptions::hand_length_mm = handLengthMm(the fit's model))
///     }
///   }
///
/// The frames kept are the caller's observations as given (copies) with the tracker's poses
/// and confidences (a frame without a hand is kept and counts as unusable). Deterministic as
/// ShapeCalibrator is. Measured: after the hand-over the fit tracks the rest of the synthetic
/// sequence as well as the true model does (5.05 against 4.98 mm mean keypoint error over 48
/// cases; the default model going on: 5.6–28.4 mm; docs/calibration.md, "The hand-over after
/// --calibrate").
/// Threads: one thread at a time calls it; it owns a ShapeCalibrator while calibrate() runs,
/// and on a thread of its own after startCalibration().
class HANDTRACK_EXPORT OnlineShapeCalibration {
 public:
  /// Validates the options (InvalidArgument).
  explicit OnlineShapeCalibration(const OnlineCalibrationOptions& options = {});
  ~OnlineShapeCalibration();
  OnlineShapeCalibration(OnlineShapeCalibration&&) noexcept;
  OnlineShapeCalibration& operator=(OnlineShapeCalibration&&) noexcept;
  OnlineShapeCalibration(const OnlineShapeCalibration&) = delete;
  OnlineShapeCalibration& operator=(const OnlineShapeCalibration&) = delete;

  const OnlineCalibrationOptions& options() const;

  /// Keeps one tracked frame (the observation, result.pose, result.confidence; a kNoHand result
  /// counts as unusable) while fewer than `frames` are kept and nothing was calibrated. Returns
  /// true when this frame was the last one needed: calibrate() is due. Otherwise (before, and
  /// after the calibration) false.
  bool add(const Observation& observation, const TrackResult& result);
  /// `frames` frames are kept and not yet calibrated.
  bool due() const;
  /// calibrate() has succeeded.
  bool calibrated() const;
  /// Frames kept for the calibration (0 once calibrated).
  int kept() const;

  /// Fits the shape on the frames kept so far (usually all `frames`; fewer, say when a live run
  /// stops early, are allowed) with the tracker's poses as the starting poses
  /// (ShapeCalibrator::calibrate(frames, poses, confidences)). With hand_over the frames stay for
  /// handOver(), else they are freed. Errors: RuntimeError when no frame is kept or the
  /// calibration already ran; those of ShapeCalibrator (RuntimeError when too few frames show a
  /// hand), after which nothing has changed: the frames are still kept, add() still stops at
  /// `frames`, and the caller decides (go on with the model it has, or start over with a new
  /// OnlineShapeCalibration).
  CalibrationResult calibrate();

  /// calibrate() on a thread of its own: returns at once, and the caller goes on tracking with
  /// the model it has while the fit runs (a live sensor, whose frames go on: the fit takes
  /// seconds, BM_Calibrate120FramesFromPoses). Poll finished() between frames; wait() then
  /// returns the result, or throws the calibration's error, and leaves the state calibrate()
  /// would have. Until wait(), add() keeps nothing, due() is false, and calibrate(),
  /// startCalibration() throw RuntimeError. The result is the same as calibrate()'s
  /// (deterministic: it reads only the kept frames). With hand_over off, let takeOver() start
  /// the fit's tracker on the next frame (measured against pausing for the fit:
  /// docs/calibration.md, "Live since session 22"). The calibration's thread runs renderer
  /// threads of its own (calibrator.renderer.threads). The destructor (and a move onto this
  /// object) waits for a calibration still running. Errors: those of calibrate() that it checks
  /// before it starts (no frame, already ran); std::system_error when no thread can be started.
  void startCalibration();
  /// startCalibration() ran and wait() has not.
  bool calibrating() const;
  /// The share of the calibration under way that is done (CalibrationProgress::fraction): 0
  /// before a calibration, 1 after one that succeeded; after a failed one, what it had reached.
  /// Any thread may call it while startCalibration()'s fit runs (so long as the object is not
  /// moved or destroyed meanwhile).
  double progress() const;
  /// The calibration startCalibration() started has ended, successfully or not: wait() returns
  /// at once. False when none was started.
  bool finished() const;
  /// Waits for startCalibration()'s calibration to end and returns its result, as calibrate()
  /// would have: errors and the state after them are calibrate()'s. RuntimeError when none was
  /// started.
  CalibrationResult wait();

  /// The fit's first frame after a calibration while the old model tracked on (startCalibration()
  /// with hand_over off): the frame tracked from the fit's own initialisation (`tracker`, made
  /// with the fit as for handOver(), after Tracker::reset()) and, given `from` (the old model's
  /// last pose, none when it had no hand), from that pose (a second Tracker of the same model
  /// and options, reset(from)); the better confidence is kept (a fit with a hand over one
  /// without; a tie to `from`), and `tracker` becomes the tracker that made it (moved in: its
  /// renderer may be another), so that it goes on exactly as that start alone would have.
  /// FrameTrack::reinitialised: the initialisation's fit was kept; poor_followed_fit: the fit
  /// from `from` had a hand and stayed below lost_confidence. `observe(t)` builds the frame's
  /// observation for the tracker `t` as it is (ObservationBuilder::build with t.handPrior():
  /// the whole image for the initialisation, then the window around `from`); it is called once
  /// per start, in that order, and its observation is read before the next call. Why both: the
  /// old model may have lost a hand of another size, and its pose then leads the fit astray;
  /// measured over the 48 hand-over cases after a 3 s fit (docs/calibration.md, "Live since
  /// session 22"): from the pose alone three cases stay 16-22 mm off, from both none. Errors:
  /// RuntimeError when nothing was calibrated or a hand-over is pending (hand_over on:
  /// handOver() instead), InvalidArgument when the tracker's model is not the fit; those of
  /// Tracker (its construction, track()) and of `observe`.
  FrameTrack takeOver(Tracker& tracker, const std::optional<HandPose>& from,
                      const std::function<const Observation&(const Tracker&)>& observe);

  /// A hand-over is due: calibrate() succeeded with hand_over and handOver() has not run.
  bool handOverPending() const;
  /// `tracker` (made with the fit: its model's description must be the CalibrationResult's)
  /// tracks the kept frames again, in order, from `start` if given (Tracker::reset(start)),
  /// else from its own initialisation (Tracker::reset()), as the first tracker did; the frames
  /// are then freed. Returns the number of frames tracked (0 when no hand-over is pending; the
  /// tracker is then untouched). The next frame the caller tracks starts from the last of them.
  /// Errors: InvalidArgument when the tracker's model is not the fit; those of Tracker::track.
  int handOver(Tracker& tracker, const std::optional<HandPose>& start = std::nullopt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack
