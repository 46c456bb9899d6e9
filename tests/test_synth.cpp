// Tests of the synthetic sequence generator (synth/sequence.hpp): ground truth that matches
// the rendered images, the stated noise levels, determinism, viewpoints, the motion's
// smoothness and coverage, the colour image and option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "support/test_support.hpp"

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/synth/sequence.hpp>

namespace handtrack {
namespace {

using synth::SequenceOptions;
using synth::SyntheticFrame;
using synth::SyntheticSequence;

constexpr double kPi = 3.14159265358979323846;

// Total flexion (base + middle + distal) of a finger, radians.
double totalFlexion(const HandPose& p, Finger f) {
  return p.angle(f, FingerAngle::kBaseFlexion) + p.angle(f, FingerAngle::kMiddleFlexion) +
         p.angle(f, FingerAngle::kDistalFlexion);
}

// Row-major index of pixel (u, v) in an image `width` pixels wide.
std::size_t pixel(int u, int v, int width) {
  return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
         static_cast<std::size_t>(u);
}

// True if (u, v) rounds to a skin pixel or lies within `radius` pixels of one.
bool nearSkin(const Observation& obs, const Eigen::Vector2d& uv, int radius) {
  const int cu = static_cast<int>(std::lround(uv.x()));
  const int cv = static_cast<int>(std::lround(uv.y()));
  for (int dv = -radius; dv <= radius; ++dv) {
    for (int du = -radius; du <= radius; ++du) {
      if (du * du + dv * dv > radius * radius) continue;
      const int u = cu + du, v = cv + dv;
      if (u < 0 || v < 0 || u >= obs.camera.width || v >= obs.camera.height) continue;
      if (obs.skin[pixel(u, v, obs.camera.width)] != 0) return true;
    }
  }
  return false;
}

TEST(SynthOptions, DefaultsAndValidation) {
  const SequenceOptions d;
  EXPECT_NO_THROW(d.validate());
  EXPECT_EQ(d.frames, 360);
  EXPECT_EQ(d.fps, 30.0);
  EXPECT_EQ(d.distance_mm, 500.0);
  EXPECT_EQ(d.camera.fx, 575.8);
  EXPECT_EQ(d.camera.cy, 239.5);
  EXPECT_EQ(d.camera.width, 640);
  EXPECT_EQ(d.camera.height, 480);

  const auto expectThrow = [](SequenceOptions o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << "no exception for " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SequenceOptions o;
  o.frames = 0;
  expectThrow(o, "frames");
  o = {};
  o.fps = 0.0;
  expectThrow(o, "fps");
  for (double bad : {0.0, -500.0, 150.0, std::numeric_limits<double>::quiet_NaN()}) {
    o = {};
    o.distance_mm = bad;
    expectThrow(o, "distance_mm");
  }
  o = {};
  o.depth_noise_mm = -1.0;
  expectThrow(o, "depth_noise_mm");
  for (double bad : {-0.01, 1.01, std::numeric_limits<double>::infinity()}) {
    o = {};
    o.skin_flip_fraction = bad;
    expectThrow(o, "skin_flip_fraction");
  }
  o = {};
  o.roi_margin_px = -1;
  expectThrow(o, "roi_margin_px");
  o = {};
  o.viewpoint_elevation_rad = std::numeric_limits<double>::infinity();
  expectThrow(o, "viewpoint_elevation_rad");
  o = {};
  o.camera.width = 0;
  expectThrow(o, "camera");

  // The constructor validates too.
  const HandModel model;
  auto renderer = test::cpuRenderer();
  o = {};
  o.frames = 0;
  EXPECT_THROW(SyntheticSequence(model, *renderer, o), InvalidArgument);
  o = {};
  o.skin_flip_fraction = 1.0;  // the bounds themselves are fine
  EXPECT_NO_THROW(SyntheticSequence(model, *renderer, o));
}

TEST(SynthOptions, PaperViewpoints) {
  const auto v = SequenceOptions::paperViewpoints();
  ASSERT_EQ(v.size(), 8U);
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_NEAR(v[k].first, static_cast<double>(k) * kPi / 4.0, 1e-12);
    EXPECT_GT(v[k].second, 0.0);
    EXPECT_LT(v[k].second, kPi / 2.0);
  }
}

TEST(SynthSequence, FrameFieldsAndIndexChecks) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SyntheticSequence seq(model, *renderer);
  EXPECT_EQ(seq.size(), 360);
  const SyntheticFrame f = seq.frame(45);
  EXPECT_EQ(f.index, 45);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 1.5);
  EXPECT_EQ(f.truth, seq.groundTruth(45));
  EXPECT_EQ(f.observation.camera, seq.options().camera);
  EXPECT_NO_THROW(f.observation.validate());
  EXPECT_EQ(f.color_bgr.size(), 640U * 480U * 3U);

  // The ROI is the silhouette's bounding box grown by the margin, inside the image.
  int x0 = 640, y0 = 480, x1 = -1, y1 = -1;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      if (f.observation.skin[pixel(x, y, 640)] == 0) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  const RegionOfInterest& roi = f.observation.roi;
  const int m = seq.options().roi_margin_px;
  EXPECT_EQ(roi.x, std::max(0, x0 - m));
  EXPECT_EQ(roi.y, std::max(0, y0 - m));
  EXPECT_EQ(roi.x + roi.width, std::min(640, x1 + 1 + m));
  EXPECT_EQ(roi.y + roi.height, std::min(480, y1 + 1 + m));

  EXPECT_THROW(seq.frame(-1), InvalidArgument);
  EXPECT_THROW(seq.frame(360), InvalidArgument);
  EXPECT_THROW(seq.groundTruth(360), InvalidArgument);
  try {
    seq.groundTruth(-3);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("-3"), std::string::npos) << e.what();
  }
}

TEST(SynthSequence, GroundTruthDeterministicInBoundsAndSeedFree) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions other;
  other.seed = 77;
  other.depth_noise_mm = 3.0;
  other.skin_flip_fraction = 0.1;
  const SyntheticSequence a(model, *renderer);
  const SyntheticSequence b(model, *renderer, other);
  for (int i = 0; i < a.size(); ++i) {
    const HandPose p = a.groundTruth(i);
    std::string why;
    EXPECT_TRUE(model.contains(p, &why)) << "frame " << i << ": " << why;
    EXPECT_EQ(p, a.groundTruth(i));
    EXPECT_EQ(p, b.groundTruth(i));
  }
  EXPECT_EQ(a.groundTruth(0), model.defaultPose());
}

// Without noise, ground-truth keypoints project onto the rendered hand, and the surface seen
// at the projected palm centre belongs to the hand: between the hand's nearest point and the
// palm centre, and in most frames the palm itself (a finger curled in front of the palm or the
// turned thumb may hide it).
TEST(SynthSequence, GroundTruthMatchesRenderedImages) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SyntheticSequence seq(model, *renderer);
  const HandDescription& hand = model.description();
  const double max_radius = hand.fingers[0].radii[0] * hand.scale;  // the thumb's metacarpal
  // The palm seen at its centre: its front surface, at most half its width in front when it
  // is turned by 70° (the measured worst case is 30 mm), and never behind the centre.
  const double palm_gap = hand.palm.half_width * hand.scale;
  int frames = 0, palm_seen = 0, min_hits = 21;
  SyntheticFrame f;  // reused: no allocation after the first frame
  for (int i = 0; i < seq.size(); i += 6) {
    seq.frame(i, f);
    const Observation& obs = f.observation;
    int hits = 0;
    const auto keypoints = model.keypoints(f.truth);
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& k : keypoints) {
      if (nearSkin(obs, obs.camera.project(k.cast<double>()), 2)) ++hits;
      nearest = std::min(nearest, static_cast<double>(k.z()));
    }
    min_hits = std::min(min_hits, hits);
    EXPECT_GE(hits, 20) << "frame " << i << ": only " << hits << " of 21 keypoints on the hand";

    const Eigen::Vector3d centre = f.truth.position();
    const Eigen::Vector2d uv = obs.camera.project(centre);
    const auto u = static_cast<int>(std::lround(uv.x()));
    const auto v = static_cast<int>(std::lround(uv.y()));
    const auto d = static_cast<double>(obs.depth[pixel(u, v, obs.camera.width)]);
    EXPECT_LE(d, centre.z() + 0.5) << "frame " << i;
    EXPECT_GE(d, nearest - max_radius - 0.5) << "frame " << i;
    if (d >= centre.z() - palm_gap) ++palm_seen;
    ++frames;
  }
  EXPECT_EQ(frames, 60);
  EXPECT_GE(palm_seen, 48);  // measured: 52 of 60
  EXPECT_EQ(min_hits, 21);   // measured: every keypoint of every frame lands on the hand
}

// Seen from the paper's viewpoints (the back of the hand included), keypoints still project
// onto the rendered hand.
TEST(SynthSequence, KeypointsProjectOntoTheHandFromEveryViewpoint) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SyntheticFrame f;
  for (const auto& [azimuth, elevation] : SequenceOptions::paperViewpoints()) {
    SequenceOptions o;
    o.viewpoint_azimuth_rad = azimuth;
    o.viewpoint_elevation_rad = elevation;
    SyntheticSequence seq(model, *renderer, o);
    int hits = 0, total = 0;
    for (int i = 0; i < seq.size(); i += 40) {
      seq.frame(i, f);
      for (const auto& k : model.keypoints(f.truth)) {
        if (nearSkin(f.observation, f.observation.camera.project(k.cast<double>()), 2)) ++hits;
        ++total;
      }
    }
    EXPECT_GE(hits, (95 * total + 99) / 100)
        << "azimuth " << azimuth << ": " << hits << " of " << total;
  }
}

// A left hand follows the same schedule; rotations still pivot at its wrist.
TEST(SynthSequence, LeftHand) {
  const HandModel left(HandDescription::defaultLeft());
  auto renderer = test::cpuRenderer();
  SyntheticSequence seq(left, *renderer);
  SyntheticFrame f;
  for (int i : {0, 25, 85, 290, 340}) {
    seq.frame(i, f);
    int hits = 0;
    for (const auto& k : left.keypoints(f.truth)) {
      if (nearSkin(f.observation, f.observation.camera.project(k.cast<double>()), 2)) ++hits;
    }
    EXPECT_EQ(hits, 21) << "frame " << i;
  }
  // Waving pivots at the wrist: the wrist keypoint only follows the slow global drift.
  const auto k0 = left.keypoints(seq.groundTruth(31));  // mid-swing between 25 and 40
  const auto k1 = left.keypoints(seq.groundTruth(33));
  EXPECT_LT((k1[0] - k0[0]).norm(), 3.0F);
  EXPECT_GT((k1[12] - k0[12]).norm(), 15.0F);  // the middle fingertip swings
}

TEST(SynthNoise, DepthNoiseHasTheStatedSigma) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions clean_options;
  SequenceOptions noisy_options;
  noisy_options.depth_noise_mm = 6.0;
  SyntheticSequence clean(model, *renderer, clean_options);
  SyntheticSequence noisy(model, *renderer, noisy_options);
  for (int i : {0, 186, 290}) {
    const SyntheticFrame c = clean.frame(i);
    const SyntheticFrame n = noisy.frame(i);
    double sum = 0.0, sum2 = 0.0;
    std::size_t count = 0;
    for (std::size_t p = 0; p < c.observation.depth.size(); ++p) {
      const float cd = c.observation.depth[p];
      const float nd = n.observation.depth[p];
      if (cd <= 0.0F) {
        EXPECT_EQ(nd, 0.0F);  // no reading stays no reading
        continue;
      }
      EXPECT_GT(nd, 0.0F);
      const auto diff = static_cast<double>(nd - cd);
      sum += diff;
      sum2 += diff * diff;
      ++count;
    }
    ASSERT_GT(count, 5000U) << "frame " << i;
    const double mean = sum / static_cast<double>(count);
    const double sigma = std::sqrt(sum2 / static_cast<double>(count) - mean * mean);
    EXPECT_NEAR(sigma, 6.0, 0.6) << "frame " << i;
    EXPECT_NEAR(mean, 0.0, 0.3) << "frame " << i;
    // Only the depth changes.
    EXPECT_EQ(n.observation.skin, c.observation.skin);
    EXPECT_EQ(n.observation.roi, c.observation.roi);
    EXPECT_EQ(n.color_bgr, c.color_bgr);
  }
}

TEST(SynthNoise, SkinFlipsTheStatedFraction) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SyntheticSequence clean(model, *renderer);
  const SyntheticFrame c = clean.frame(100);
  for (double fraction : {0.02, 0.25, 1.0}) {
    SequenceOptions o;
    o.skin_flip_fraction = fraction;
    SyntheticSequence noisy(model, *renderer, o);
    const SyntheticFrame n = noisy.frame(100);
    std::size_t flipped = 0;
    for (std::size_t p = 0; p < c.observation.skin.size(); ++p) {
      ASSERT_LE(n.observation.skin[p], 1);
      if (n.observation.skin[p] != c.observation.skin[p]) ++flipped;
    }
    const double measured =
        static_cast<double>(flipped) / static_cast<double>(c.observation.skin.size());
    EXPECT_NEAR(measured, fraction, 0.005);
    EXPECT_EQ(n.observation.depth, c.observation.depth);
    EXPECT_EQ(n.observation.roi, c.observation.roi);  // the ROI comes from the clean silhouette
  }
}

TEST(SynthNoise, SameSeedSameFramesInAnyOrder) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions o;
  o.depth_noise_mm = 4.0;
  o.skin_flip_fraction = 0.05;
  o.seed = 12345;
  SyntheticSequence a(model, *renderer, o);
  SyntheticSequence b(model, *renderer, o);
  const SyntheticFrame a5 = a.frame(5);
  const SyntheticFrame a9 = a.frame(9);
  const SyntheticFrame b9 = b.frame(9);
  const SyntheticFrame b5 = b.frame(5);
  const SyntheticFrame a5again = a.frame(5);
  for (const SyntheticFrame* x : {&b5, &a5again}) {
    EXPECT_EQ(x->observation.depth, a5.observation.depth);
    EXPECT_EQ(x->observation.skin, a5.observation.skin);
    EXPECT_EQ(x->color_bgr, a5.color_bgr);
    EXPECT_EQ(x->truth, a5.truth);
  }
  EXPECT_EQ(b9.observation.depth, a9.observation.depth);
  EXPECT_EQ(b9.observation.skin, a9.observation.skin);
  // Frames get different noise from each other...
  EXPECT_NE(a5.observation.skin, a9.observation.skin);

  // ...and another seed gives other noise over the same truth.
  o.seed = 12346;
  SyntheticSequence c(model, *renderer, o);
  const SyntheticFrame c5 = c.frame(5);
  EXPECT_EQ(c5.truth, a5.truth);
  EXPECT_EQ(c5.color_bgr, a5.color_bgr);
  EXPECT_EQ(c5.observation.roi, a5.observation.roi);
  EXPECT_NE(c5.observation.depth, a5.observation.depth);
  EXPECT_NE(c5.observation.skin, a5.observation.skin);
}

// A viewpoint is a rigid motion of the whole trajectory about its mean position, equivalent to
// a camera at c + D·(sin a cos e, −sin e, −cos a cos e) looking at c = (0, 0, D).
TEST(SynthViewpoint, MovesTheCameraNotTheArticulation) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SyntheticSequence front(model, *renderer);
  const double distance = front.options().distance_mm;
  const Eigen::Vector3d c(0.0, 0.0, distance);
  const auto viewpoints = SequenceOptions::paperViewpoints();
  for (std::size_t k = 0; k < viewpoints.size(); ++k) {
    const double a = viewpoints[k].first, e = viewpoints[k].second;
    SequenceOptions o;
    o.viewpoint_azimuth_rad = a;
    o.viewpoint_elevation_rad = e;
    SyntheticSequence moved(model, *renderer, o);
    // The camera of this viewpoint in the default camera frame: its position and its axes.
    const Eigen::Vector3d eye =
        c + distance * Eigen::Vector3d(std::sin(a) * std::cos(e), -std::sin(e),
                                       -std::cos(a) * std::cos(e));
    const Eigen::Vector3d forward = (c - eye).normalized();
    const Eigen::Vector3d right = Eigen::Vector3d(0.0, 1.0, 0.0).cross(forward).normalized();
    const Eigen::Vector3d down = forward.cross(right);
    for (int i : {0, 90, 186, 290, 340}) {
      const HandPose p0 = front.groundTruth(i);
      const HandPose p1 = moved.groundTruth(i);
      for (int j = HandPose::kFirstFingerAngle; j < HandPose::kNumParameters; ++j) {
        EXPECT_EQ(p1[j], p0[j]) << "viewpoint " << k << ", frame " << i << ", parameter " << j;
      }
      const auto k0 = model.keypoints(p0);
      const auto k1 = model.keypoints(p1);
      for (int j = 0; j < HandModel::kNumKeypoints; ++j) {
        const Eigen::Vector3d rel = k0[static_cast<std::size_t>(j)].cast<double>() - eye;
        const Eigen::Vector3d expected(rel.dot(right), rel.dot(down), rel.dot(forward));
        EXPECT_LT((k1[static_cast<std::size_t>(j)].cast<double>() - expected).norm(), 0.05)
            << "viewpoint " << k << ", frame " << i << ", keypoint " << j;
      }
    }
    // The images change (and still show the hand).
    if (k == 0 || k == 4) {
      const SyntheticFrame f0 = front.frame(186);
      const SyntheticFrame f1 = moved.frame(186);
      EXPECT_NE(f1.observation.skin, f0.observation.skin);
      EXPECT_GT(std::count(f1.observation.skin.begin(), f1.observation.skin.end(), 1), 2000);
    }
  }
}

TEST(SynthMotion, SmoothAndCoversTheEverydayMotions) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  const SyntheticSequence seq(model, *renderer);
  // Measured maximum: 20.0 mm (index finger flexing, frame 177).
  constexpr double kMaxStepMm = 25.0;
  double max_step = 0.0;
  bool fist = false, pinch = false, grasp = false, wave_left = false, wave_right = false;
  bool palm_away = false;
  std::array<bool, kNumFingers> finger_flexed{};
  auto previous = model.keypoints(seq.groundTruth(0));
  for (int i = 0; i < seq.size(); ++i) {
    const HandPose p = seq.groundTruth(i);
    const auto k = model.keypoints(p);
    for (std::size_t j = 0; j < k.size(); ++j) {
      max_step = std::max(max_step, static_cast<double>((k[j] - previous[j]).norm()));
    }
    previous = k;

    bool all_flexed = true, all_half = true;
    int flexed_count = 0;
    for (int f = 0; f < kNumFingers; ++f) {
      const auto finger = static_cast<Finger>(f);
      const double total = totalFlexion(p, finger);
      all_flexed = all_flexed && total > 1.0 &&
                   (finger == Finger::kThumb || p.angle(finger, FingerAngle::kBaseFlexion) > 1.0);
      if (finger != Finger::kThumb) {
        all_half = all_half && total > 1.5 && total < 2.5;
      }
      if (total > 2.0) ++flexed_count;
    }
    for (int f = 0; f < kNumFingers; ++f) {
      // This finger flexed while at most one other is (the wave overlaps neighbours).
      if (totalFlexion(p, static_cast<Finger>(f)) > 2.0 && flexed_count <= 2) {
        finger_flexed[static_cast<std::size_t>(f)] = true;
      }
    }
    fist = fist || all_flexed;
    grasp = grasp || all_half;
    pinch = pinch || (k[4] - k[8]).norm() < 25.0F;

    // Orientation: roll about the palm normal (waving), palm normal away from the camera.
    const Eigen::Matrix3d r = p.orientation().toRotationMatrix();
    const Eigen::Vector3d normal = -r.col(2);  // out of the palm
    const Eigen::Vector3d up = -r.col(1);      // toward the fingers
    const double roll = std::atan2(up.x(), -up.y());
    wave_left = wave_left || roll > 0.4;
    wave_right = wave_right || roll < -0.4;
    palm_away = palm_away || std::acos(std::clamp(-normal.z(), -1.0, 1.0)) > 60.0 * kPi / 180.0;
  }
  EXPECT_LT(max_step, kMaxStepMm);
  EXPECT_GT(max_step, 5.0);  // it does move
  EXPECT_TRUE(fist);
  EXPECT_TRUE(pinch);
  EXPECT_TRUE(grasp);
  EXPECT_TRUE(wave_left);
  EXPECT_TRUE(wave_right);
  EXPECT_TRUE(palm_away);
  for (int f = 0; f < kNumFingers; ++f) {
    EXPECT_TRUE(finger_flexed[static_cast<std::size_t>(f)]) << "finger " << f;
  }
}

TEST(SynthMotion, ScheduleStretchesToTheFrameCount) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  const SyntheticSequence full(model, *renderer);
  SequenceOptions o;
  o.frames = 90;
  const SyntheticSequence short_seq(model, *renderer, o);
  EXPECT_EQ(short_seq.size(), 90);
  EXPECT_EQ(short_seq.groundTruth(0), full.groundTruth(0));
  EXPECT_LT((short_seq.groundTruth(89).vector() - full.groundTruth(359).vector()).norm(), 1e-9);
  bool fist = false;
  for (int i = 0; i < short_seq.size(); ++i) {
    fist = fist || short_seq.groundTruth(i).angle(Finger::kRing, FingerAngle::kBaseFlexion) > 1.4;
  }
  EXPECT_TRUE(fist);
  o.frames = 1;
  const SyntheticSequence single(model, *renderer, o);
  EXPECT_EQ(single.groundTruth(0), model.defaultPose());
}

TEST(SynthDistance, MeanDepthFollowsTheOption) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (double distance : {500.0, 1500.0, 2500.0}) {
    SequenceOptions o;
    o.distance_mm = distance;
    o.viewpoint_elevation_rad = distance > 1000.0 ? kPi / 6.0 : 0.0;
    SyntheticSequence seq(model, *renderer, o);
    double sum = 0.0;
    for (int i = 0; i < seq.size(); ++i) sum += seq.groundTruth(i).position().z();
    EXPECT_NEAR(sum / static_cast<double>(seq.size()), distance, 0.02 * distance);
  }
  // Far away the hand is small but still rendered at the right depth.
  SequenceOptions o;
  o.distance_mm = 2500.0;
  SyntheticSequence far(model, *renderer, o);
  const SyntheticFrame f = far.frame(0);
  std::size_t pixels = 0;
  for (float d : f.observation.depth) {
    if (d <= 0.0F) continue;
    ++pixels;
    EXPECT_NEAR(static_cast<double>(d), 2500.0, 100.0);
  }
  EXPECT_GT(pixels, 300U);
}

TEST(SynthColour, SkinColouredHandOverNonSkinBackground) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SyntheticSequence seq(model, *renderer);
  // OpenCV's YCrCb conversion and a common skin box.
  const auto isSkin = [](const std::uint8_t* bgr) {
    const double b = bgr[0], g = bgr[1], r = bgr[2];
    const double y = 0.299 * r + 0.587 * g + 0.114 * b;
    const double cr = (r - y) * 0.713 + 128.0;
    const double cb = (b - y) * 0.564 + 128.0;
    return cr >= 135.0 && cr <= 180.0 && cb >= 85.0 && cb <= 135.0;
  };
  for (int i : {0, 100, 290}) {
    const SyntheticFrame f = seq.frame(i);
    std::size_t hand = 0, background = 0, hand_skin = 0, background_skin = 0;
    std::uint8_t darkest = 255, brightest = 0;
    for (std::size_t p = 0; p < f.observation.skin.size(); ++p) {
      const std::uint8_t* bgr = &f.color_bgr[3 * p];
      if (f.observation.skin[p] != 0) {
        ++hand;
        if (isSkin(bgr)) ++hand_skin;
        darkest = std::min(darkest, bgr[2]);
        brightest = std::max(brightest, bgr[2]);
      } else {
        ++background;
        if (isSkin(bgr)) ++background_skin;
      }
    }
    EXPECT_EQ(hand_skin, hand) << "frame " << i;
    EXPECT_EQ(background_skin, 0U) << "frame " << i;
    EXPECT_GT(hand, 5000U);
    EXPECT_GT(brightest - darkest, 10) << "frame " << i << ": the hand's shade is flat";
  }
}

}  // namespace
}  // namespace handtrack
