#include <handtrack/errors.hpp>
#include <handtrack/synth/sequence.hpp>

#include "core/option_error.hpp"

#include "synth/noise.hpp"
#include "synth/scene_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

namespace handtrack::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Key time of the last frame: the schedule below runs over key times [0, kScheduleEnd].
constexpr double kScheduleEnd = 359.0;
// A noisy depth reading never falls below this (mm), so readings stay where the hand is.
constexpr float kMinNoisyDepth = 1.0F;

using Angles = std::array<double, static_cast<std::size_t>(kNumFingers) * kAnglesPerFinger>;

double& angleOf(Angles& a, Finger f, FingerAngle which) {
  return a[static_cast<std::size_t>(HandPose::index(f, which) - HandPose::kFirstFingerAngle)];
}

// One key of the schedule: the 20 finger angles and the hand's orientation relative to the
// default view (identity = palm toward the camera, fingers up), at key time `time`.
struct KeyPose {
  double time;
  Angles angles;
  Eigen::Quaterniond orientation;
};

// --- The key poses (radians) -------------------------------------------------------------

// HandModel::defaultPose()'s articulation: fingers at their neutral spread, slightly flexed.
Angles openHand() {
  constexpr double kNeutralSpread[kNumFingers] = {0.0, 0.10, 0.0, -0.10, -0.22};
  Angles a{};
  for (int f = 0; f < kNumFingers; ++f) {
    const auto finger = static_cast<Finger>(f);
    angleOf(a, finger, FingerAngle::kBaseFlexion) = 0.1;
    angleOf(a, finger, FingerAngle::kBaseAbduction) = kNeutralSpread[f];
    angleOf(a, finger, FingerAngle::kMiddleFlexion) = 0.1;
    angleOf(a, finger, FingerAngle::kDistalFlexion) = 0.1;
  }
  return a;
}

void setFinger(Angles& a, Finger f, double base, double abduction, double middle, double distal) {
  angleOf(a, f, FingerAngle::kBaseFlexion) = base;
  angleOf(a, f, FingerAngle::kBaseAbduction) = abduction;
  angleOf(a, f, FingerAngle::kMiddleFlexion) = middle;
  angleOf(a, f, FingerAngle::kDistalFlexion) = distal;
}

// Open hand with the fingers spread wide (waving).
Angles spreadHand() {
  Angles a = openHand();
  setFinger(a, Finger::kThumb, 0.1, 0.2, 0.1, 0.1);
  angleOf(a, Finger::kIndex, FingerAngle::kBaseAbduction) = 0.30;
  angleOf(a, Finger::kRing, FingerAngle::kBaseAbduction) = -0.28;
  angleOf(a, Finger::kPinky, FingerAngle::kBaseAbduction) = -0.48;
  return a;
}

// Open hand with one finger fully flexed.
Angles oneFingerFlexed(Finger f) {
  Angles a = openHand();
  if (f == Finger::kThumb) {
    setFinger(a, f, 0.80, 0.25, 0.90, 1.10);
  } else {
    const double spread = angleOf(a, f, FingerAngle::kBaseAbduction);
    setFinger(a, f, 1.35, spread, 1.50, 0.95);
  }
  return a;
}

// Thumb tip against the index tip (tip-sphere centres ≈ 16 mm apart), the other fingers open.
Angles pinch() {
  Angles a = openHand();
  setFinger(a, Finger::kThumb, 0.51, -0.11, -0.06, 0.14);
  setFinger(a, Finger::kIndex, 0.50, 0.10, 0.90, 0.31);
  setFinger(a, Finger::kMiddle, 0.25, 0.0, 0.25, 0.15);
  setFinger(a, Finger::kRing, 0.30, -0.10, 0.30, 0.15);
  setFinger(a, Finger::kPinky, 0.35, -0.22, 0.30, 0.15);
  return a;
}

// A fist: every finger's total flexion well above 1 rad, thumb folded over the fingers.
Angles fist() {
  Angles a = openHand();
  setFinger(a, Finger::kThumb, 0.39, 0.33, 0.63, 0.61);
  setFinger(a, Finger::kIndex, 1.45, 0.08, 1.60, 1.10);
  setFinger(a, Finger::kMiddle, 1.45, 0.0, 1.60, 1.10);
  setFinger(a, Finger::kRing, 1.45, -0.08, 1.60, 1.10);
  setFinger(a, Finger::kPinky, 1.45, -0.16, 1.60, 1.10);
  return a;
}

// The fingers of the fist with the thumb still open (on the way into the fist).
Angles fingersClosedThumbOpen() {
  Angles a = fist();
  setFinger(a, Finger::kThumb, 0.1, 0.35, 0.1, 0.1);
  return a;
}

// A grasp around a cylinder of ≈ 5 cm: fingers half-flexed, thumb opposed.
Angles grasp() {
  Angles a = openHand();
  setFinger(a, Finger::kThumb, 0.35, 0.55, 0.30, 0.30);
  setFinger(a, Finger::kIndex, 0.70, 0.08, 0.90, 0.50);
  setFinger(a, Finger::kMiddle, 0.72, 0.0, 0.92, 0.50);
  setFinger(a, Finger::kRing, 0.75, -0.08, 0.95, 0.50);
  setFinger(a, Finger::kPinky, 0.80, -0.16, 1.00, 0.55);
  return a;
}

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double radians) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(radians, axis));
}

// The schedule in key time (= frame index of the default 360-frame sequence).
const std::vector<KeyPose>& schedule() {
  static const std::vector<KeyPose> keys = [] {
    const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    constexpr double kWave = 0.45;                // rad about the palm normal
    constexpr double kTurn = 70.0 * kPi / 180.0;  // rad about the hand's long axis
    std::vector<KeyPose> k;
    // Open hand.
    k.push_back({0.0, openHand(), id});
    k.push_back({10.0, openHand(), id});
    // Waving, fingers spread: two cycles about the palm normal.
    k.push_back({25.0, spreadHand(), about(z, kWave)});
    k.push_back({40.0, spreadHand(), about(z, -kWave)});
    k.push_back({55.0, spreadHand(), about(z, kWave)});
    k.push_back({70.0, openHand(), id});
    // Palm rotations: palm turned away one way and the other, with a slight wrist tilt.
    k.push_back({85.0, openHand(), about(y, kTurn) * about(x, 0.15)});
    k.push_back({100.0, openHand(), id});
    k.push_back({115.0, openHand(), about(y, -kTurn) * about(x, -0.15)});
    k.push_back({130.0, openHand(), id});
    // Each finger flexing in turn: the thumb alone, then the others as a wave (while one
    // finger extends the next one flexes).
    k.push_back({142.0, oneFingerFlexed(Finger::kThumb), id});
    k.push_back({154.0, openHand(), id});
    for (int f = 1; f < kNumFingers; ++f) {
      k.push_back({154.0 + 16.0 * f, oneFingerFlexed(static_cast<Finger>(f)), id});
    }
    k.push_back({234.0, openHand(), id});
    // Pinch, held, released.
    k.push_back({248.0, pinch(), about(x, 0.2)});
    k.push_back({254.0, pinch(), about(x, 0.2)});
    k.push_back({264.0, openHand(), id});
    // Fist: the fingers close first, then the thumb folds over them; held; the thumb opens.
    k.push_back({280.0, fingersClosedThumbOpen(), id});
    k.push_back({290.0, fist(), id});
    k.push_back({298.0, fist(), about(y, 0.2)});
    k.push_back({306.0, fingersClosedThumbOpen(), about(y, 0.3)});
    // Grasp, then held while the wrist turns.
    k.push_back({320.0, grasp(), about(y, 0.5) * about(x, 0.2)});
    k.push_back({340.0, grasp(), about(y, -0.3) * about(z, 0.2)});
    k.push_back({359.0, grasp(), about(x, 0.15)});
    return k;
  }();
  return keys;
}

// Cosine ease: 0 → 0, 1 → 1, zero slope at both ends.
double ease(double u) { return 0.5 - 0.5 * std::cos(kPi * u); }

// --- Noise -------------------------------------------------------------------------------

using detail::NoiseGenerator;

constexpr std::uint64_t kDepthStream = 1;
constexpr std::uint64_t kSkinStream = 2;
constexpr std::uint64_t kSceneDepthStream = 3;

// --- Helpers -----------------------------------------------------------------------------

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

[[noreturn]] void fail(const std::string& field, double value, const char* need) {
  handtrack::detail::failOption("SequenceOptions", field, need, value);
}

}  // namespace

// --- SequenceOptions -----------------------------------------------------------------------

CameraIntrinsics SequenceOptions::kinectCamera() { return CameraIntrinsics::kinectV1(); }

std::vector<std::pair<double, double>> SequenceOptions::paperViewpoints() {
  std::vector<std::pair<double, double>> v;
  v.reserve(8);
  for (int k = 0; k < 8; ++k) v.emplace_back(k * kPi / 4.0, kPi / 6.0);
  return v;
}

void SequenceOptions::validate() const {
  if (frames < 1) fail("frames", frames, ">= 1");
  if (!std::isfinite(fps) || fps <= 0.0) fail("fps", fps, "finite and > 0");
  if (!std::isfinite(distance_mm) || distance_mm < 200.0) {
    fail("distance_mm", distance_mm,
         "finite and >= 200 (the hand and its few centimetres of motion must stay in front of "
         "the camera)");
  }
  if (!std::isfinite(viewpoint_azimuth_rad)) {
    fail("viewpoint_azimuth_rad", viewpoint_azimuth_rad, "finite");
  }
  if (!std::isfinite(viewpoint_elevation_rad)) {
    fail("viewpoint_elevation_rad", viewpoint_elevation_rad, "finite");
  }
  if (!std::isfinite(depth_noise_mm) || depth_noise_mm < 0.0) {
    fail("depth_noise_mm", depth_noise_mm, "finite and >= 0");
  }
  if (!std::isfinite(skin_flip_fraction) || skin_flip_fraction < 0.0 || skin_flip_fraction > 1.0) {
    fail("skin_flip_fraction", skin_flip_fraction, "in [0, 1]");
  }
  if (roi_margin_px < 0) fail("roi_margin_px", roi_margin_px, ">= 0");
  try {
    scene.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("SequenceOptions::scene: ") + e.what());
  }
  try {
    camera.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("SequenceOptions::camera: ") + e.what());
  }
}

// --- SyntheticSequence ---------------------------------------------------------------------

SyntheticSequence::SyntheticSequence(const HandModel& model, Renderer& renderer,
                                     SequenceOptions options)
    : model_(model), renderer_(renderer), options_(options) {
  options_.validate();
  // The colour image's background: a blue-grey vertical gradient with a 32-pixel checker
  // pattern, (B, G, R) = (g + 45, g + 5, g − 15) for a grey level g in [58, 192], i.e.
  // Cr ≈ 115 and Cb ≈ 151 in YCrCb, far from any skin tone.
  const auto width = static_cast<std::size_t>(options_.camera.width);
  const auto height = static_cast<std::size_t>(options_.camera.height);
  background_bgr_.resize(3 * width * height);
  const double row_scale = height > 1 ? 110.0 / static_cast<double>(height - 1) : 0.0;
  for (std::size_t y = 0; y < height; ++y) {
    for (std::size_t x = 0; x < width; ++x) {
      const bool check = ((x / 32) + (y / 32)) % 2 == 0;
      const double g = 70.0 + row_scale * static_cast<double>(y) + (check ? 12.0 : -12.0);
      std::uint8_t* bgr = &background_bgr_[3 * (y * width + x)];
      bgr[0] = toByte(g + 45.0);
      bgr[1] = toByte(g + 5.0);
      bgr[2] = toByte(g - 15.0);
    }
  }
  // The scene's static objects (head, torso, distractor, planes), rendered once.
  const SceneOptions& scene = options_.scene;
  if (scene.body || scene.skin_distractor || scene.background) {
    static_bgr_ = background_bgr_;
    detail::renderStaticScene(scene, options_.camera, options_.distance_mm, renderer_,
                              object_depth_, static_depth_, static_labels_, static_bgr_);
  }
}

void SyntheticSequence::checkIndex(const char* function, int i) const {
  if (i < 0 || i >= options_.frames) {
    std::ostringstream msg;
    msg << "SyntheticSequence::" << function << ": frame index i must be in [0, " << options_.frames
        << "), got " << i;
    throw InvalidArgument(msg.str());
  }
}

HandPose SyntheticSequence::groundTruth(int i) const {
  checkIndex("groundTruth", i);
  const double s = options_.frames == 1 ? 0.0
                                        : static_cast<double>(i) * kScheduleEnd /
                                              static_cast<double>(options_.frames - 1);

  // The key segment holding s, eased.
  const std::vector<KeyPose>& keys = schedule();
  std::size_t seg = 0;
  while (seg + 2 < keys.size() && s >= keys[seg + 1].time) ++seg;
  const KeyPose& a = keys[seg];
  const KeyPose& b = keys[seg + 1];
  const double w = ease(std::clamp((s - a.time) / (b.time - a.time), 0.0, 1.0));

  HandPose pose;
  for (std::size_t k = 0; k < a.angles.size(); ++k) {
    pose[HandPose::kFirstFingerAngle + static_cast<int>(k)] =
        a.angles[k] + w * (b.angles[k] - a.angles[k]);
  }
  const Eigen::Quaterniond local = a.orientation.slerp(w, b.orientation).normalized();

  // Rotations turn the hand about its wrist; the palm centre follows. Global translation:
  // a slow Lissajous figure about the mean position.
  // The wrist in the hand frame (a left hand mirrors x, see hand_description.hpp).
  const HandDescription& hand = model_.description();
  const double mirror = hand.handedness == Handedness::kLeft ? -1.0 : 1.0;
  const Eigen::Vector3d wrist =
      hand.scale *
      Eigen::Vector3d(mirror * hand.palm.wrist[0], hand.palm.wrist[1], hand.palm.wrist[2]);
  const double phase = 2.0 * kPi * s / kScheduleEnd;
  const Eigen::Vector3d drift(30.0 * std::sin(phase), 20.0 * std::sin(2.0 * phase),
                              25.0 * std::sin(3.0 * phase));
  const Eigen::Vector3d centre(0.0, 0.0, options_.distance_mm);
  const Eigen::Vector3d palm = centre + drift + wrist - (local * wrist);

  // The viewpoint: the rigid motion about the mean position equivalent to moving the camera.
  const Eigen::Quaterniond view =
      about(Eigen::Vector3d::UnitX(), options_.viewpoint_elevation_rad) *
      about(Eigen::Vector3d::UnitY(), options_.viewpoint_azimuth_rad);
  pose.setPosition(centre + view * (palm - centre));
  pose.setOrientation((view * local).normalized());
  return model_.clamp(pose);
}

SyntheticFrame SyntheticSequence::frame(int i) {
  SyntheticFrame out;
  frame(i, out);
  return out;
}

void SyntheticSequence::frame(int i, SyntheticFrame& out) {
  checkIndex("frame", i);
  const CameraIntrinsics& cam = options_.camera;
  const auto width = static_cast<std::size_t>(cam.width);
  const std::size_t n = width * static_cast<std::size_t>(cam.height);

  out.index = i;
  out.timestamp_s = static_cast<double>(i) / options_.fps;
  out.truth = groundTruth(i);

  Observation& obs = out.observation;
  obs.camera = cam;
  obs.depth.assign(n, 0.0F);
  obs.skin.resize(n);
  primitives_.resize(HandModel::kNumPrimitives);
  model_.computePrimitives(&out.truth, 1, primitives_.data());
  renderer_.renderDepth(cam, primitives_.data(), primitives_.size(), obs.depth.data());

  // Everything noise-free first: silhouette, its bounding box, the nearest depth, the colour.
  int x0 = cam.width, y0 = cam.height, x1 = -1, y1 = -1;
  float nearest = std::numeric_limits<float>::infinity();
  for (int y = 0; y < cam.height; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * width;
    for (int x = 0; x < cam.width; ++x) {
      const std::size_t p = row + static_cast<std::size_t>(x);
      const float z = obs.depth[p];
      obs.skin[p] = z > 0.0F ? 1 : 0;
      if (z <= 0.0F) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
      nearest = std::min(nearest, z);
    }
  }
  if (x1 < 0) {
    obs.roi = {0, 0, cam.width, cam.height};
  } else {
    const int m = options_.roi_margin_px;
    const int left = std::max(0, x0 - m);
    const int top = std::max(0, y0 - m);
    const int right = std::min(cam.width, x1 + 1 + m);
    const int bottom = std::min(cam.height, y1 + 1 + m);
    obs.roi = {left, top, right - left, bottom - top};
  }

  // Colour: the skin-coloured hand (Cr ≈ 145–157, Cb ≈ 102–111 in YCrCb) darkening by up to
  // 35 % over the first 80 mm behind its nearest point, over the background.
  out.color_bgr.assign(background_bgr_.begin(), background_bgr_.end());
  for (std::size_t p = 0; p < n; ++p) {
    const float z = obs.depth[p];
    if (z <= 0.0F) continue;
    const double k = 1.0 - 0.35 * std::min(static_cast<double>(z - nearest) / 80.0, 1.0);
    std::uint8_t* bgr = &out.color_bgr[3 * p];
    bgr[0] = toByte(138.0 * k);
    bgr[1] = toByte(172.0 * k);
    bgr[2] = toByte(224.0 * k);
  }

  // The scene around the hand (synth/scene.hpp): the noise-free composite of every object,
  // its labels and colours; `observation` stays the hand-only one.
  const SceneOptions& scene = options_.scene;
  out.scene_labels.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    out.scene_labels[p] =
        static_cast<std::uint8_t>(obs.depth[p] > 0.0F ? SceneLabel::kHand : SceneLabel::kNone);
  }
  const bool own_scene_depth = scene.hasGeometry() || scene.kinect_depth;
  if (own_scene_depth) clean_depth_.assign(obs.depth.begin(), obs.depth.end());
  if (scene.hasGeometry()) {
    detail::composeScene(scene, cam, model_, out.truth, renderer_, static_depth_, static_labels_,
                         static_bgr_, object_depth_, clean_depth_, out.scene_labels, out.color_bgr);
  }
  detail::applyColourGains(scene, out.color_bgr);

  // Noise model 1: Gaussian depth noise on every reading.
  if (options_.depth_noise_mm > 0.0) {
    NoiseGenerator rng(options_.seed, i, kDepthStream);
    for (float& v : obs.depth) {
      if (v <= 0.0F) continue;
      const double noisy = static_cast<double>(v) + options_.depth_noise_mm * rng.normal();
      v = std::max(kMinNoisyDepth, static_cast<float>(noisy));
    }
  }

  // Noise model 2: an exact fraction of all pixels, drawn without replacement (a partial
  // Fisher–Yates shuffle), get their skin label flipped.
  const auto flips =
      static_cast<std::size_t>(std::llround(options_.skin_flip_fraction * static_cast<double>(n)));
  if (flips > 0) {
    NoiseGenerator rng(options_.seed, i, kSkinStream);
    flip_indices_.resize(n);
    std::iota(flip_indices_.begin(), flip_indices_.end(), 0U);
    for (std::size_t j = 0; j < flips; ++j) {
      const std::size_t pick = j + rng.below(static_cast<std::uint32_t>(n - j));
      std::swap(flip_indices_[j], flip_indices_[pick]);
      std::uint8_t& label = obs.skin[flip_indices_[j]];
      label = static_cast<std::uint8_t>(1 - label);
    }
  }

  // The sensor's depth of the whole scene: the hand-only depth as it is (noise included), or
  // the composite through the sensor model with the paper's depth noise on top.
  if (!own_scene_depth) {
    out.scene_depth.assign(obs.depth.begin(), obs.depth.end());
    return;
  }
  if (scene.kinect_depth) {
    detail::kinectDepth(cam, options_.seed, i, clean_depth_, drop_, out.scene_depth);
  } else {
    out.scene_depth.assign(clean_depth_.begin(), clean_depth_.end());
  }
  if (options_.depth_noise_mm > 0.0) {
    NoiseGenerator rng(options_.seed, i, kSceneDepthStream);
    for (float& v : out.scene_depth) {
      if (v <= 0.0F) continue;
      const double noisy = static_cast<double>(v) + options_.depth_noise_mm * rng.normal();
      v = std::max(kMinNoisyDepth, static_cast<float>(noisy));
    }
  }
}

}  // namespace handtrack::synth
