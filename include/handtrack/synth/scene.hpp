// Realistic synthetic scenes around the synthetic hand (issue 13, docs/scenes.md): what a
// real room adds to a frame, each element switched on by a field of SceneOptions, all of it
// seeded from (SequenceOptions::seed, frame index) so that SyntheticSequence::frame(i) stays
// deterministic in any order.
//
// Frames (all mm, camera frame: x right, y down, z forward). Let D = SequenceOptions::
// distance_mm, the hand's mean palm depth, and c = (0, 0, D). The scene is static in the camera
// frame (the viewpoint options move the hand only):
//  - forearm: a solid truncated elliptic cone, rigid with the palm: its axis runs from 10 mm
//    inside the hand at the wrist keypoint backward along −(wrist → middle-finger MCP) for
//    260 mm (250 mm behind the wrist); cross-section 60 × 43 mm at the wrist widening to
//    70 × 50 mm, its width along the palm's width; those are the default hand's, another hand's
//    forearm is scaled (every dimension) by its palm breadth over the default's (82 mm). Bare:
//    skin-coloured; sleeve: dark blue cloth.
//  - body (the person the hand belongs to, beside and behind the raised hand): a head
//    (ellipsoid, semi-axes 75 × 100 × 90 mm, skin with dark hair on top) and a torso (vertical
//    elliptic cylinder, half width 180 mm, half depth 110 mm, 650 mm tall, dark T-shirt with a
//    bright skin-toned print: stripes of a light peach tone and white, 160 × 120 mm on the
//    chest). The torso front lies body_distance_mm behind D and the face 40 mm in front of the
//    torso front; both sit to the image's right of the hand (x > 0): the face's left edge
//    falls 20 mm (scaled to the hand's depth) right of the hand's mean palm centre, so the
//    hand's right part covers the face in some frames and not in others (the hand drifts
//    ±30 mm), and a skin blob then spans two depth surfaces. The torso's top (shoulders) is
//    level with the chin, its centre line below the head.
//  - skin distractor: a skin-coloured ellipsoid (semi-axes 45 × 35 × 30 mm, "a ball or a
//    second hand's size"), 80 mm behind D, to the image's left of the hand, its right edge at
//    least 170 mm (scaled to the hand's depth) left of the hand's mean palm centre: it never
//    overlaps the hand (or the forearm) in the image.
//  - background: a wall plane z = D + body_distance_mm + 600 and a table plane y = 0.45 D +
//    100 below (seen where nearer than the wall), both textured (grey-green bricks; a dark
//    blue-grey table with stripes), no skin tones. Without it, pixels that show nothing have
//    no depth reading and today's blue-grey checker background.
// Compositing: the nearest surface wins per pixel (the hand by the Renderer as today; forearm,
// head, torso, distractor as PrimitiveInstances through Renderer::renderDepth; planes
// analytic). Colours are shaded darker with depth over each object's first 80 mm (as the hand
// is today), then exposure and white balance multiply every channel of every pixel, rounded
// and clipped to [0, 255].
//
// Sensor model of scene_depth (applied to the noise-free composite, in this order):
//  1. kinect_depth (Kinect v1 after Khoshelham & Elberink 2012, Sensors 12(2)): the IR
//     projector sits kProjectorBaselineMm to the camera's right (+x): a pixel whose projector
//     ray is blocked by a nearer surface of the same image row has no reading (the shadow falls
//     on the left of a nearer object, f·b·(1/z_near − 1/z_far) pixels wide); a pixel with a
//     4-neighbour more than max(kEdgeJumpMm, 2 % of its depth) nearer or farther, or without a
//     surface, loses its reading with probability kEdgeDropProbability; the disparity
//     d = f·b/z (f = camera fx, b = 75 mm) gets Gaussian noise of σ_d = kDisparitySigma·f·b
//     (so σ_z ≈ 1.6e-6·z² mm) and is rounded to 1/8 pixel, z = f·b/d (so depth steps of
//     ≈ z²/(8·f·b), 2.9 mm at 1 m); kHolesPerFrame random discs of radius 2–6 pixels have no
//     reading.
//  2. depth_noise_mm (the paper's model) on every remaining reading, clamped to >= 1 mm.
// With no geometric element and kinect_depth off, scene_depth is observation.depth exactly.
#pragma once

#include <array>
#include <cstdint>

#include <handtrack/export.hpp>

namespace handtrack::synth {

/// What continues the hand at the wrist.
enum class Forearm {
  kNone,    ///< the hand ends at the wrist (the paper's sequences)
  kBare,    ///< a bare, skin-coloured forearm
  kSleeve,  ///< a forearm in a dark cloth sleeve
};

/// "none", "bare", "sleeve".
HANDTRACK_EXPORT const char* toString(Forearm forearm);

/// What a pixel of SyntheticFrame::scene_labels shows (the visible, nearest surface).
enum class SceneLabel : std::uint8_t {
  kNone = 0,  ///< nothing (no background plane): no reading
  kHand,
  kForearm,
  kHead,   ///< face, hair
  kTorso,  ///< the T-shirt outside the print
  kPrint,  ///< the T-shirt's bright print
  kDistractor,
  kWall,
  kTable,
};

/// "none", "hand", "forearm", "head", "torso", "print", "distractor", "wall", "table".
HANDTRACK_EXPORT const char* toString(SceneLabel label);

struct HANDTRACK_EXPORT SceneOptions {
  /// A forearm from the wrist backward, rigid with the palm (see the header).
  Forearm forearm = Forearm::kNone;
  /// Head (skin) + torso (dark T-shirt with a bright print) beside and behind the hand.
  bool body = false;
  /// Depth of the torso front behind the hand's mean depth, mm, in [150, 400].
  double body_distance_mm = 250;
  /// A skin-coloured object, hand-sized or smaller, beside the hand (never overlapping it in
  /// the image) and behind it.
  bool skin_distractor = false;
  /// A textured wall behind everything and a table plane below, no skin tones.
  bool background = false;
  /// Colour gain in (0, 10]: > 1 over-exposes (clipped at 255: the hand is near white at 2),
  /// < 1 under-exposes.
  double exposure = 1.0;
  /// Per-channel gains B, G, R, each in (0, 10].
  std::array<double, 3> white_balance{1.0, 1.0, 1.0};
  /// Kinect-v1-like depth (shadow, edge dropouts, disparity noise and quantisation, holes).
  bool kinect_depth = false;

  /// The Kinect model's constants (see the header).
  static constexpr double kProjectorBaselineMm = 75.0;
  static constexpr double kDisparitySubpixels = 8.0;  ///< disparity quantised to 1/8 pixel
  static constexpr double kDisparitySigma = 1.6e-6;   ///< σ_z / z², 1/mm
  static constexpr double kEdgeJumpMm = 20.0;
  static constexpr double kEdgeDropProbability = 0.5;
  static constexpr int kHolesPerFrame = 6;

  /// Whether any object besides the hand is in the scene (forearm, body, distractor, planes).
  bool hasGeometry() const {
    return forearm != Forearm::kNone || body || skin_distractor || background;
  }
  /// Whether exposure or white balance change the colour image.
  bool changesColour() const {
    return exposure != 1.0 || white_balance[0] != 1.0 || white_balance[1] != 1.0 ||
           white_balance[2] != 1.0;
  }
  /// Whether anything is on (false: the frames are today's hand-only ones).
  bool any() const { return hasGeometry() || changesColour() || kinect_depth; }

  /// Throws InvalidArgument naming the field (SceneOptions::<field>) and its value.
  void validate() const;
  /// Every element on: bare forearm, body, distractor, background, exposure 1.8, white balance
  /// (B, G, R) = (0.8, 1.0, 1.15) (a warm cast), kinect_depth.
  static SceneOptions all();
};

}  // namespace handtrack::synth
