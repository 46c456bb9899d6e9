// Synthetic RGB-D sequences with ground truth, after the paper's quantitative evaluation
// (Oikonomidis et al., BMVC 2011, Sec. 3): a 360-frame sequence of everyday hand motion,
// rendered at a settable mean distance and viewpoint, with the paper's two noise models.
//
// Motion. The ground truth interpolates a fixed schedule of key poses (joint angles, hand
// orientation) with a cosine ease (zero velocity at every key, C¹ everywhere), the orientation
// by slerp, plus a slow global translation of a few centimetres. Frame i of `frames` samples
// the schedule at key time s = i · 359 / (frames − 1), so the schedule stretches to any frame
// count; in key time (= frame index for the default 360 frames, 30 fps):
//     0– 10  open hand (HandModel::defaultPose()'s articulation), palm toward the camera
//    10– 70  waving, fingers spread: the hand rocks ±0.45 rad about the palm normal, pivoting
//            at the wrist (extremes at 25, 40, 55)
//    70–130  palm rotations about the hand's long axis, with a slight wrist tilt: the palm
//            turns away by +70° (85), back (100), by −70° (115), back (130)
//   130–154  the thumb flexes across the palm (142) and extends
//   154–234  index, middle, ring, pinky flex in turn (fully flexed at 170, 186, 202, 218), as a
//            wave: while one finger extends the next one flexes
//   234–264  pinch: thumb tip against the index tip (tip-sphere centres 16 mm apart) reached at
//            248, held to 254, released
//   264–306  fist: the fingers close (280), the thumb folds over them (290), held to 298, the
//            thumb opens again (306)
//   306–359  grasp: all fingers half-flexed as around a ≈ 5 cm cylinder, thumb opposed,
//            reached at 320 and held while the wrist turns (340, 359)
// Global translation about the mean position c = (0, 0, distance_mm): x = 30 sin(2πs/359),
// y = 20 sin(4πs/359), z = 25 sin(6πs/359) mm, zero at frame 0 and of mean 0 over the
// sequence, so the mean depth of the palm centre is distance_mm (within a few mm: rotations
// pivot at the wrist). Every pose is clamped into the model's bounds. No keypoint moves more
// than ≈ 20 mm between consecutive frames of the default sequence (proportionally less for
// longer ones), i.e. at most ≈ 0.6 m/s at 30 fps.
// The ground truth depends only on the model and the geometric options (frames, distance,
// viewpoint), never on the seed.
//
// Viewpoint. Moving the camera on a sphere about the hand's mean position is implemented by
// the equivalent rigid motion of the whole hand trajectory about that point (the camera stays
// at the origin looking down +z). Azimuth a moves the camera about the vertical (image y) axis
// toward +x (a = π shows the back of the hand), elevation e moves it up (toward −y) so that it
// looks down on the hand; the camera keeps no roll and stays distance_mm from c, i.e. it sits at
// c + distance_mm · (sin a cos e, −sin e, −cos a cos e) in the default camera frame. A pose
// (position, orientation) of the default view becomes (c + R·(position − c), R·orientation),
// R = Rx(e)·Ry(a).
//
// Noise (the paper's two models; both seeded from (seed, frame index), so frame(i) is the same
// whenever it is asked for, in any order):
//  - depth: N(0, depth_noise_mm²) added independently to every rendered depth reading (pixels
//    showing no hand stay 0); a noisy value that would fall below 1 mm is clamped to 1 mm, so a
//    pixel has a reading exactly where the hand is;
//  - skin: exactly round(skin_flip_fraction · width · height) pixels of the whole image, drawn
//    without replacement, have their skin label flipped.
// The colour image and the region of interest are always noise-free.
//
// Scene (SequenceOptions::scene, synth/scene.hpp, docs/scenes.md): a forearm, the person's head
// and torso, a skin-coloured distractor, background planes, exposure and white balance, and a
// Kinect-like sensor model. They change color_bgr, scene_depth and scene_labels only:
// `observation` stays the ideal hand-only one, so the paper's experiments are the same, bit for
// bit, whatever the scene. With every scene option off, scene_depth == observation.depth and
// color_bgr is the hand-only image.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/synth/scene.hpp>

namespace handtrack::synth {

struct HANDTRACK_EXPORT SequenceOptions {
  int frames = 360;   ///< number of frames (>= 1); the key-pose schedule stretches to it
  double fps = 30.0;  ///< frame rate (> 0), for the timestamps
  /// Mean distance of the palm centre from the camera, mm (>= 200; the paper goes 500 to 2500).
  double distance_mm = 500.0;
  /// Camera placement on the sphere about the hand's mean position, radians (see the header).
  double viewpoint_azimuth_rad = 0.0;
  double viewpoint_elevation_rad = 0.0;
  double depth_noise_mm = 0.0;      ///< σ of the Gaussian depth noise, mm (>= 0)
  double skin_flip_fraction = 0.0;  ///< fraction of all pixels whose skin label flips, [0, 1]
  int roi_margin_px = 10;           ///< margin of the ROI around the silhouette, pixels (>= 0)
  std::uint64_t seed = 1;           ///< seed of the noise only
  /// The camera; default: a Kinect-v1-like VGA camera (fx = fy = 575.8, cx = 319.5,
  /// cy = 239.5, 640 × 480).
  CameraIntrinsics camera = kinectCamera();
  /// What else the frames show besides the hand, and the depth sensor model (synth/scene.hpp);
  /// all off by default (the paper's hand-only frames).
  SceneOptions scene;

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;

  /// The Kinect-v1-like VGA camera of the default options.
  static CameraIntrinsics kinectCamera();

  /// The 8 viewpoints of the paper's Fig. 2(d) as (azimuth, elevation) pairs in radians. The
  /// paper places the camera "at 8 positions dispersed on the surface of a hemisphere" without
  /// giving them; here: azimuths k·π/4 (k = 0..7, a full turn about the hand, so the back of
  /// the hand is seen from k = 3..5) at an elevation of π/6 (30° above the hand).
  static std::vector<std::pair<double, double>> paperViewpoints();
};

/// One rendered frame with its ground truth.
struct HANDTRACK_EXPORT SyntheticFrame {
  int index = 0;             ///< frame index in the sequence
  double timestamp_s = 0.0;  ///< index / fps, seconds
  HandPose truth;            ///< the ground-truth pose
  /// camera = options.camera; depth = rendered depth + noise (mm, 0 = no hand); skin = the
  /// rendered silhouette with the flipped labels; roi = bounding box of the noise-free
  /// silhouette grown by roi_margin_px and clipped to the image (the whole image when no hand
  /// pixel is visible).
  Observation observation;
  /// width × height × 3 bytes, row-major, B, G, R: a skin-coloured hand (shaded darker with
  /// depth) over a blue-grey checkered background free of skin tones, and whatever the scene
  /// adds (exposure and white balance applied). Noise-free.
  std::vector<std::uint8_t> color_bgr;
  /// width × height, row-major: what the sensor gives for the whole scene, mm, 0 = no reading
  /// (the scene's sensor model and depth_noise_mm applied). Equals observation.depth when the
  /// scene has no object besides the hand and kinect_depth is off.
  std::vector<float> scene_depth;
  /// width × height, row-major: the SceneLabel of the visible surface per pixel, noise-free
  /// (before the sensor model drops readings).
  std::vector<std::uint8_t> scene_labels;
};

/// A synthetic sequence rendered on demand. Holds references to the model and the renderer,
/// which must outlive it; like the renderer, not to be used from two threads at once.
/// Threads: uses the renderer given at construction: one thread at a time, under that renderer's
/// rule; frame() renders, so it is one thread at a time per sequence.
class HANDTRACK_EXPORT SyntheticSequence {
 public:
  /// Validates the options (InvalidArgument). The renderer renders the frames' depth maps
  /// (createRenderer() gives the CPU backend).
  SyntheticSequence(const HandModel& model, Renderer& renderer, SequenceOptions options = {});

  /// Number of frames (options().frames).
  int size() const { return options_.frames; }
  const SequenceOptions& options() const { return options_; }

  /// The ground-truth pose of frame i, clamped into the model's bounds; deterministic and
  /// independent of the seed. Throws InvalidArgument for i outside [0, size()).
  HandPose groundTruth(int i) const;

  /// Renders frame i. Throws InvalidArgument for i outside [0, size()).
  SyntheticFrame frame(int i);
  /// The same into `out`, reusing its buffers: after the first call a loop over the frames
  /// allocates nothing (a fresh 640 × 480 frame costs a few ms in page faults alone).
  void frame(int i, SyntheticFrame& out);

 private:
  void checkIndex(const char* function, int i) const;

  const HandModel& model_;
  Renderer& renderer_;
  SequenceOptions options_;
  std::vector<PrimitiveInstance> primitives_;
  std::vector<std::uint32_t> flip_indices_;
  std::vector<std::uint8_t> background_bgr_;  // the colour image's constant background
  std::vector<float> object_depth_;           // scene: one object's depth, then scratch
  std::vector<float> static_depth_;           // scene: the static objects, rendered once
  std::vector<std::uint8_t> static_labels_;
  std::vector<std::uint8_t> static_bgr_;
  std::vector<float> clean_depth_;  // scene: the noise-free composite
  std::vector<std::uint8_t> drop_;  // scene: readings the sensor model drops
};

}  // namespace handtrack::synth
