// Tests of the realistic synthetic scenes (synth/scene.hpp): the scene off leaves today's
// frames bit for bit; determinism; every element where it should be (labels, the forearm at
// the wrist, the torso at its distance, the distractor beside the hand, the face partly behind
// it); the Kinect-like sensor model (disparity quantisation, random error, projector shadow,
// edge dropouts, holes); exposure and white balance; option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "support/test_support.hpp"

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/skin_detector.hpp>
#include <handtrack/synth/sequence.hpp>

namespace handtrack {
namespace {

using synth::Forearm;
using synth::SceneLabel;
using synth::SceneOptions;
using synth::SequenceOptions;
using synth::SyntheticFrame;
using synth::SyntheticSequence;

constexpr int kW = 640;
constexpr int kH = 480;

std::size_t px(int u, int v) {
  return static_cast<std::size_t>(v) * static_cast<std::size_t>(kW) + static_cast<std::size_t>(u);
}

SceneLabel labelAt(const SyntheticFrame& f, std::size_t p) {
  return static_cast<SceneLabel>(f.scene_labels[p]);
}

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

// FNV-1a of the observation (depth, skin, ROI) and the colour image.
std::uint64_t frameHash(const SyntheticFrame& f) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv(h, f.observation.depth.data(), f.observation.depth.size() * sizeof(float));
  h = fnv(h, f.observation.skin.data(), f.observation.skin.size());
  h = fnv(h, f.color_bgr.data(), f.color_bgr.size());
  const int roi[4] = {f.observation.roi.x, f.observation.roi.y, f.observation.roi.width,
                      f.observation.roi.height};
  return fnv(h, roi, sizeof roi);
}

// Pixels with the label.
std::int64_t count(const SyntheticFrame& f, SceneLabel l) {
  return std::count(f.scene_labels.begin(), f.scene_labels.end(), static_cast<std::uint8_t>(l));
}

// Whether some pixel labelled a is 4-adjacent to one labelled b.
bool touches(const SyntheticFrame& f, SceneLabel a, SceneLabel b) {
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      if (labelAt(f, px(u, v)) != a) continue;
      if ((u > 0 && labelAt(f, px(u - 1, v)) == b) ||
          (u + 1 < kW && labelAt(f, px(u + 1, v)) == b) ||
          (v > 0 && labelAt(f, px(u, v - 1)) == b) ||
          (v + 1 < kH && labelAt(f, px(u, v + 1)) == b)) {
        return true;
      }
    }
  }
  return false;
}

void expectInvalid(const SceneOptions& s, const std::string& field, const std::string& value) {
  try {
    s.validate();
    FAIL() << "no exception for " << field;
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("SceneOptions::" + field), std::string::npos) << what;
    EXPECT_NE(what.find(value), std::string::npos) << what;
  }
}

TEST(SceneOptions, DefaultsAllAndValidation) {
  const SceneOptions off;
  EXPECT_FALSE(off.any());
  EXPECT_NO_THROW(off.validate());
  const SceneOptions all = SceneOptions::all();
  EXPECT_NO_THROW(all.validate());
  EXPECT_EQ(all.forearm, Forearm::kBare);
  EXPECT_TRUE(all.body && all.skin_distractor && all.background && all.kinect_depth);
  EXPECT_GT(all.exposure, 1.0);
  EXPECT_NE(all.white_balance, (std::array<double, 3>{1.0, 1.0, 1.0}));

  SceneOptions s;
  s.body_distance_mm = 100;
  expectInvalid(s, "body_distance_mm", "100");
  s.body_distance_mm = 450;
  expectInvalid(s, "body_distance_mm", "450");
  s = SceneOptions();
  s.body_distance_mm = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(s, "body_distance_mm", "nan");
  s = SceneOptions();
  s.exposure = 0.0;
  expectInvalid(s, "exposure", "0");
  s.exposure = 11.0;
  expectInvalid(s, "exposure", "11");
  s = SceneOptions();
  s.white_balance[2] = -0.5;
  expectInvalid(s, "white_balance[2]", "-0.5");
  s = SceneOptions();
  s.forearm = static_cast<Forearm>(7);
  expectInvalid(s, "forearm", "7");

  // SequenceOptions passes the scene's errors on, saying where.
  SequenceOptions so;
  so.scene.exposure = -1.0;
  try {
    so.validate();
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("SequenceOptions::scene: SceneOptions::exposure"),
              std::string::npos)
        << e.what();
  }
  const HandModel model;
  auto renderer = test::cpuRenderer();
  EXPECT_THROW(SyntheticSequence(model, *renderer, so), InvalidArgument);
  EXPECT_STREQ(synth::toString(Forearm::kSleeve), "sleeve");
  EXPECT_STREQ(synth::toString(SceneLabel::kDistractor), "distractor");
}

// Today's frames, from the code before scenes existed (FNV-1a of observation and colour):
// the default sequence, and one at 750 mm with both noises, seed 7 and a viewpoint. The
// values were computed with the previous sequence.cpp on x86-64 Debian 12 (GCC 12, glibc), and
// are the same with the CPU renderer's SSE2, AVX2 and AVX-512 kernels.
TEST(SceneOff, TodaysFramesBitForBit) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions a;
  SequenceOptions b;
  b.distance_mm = 750;
  b.depth_noise_mm = 10;
  b.skin_flip_fraction = 0.05;
  b.seed = 7;
  b.viewpoint_azimuth_rad = 0.5;
  b.viewpoint_elevation_rad = 0.3;
  const std::array<std::array<std::uint64_t, 3>, 2> expected = {{
      {0xa02a310179dfe7a7ULL, 0xe3bb66b48a5a8263ULL, 0xd83f0a54bc156a72ULL},
      {0x707312f0c378deabULL, 0xaf514bd3ffdf5ddaULL, 0xaf7a91570c835fe3ULL},
  }};
  const std::array<int, 3> frames = {0, 40, 200};
  for (std::size_t o = 0; o < 2; ++o) {
    SyntheticSequence seq(model, *renderer, o == 0 ? a : b);
    for (std::size_t k = 0; k < 3; ++k) {
      const SyntheticFrame f = seq.frame(frames[k]);
      EXPECT_EQ(frameHash(f), expected[o][k]) << "options " << o << ", frame " << frames[k];
      // The scene's outputs are the hand-only ones.
      EXPECT_EQ(f.scene_depth, f.observation.depth);
      ASSERT_EQ(f.scene_labels.size(), f.observation.depth.size());
      for (std::size_t p = 0; p < f.scene_labels.size(); ++p) {
        ASSERT_EQ(labelAt(f, p),
                  f.observation.depth[p] > 0.0F ? SceneLabel::kHand : SceneLabel::kNone);
      }
    }
  }
}

TEST(Scene, ObservationStaysTheHandOnlyOne) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions plain;
  plain.depth_noise_mm = 5;
  SequenceOptions scene = plain;
  scene.scene = SceneOptions::all();
  SyntheticSequence a(model, *renderer, plain);
  SyntheticSequence b(model, *renderer, scene);
  for (int i : {3, 120}) {
    const SyntheticFrame fa = a.frame(i);
    const SyntheticFrame fb = b.frame(i);
    EXPECT_EQ(fa.observation.depth, fb.observation.depth);
    EXPECT_EQ(fa.observation.skin, fb.observation.skin);
    EXPECT_EQ(fa.observation.roi, fb.observation.roi);
    EXPECT_EQ(fa.truth, fb.truth);
    EXPECT_NE(fa.color_bgr, fb.color_bgr);
    EXPECT_NE(fa.scene_depth, fb.scene_depth);
  }
}

TEST(Scene, DeterministicInAnyOrderAndSeeded) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions so;
  so.frames = 40;
  so.depth_noise_mm = 2;
  so.scene = SceneOptions::all();
  SyntheticSequence a(model, *renderer, so);
  SyntheticSequence b(model, *renderer, so);
  const SyntheticFrame a17 = a.frame(17);
  const SyntheticFrame a5 = a.frame(5);
  SyntheticFrame b5, b17;
  b.frame(5, b5);
  b.frame(17, b17);  // into reused buffers
  EXPECT_EQ(a17.scene_depth, b17.scene_depth);
  EXPECT_EQ(a17.scene_labels, b17.scene_labels);
  EXPECT_EQ(a17.color_bgr, b17.color_bgr);
  EXPECT_EQ(a5.scene_depth, b5.scene_depth);
  EXPECT_EQ(a5.color_bgr, b5.color_bgr);
  EXPECT_EQ(a.frame(17).scene_depth, a17.scene_depth);  // again, after other frames
  so.seed = 2;
  SyntheticSequence c(model, *renderer, so);
  const SyntheticFrame c17 = c.frame(17);
  EXPECT_NE(c17.scene_depth, a17.scene_depth);
  EXPECT_EQ(c17.scene_labels, a17.scene_labels);  // the labels are noise-free
  EXPECT_EQ(c17.color_bgr, a17.color_bgr);
}

TEST(Scene, EveryElementShowsUp) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions so;
  so.scene = SceneOptions::all();
  so.scene.kinect_depth = false;
  SyntheticSequence seq(model, *renderer, so);
  const SyntheticFrame f = seq.frame(0);
  for (SceneLabel l :
       {SceneLabel::kHand, SceneLabel::kForearm, SceneLabel::kHead, SceneLabel::kTorso,
        SceneLabel::kPrint, SceneLabel::kDistractor, SceneLabel::kWall, SceneLabel::kTable}) {
    EXPECT_GT(count(f, l), 200) << synth::toString(l);
  }
  // With the background every pixel shows a surface, and scene_depth (no sensor model, no
  // noise) is the noise-free composite: every pixel has a reading.
  EXPECT_EQ(count(f, SceneLabel::kNone), 0);
  EXPECT_EQ(std::count(f.scene_depth.begin(), f.scene_depth.end(), 0.0F), 0);
  // The table is below the wall (larger rows), the hand nearest.
  double wall_v = 0, table_v = 0;
  float hand_max = 0, other_min = std::numeric_limits<float>::infinity();
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const SceneLabel l = labelAt(f, px(u, v));
      if (l == SceneLabel::kWall) wall_v += v;
      if (l == SceneLabel::kTable) table_v += v;
      const float z = f.scene_depth[px(u, v)];
      if (l == SceneLabel::kHand) hand_max = std::max(hand_max, z);
      if (l == SceneLabel::kHead || l == SceneLabel::kTorso || l == SceneLabel::kWall)
        other_min = std::min(other_min, z);
    }
  }
  EXPECT_GT(table_v / static_cast<double>(count(f, SceneLabel::kTable)),
            wall_v / static_cast<double>(count(f, SceneLabel::kWall)));
  EXPECT_LT(hand_max, other_min);

  // Without the background, pixels showing nothing have no reading and today's background.
  so.scene.background = false;
  SyntheticSequence bare(model, *renderer, so);
  SequenceOptions plain;
  SyntheticSequence hand_only(model, *renderer, plain);
  const SyntheticFrame g = bare.frame(0);
  const SyntheticFrame h = hand_only.frame(0);
  std::int64_t none = 0;
  for (std::size_t p = 0; p < g.scene_labels.size(); ++p) {
    if (labelAt(g, p) != SceneLabel::kNone) continue;
    ++none;
    ASSERT_EQ(g.scene_depth[p], 0.0F);
    for (std::size_t c = 0; c < 3; ++c) {
      ASSERT_EQ(
          g.color_bgr[3 * p + c],
          static_cast<std::uint8_t>(std::lround(std::min(
              255.0, so.scene.exposure * so.scene.white_balance[c] * h.color_bgr[3 * p + c]))));
    }
  }
  EXPECT_GT(none, 10000);
}

// The default skin model sees skin where the scene means it (hand, bare forearm, face,
// distractor, half the print's stripes) and none on the background, the T-shirt or a sleeve.
TEST(Scene, SkinWhereMeantNoneOnTheBackground) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  const SkinDetector detector;
  for (Forearm kind : {Forearm::kBare, Forearm::kSleeve}) {
    SequenceOptions so;
    so.scene.forearm = kind;
    so.scene.body = true;
    so.scene.skin_distractor = true;
    so.scene.background = true;
    SyntheticSequence seq(model, *renderer, so);
    const SyntheticFrame f = seq.frame(0);
    std::array<std::int64_t, 9> all{}, skin{};
    for (std::size_t p = 0; p < f.scene_labels.size(); ++p) {
      const std::uint8_t l = f.scene_labels[p];
      ++all[l];
      const std::uint8_t* c = &f.color_bgr[3 * p];
      skin[l] += detector.probabilityOfBgr(c[0], c[1], c[2]) >= 0.5F ? 1 : 0;
    }
    auto share = [&](SceneLabel l) {
      const auto i = static_cast<std::size_t>(l);
      return all[i] > 0 ? static_cast<double>(skin[i]) / static_cast<double>(all[i]) : -1.0;
    };
    EXPECT_GT(share(SceneLabel::kHand), 0.9);
    EXPECT_GT(share(SceneLabel::kDistractor), 0.9);
    EXPECT_GT(share(SceneLabel::kHead), 0.5);
    EXPECT_GT(share(SceneLabel::kPrint), 0.3);
    EXPECT_LT(share(SceneLabel::kTorso), 0.01);
    EXPECT_LT(share(SceneLabel::kWall), 0.01);
    EXPECT_LT(share(SceneLabel::kTable), 0.01);
    if (kind == Forearm::kBare) {
      EXPECT_GT(share(SceneLabel::kForearm), 0.9);
    } else {
      EXPECT_LT(share(SceneLabel::kForearm), 0.01);
    }
  }
}

TEST(Scene, ForearmJoinsTheHandAtTheWrist) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (Forearm kind : {Forearm::kBare, Forearm::kSleeve}) {
    SequenceOptions so;
    so.distance_mm = 1000;  // the whole forearm in the image
    so.scene.forearm = kind;
    SyntheticSequence seq(model, *renderer, so);
    for (int i : {0, 40, 85, 200, 330}) {
      const SyntheticFrame f = seq.frame(i);
      const auto kp = model.keypoints(f.truth);
      const Eigen::Vector3d wrist = kp[0].cast<double>();
      const Eigen::Vector2d uv = so.camera.project(wrist);
      const int cu = static_cast<int>(std::lround(uv.x()));
      const int cv = static_cast<int>(std::lround(uv.y()));
      // Near the wrist's pixel, forearm and hand pixels meet, at about the same depth.
      double best = std::numeric_limits<double>::infinity();
      double far = 0.0;
      for (int v = 0; v < kH; ++v) {
        for (int u = 0; u < kW; ++u) {
          if (labelAt(f, px(u, v)) != SceneLabel::kForearm) continue;
          const float z = f.scene_depth[px(u, v)];
          far = std::max(far, (so.camera.backProject(u, v, static_cast<double>(z)) - wrist).norm());
          if (std::abs(u - cu) > 12 || std::abs(v - cv) > 12) continue;
          for (const auto& [du, dv] :
               std::array<std::pair<int, int>, 4>{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}}) {
            const int nu = u + du, nv = v + dv;
            if (nu < 0 || nv < 0 || nu >= kW || nv >= kH) continue;
            if (labelAt(f, px(nu, nv)) != SceneLabel::kHand) continue;
            best = std::min(best, std::abs(static_cast<double>(f.scene_depth[px(nu, nv)] - z)));
          }
        }
      }
      EXPECT_LT(best, 8.0) << "frame " << i << ": no forearm pixel meets the hand near the wrist";
      // The forearm's surface reaches about 250 mm behind the wrist (plus its half width).
      EXPECT_GT(far, 200.0) << "frame " << i;
      EXPECT_LT(far, 275.0) << "frame " << i;
      // Colour: bare skin or a dark sleeve.
      std::int64_t n = 0;
      double red = 0.0;
      for (std::size_t p = 0; p < f.scene_labels.size(); ++p) {
        if (labelAt(f, p) != SceneLabel::kForearm) continue;
        ++n;
        red += f.color_bgr[3 * p + 2];
      }
      ASSERT_GT(n, 300) << "frame " << i;
      if (kind == Forearm::kBare) {
        EXPECT_GT(red / static_cast<double>(n), 150.0);
      } else {
        EXPECT_LT(red / static_cast<double>(n), 60.0);
      }
    }
  }
}

// The forearm is the hand's size: every dimension × the hand's palm breadth over the default's,
// so a hand 0.8 × the default has a forearm of 0.64 × its area in the image (a wrist as wide as
// a small hand's palm is no person's, and it made the wrist cut take that palm's lower part).
TEST(Scene, ForearmScalesWithTheHand) {
  auto renderer = test::cpuRenderer();
  auto forearmPixels = [&](double scale) {
    const HandModel model = test::scaledDefaultHand(scale);
    SequenceOptions so;
    so.distance_mm = 1000;  // the whole forearm in the image
    so.scene.forearm = Forearm::kBare;
    SyntheticSequence seq(model, *renderer, so);
    std::int64_t n = 0;
    for (int i : {0, 40, 200}) n += count(seq.frame(i), SceneLabel::kForearm);
    return static_cast<double>(n);
  };
  const double ratio = forearmPixels(0.8) / forearmPixels(1.0);
  EXPECT_NEAR(ratio, 0.64, 0.06);
}

TEST(Scene, TorsoFrontAtTheConfiguredDistance) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (double d : {500.0, 1000.0}) {
    for (double body : {150.0, 250.0, 400.0}) {
      SequenceOptions so;
      so.distance_mm = d;
      so.scene.body = true;
      so.scene.body_distance_mm = body;
      SyntheticSequence seq(model, *renderer, so);
      const SyntheticFrame f = seq.frame(0);
      float torso = std::numeric_limits<float>::infinity();
      float head = torso;
      for (std::size_t p = 0; p < f.scene_labels.size(); ++p) {
        const SceneLabel l = labelAt(f, p);
        if (l == SceneLabel::kTorso || l == SceneLabel::kPrint)
          torso = std::min(torso, f.scene_depth[p]);
        if (l == SceneLabel::kHead) head = std::min(head, f.scene_depth[p]);
      }
      EXPECT_NEAR(torso, d + body, 2.0) << d << " / " << body;
      EXPECT_NEAR(head, d + body - 40.0, 3.0) << d << " / " << body;
      EXPECT_GT(count(f, SceneLabel::kPrint), 1000);
    }
  }
}

// The face lies partly behind the hand in some frames and clear of it in others; the
// distractor never touches the hand or the forearm in the image and stays behind the hand.
TEST(Scene, FaceSometimesBehindTheHandDistractorNever) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (double d : {500.0, 1000.0}) {
    SequenceOptions so;
    so.frames = 72;  // the whole schedule, every fifth frame
    so.distance_mm = d;
    so.scene.body = true;
    so.scene.skin_distractor = true;
    so.scene.forearm = Forearm::kBare;
    SyntheticSequence seq(model, *renderer, so);
    int behind = 0, clear = 0;
    std::int64_t distractor = -1;
    SyntheticFrame f;
    for (int i = 0; i < seq.size(); ++i) {
      seq.frame(i, f);
      (touches(f, SceneLabel::kHand, SceneLabel::kHead) ? behind : clear)++;
      EXPECT_FALSE(touches(f, SceneLabel::kDistractor, SceneLabel::kHand)) << "frame " << i;
      EXPECT_FALSE(touches(f, SceneLabel::kDistractor, SceneLabel::kForearm)) << "frame " << i;
      // Never occluded: the same pixel count in every frame.
      const std::int64_t n = count(f, SceneLabel::kDistractor);
      if (distractor < 0) distractor = n;
      EXPECT_EQ(n, distractor) << "frame " << i;
      for (std::size_t p = 0; p < f.scene_labels.size(); ++p) {
        if (labelAt(f, p) == SceneLabel::kDistractor) {
          ASSERT_GE(f.scene_depth[p], d);
        }
      }
    }
    EXPECT_GT(distractor, 300);
    EXPECT_GE(behind, 5) << d;
    EXPECT_GE(clear, 5) << d;
  }
}

TEST(Scene, ExposureAndWhiteBalanceScaleAndClip) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions plain;
  SyntheticSequence base(model, *renderer, plain);
  const SyntheticFrame f0 = base.frame(10);
  for (const auto& [exposure, wb] : std::array<std::pair<double, std::array<double, 3>>, 3>{
           {{2.0, {1.0, 1.0, 1.0}}, {0.4, {1.0, 1.0, 1.0}}, {1.0, {0.8, 1.0, 1.15}}}}) {
    SequenceOptions so;
    so.scene.exposure = exposure;
    so.scene.white_balance = wb;
    SyntheticSequence seq(model, *renderer, so);
    const SyntheticFrame f = seq.frame(10);
    // Only the colour changes.
    EXPECT_EQ(f.observation.depth, f0.observation.depth);
    EXPECT_EQ(f.scene_depth, f0.observation.depth);
    for (std::size_t i = 0; i < f.color_bgr.size(); ++i) {
      const double want = std::min(255.0, exposure * wb[i % 3] * f0.color_bgr[i]);
      ASSERT_EQ(f.color_bgr[i], static_cast<std::uint8_t>(std::lround(want))) << i;
    }
  }
  // At exposure 2 the hand is near white: its brightest pixels clip in every channel.
  SequenceOptions so;
  so.scene.exposure = 2.0;
  SyntheticSequence seq(model, *renderer, so);
  const SyntheticFrame f = seq.frame(10);
  std::int64_t hand = 0, red_clipped = 0;
  double brightness = 0.0;
  for (std::size_t p = 0; p < f.scene_labels.size(); ++p) {
    if (labelAt(f, p) != SceneLabel::kHand) continue;
    ++hand;
    red_clipped += f.color_bgr[3 * p + 2] == 255 ? 1 : 0;
    brightness += (f.color_bgr[3 * p] + f.color_bgr[3 * p + 1] + f.color_bgr[3 * p + 2]) / 3.0;
  }
  ASSERT_GT(hand, 1000);
  EXPECT_EQ(red_clipped, hand);
  EXPECT_GT(brightness / static_cast<double>(hand), 210.0);
}

// Kinect depth on the hand alone at 1 m: every reading sits on the disparity lattice
// z = 8·f·b / k, and neighbouring levels are z²/(8·f·b) apart (≈ 2.9 mm at 1 m).
TEST(SceneKinect, DisparityQuantisationStepsGrowWithZSquared) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions so;
  so.distance_mm = 1000;
  so.scene.kinect_depth = true;
  SyntheticSequence seq(model, *renderer, so);
  const SyntheticFrame f = seq.frame(0);
  const double fb = so.camera.fx * SceneOptions::kProjectorBaselineMm;
  std::set<float> levels;
  std::int64_t readings = 0;
  for (std::size_t p = 0; p < f.scene_depth.size(); ++p) {
    const float z = f.scene_depth[p];
    if (z <= 0.0F) {
      continue;
    }
    ++readings;
    ASSERT_GT(f.observation.depth[p], 0.0F) << "a reading where there is no surface";
    const double k = 8.0 * fb / static_cast<double>(z);
    ASSERT_NEAR(k, std::round(k), 1e-3) << z;
    levels.insert(z);
  }
  EXPECT_GT(readings, 3000);
  std::vector<double> steps;
  for (auto it = levels.begin(); std::next(it) != levels.end(); ++it) {
    const double z = 0.5 * static_cast<double>(*it + *std::next(it));
    if (z < 960.0 || z > 1040.0) continue;
    steps.push_back(static_cast<double>(*std::next(it) - *it) / (z * z / (8.0 * fb)));
  }
  ASSERT_GE(steps.size(), 8U);
  for (double s : steps) EXPECT_NEAR(s, 1.0, 0.01);
}

// The random error on a flat wall: a σ near 1.6e-6·z² (with the quantisation's share).
TEST(SceneKinect, RandomErrorGrowsWithZSquared) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (double body : {150.0, 400.0}) {
    SequenceOptions so;
    so.distance_mm = 500;
    so.scene.background = true;
    so.scene.body_distance_mm = body;
    so.scene.kinect_depth = true;
    SyntheticSequence seq(model, *renderer, so);
    const SyntheticFrame f = seq.frame(0);
    const double wall = 500.0 + body + 600.0;
    double sum = 0, sum2 = 0;
    std::int64_t n = 0;
    for (std::size_t p = 0; p < f.scene_depth.size(); ++p) {
      if (labelAt(f, p) != SceneLabel::kWall || f.scene_depth[p] <= 0.0F) continue;
      const double e = static_cast<double>(f.scene_depth[p]) - wall;
      sum += e;
      sum2 += e * e;
      ++n;
    }
    ASSERT_GT(n, 100000);
    const double mean = sum / static_cast<double>(n);
    const double sd = std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
    const double sigma = SceneOptions::kDisparitySigma * wall * wall;
    const double step = wall * wall / (8.0 * so.camera.fx * SceneOptions::kProjectorBaselineMm);
    EXPECT_LT(std::abs(mean), 0.5 * step + 0.2) << wall;
    EXPECT_GT(sd, 0.8 * sigma) << wall;
    EXPECT_LT(sd, 1.1 * std::sqrt(sigma * sigma + step * step / 4.0)) << wall;
  }
}

// The projector sits to the camera's right: a nearer object's shadow on the wall lies on its
// left, f·b·(1/z_object − 1/z_wall) pixels wide; its right side keeps its readings.
TEST(SceneKinect, ProjectorShadowOnTheLeftOfANearerObject) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions so;
  so.distance_mm = 1000;
  so.scene.skin_distractor = true;
  so.scene.background = true;
  so.scene.kinect_depth = true;
  SyntheticSequence seq(model, *renderer, so);
  const SyntheticFrame f = seq.frame(0);
  // The distractor's widest row.
  int best_v = -1, left = 0, right = 0;
  for (int v = 0; v < kH; ++v) {
    int l = kW, r = -1;
    for (int u = 0; u < kW; ++u) {
      if (labelAt(f, px(u, v)) != SceneLabel::kDistractor) continue;
      l = std::min(l, u);
      r = std::max(r, u);
    }
    if (r >= 0 && r - l > right - left) {
      best_v = v;
      left = l;
      right = r;
    }
  }
  ASSERT_GE(best_v, 0);
  // Its silhouette lies at about its centre depth.
  const double z_centre = 1000.0 + 80.0;
  const double z_wall = 1000.0 + 250.0 + 600.0;
  const double width =
      so.camera.fx * SceneOptions::kProjectorBaselineMm * (1.0 / z_centre - 1.0 / z_wall);
  const int w = static_cast<int>(width);
  ASSERT_GT(w, 10);
  ASSERT_GT(left, w + 25);
  auto missing = [&](int u0, int u1) {
    int m = 0;
    for (int u = u0; u <= u1; ++u) m += f.scene_depth[px(u, best_v)] <= 0.0F ? 1 : 0;
    return static_cast<double>(m) / (u1 - u0 + 1);
  };
  EXPECT_EQ(missing(left - w + 3, left - 2), 1.0) << "shadow left of the object";
  EXPECT_LT(missing(left - w - 20, left - w - 3), 0.2) << "the shadow is " << w << " px wide";
  EXPECT_LT(missing(right + 3, right + w), 0.2) << "no shadow on the right";
}

// Readings beside a depth jump are lost with kEdgeDropProbability; a few holes elsewhere.
TEST(SceneKinect, EdgeDropoutsAndHoles) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  SequenceOptions so;
  so.scene.kinect_depth = true;
  so.frames = 36;
  SyntheticSequence seq(model, *renderer, so);
  std::int64_t edge = 0, edge_lost = 0, inner = 0, inner_lost = 0;
  SyntheticFrame f;
  for (int i = 0; i < seq.size(); i += 5) {
    seq.frame(i, f);
    const std::vector<float>& clean = f.observation.depth;  // no noise: the hand's true depth
    for (int v = 1; v + 1 < kH; ++v) {
      for (int u = 1; u + 1 < kW; ++u) {
        const std::size_t p = px(u, v);
        if (clean[p] <= 0.0F) continue;
        // Right-hand silhouette pixels (no surface to their right: not in any shadow).
        const bool lost = f.scene_depth[p] <= 0.0F;
        if (clean[p + 1] <= 0.0F) {
          ++edge;
          edge_lost += lost ? 1 : 0;
        }
        bool interior = true;
        for (int dv = -2; dv <= 2 && interior; ++dv) {
          for (int du = -2; du <= 2; ++du) {
            const float zq = clean[px(u + du, v + dv)];
            if (zq <= 0.0F || std::abs(zq - clean[p]) > 10.0F) interior = false;
          }
        }
        if (interior) {
          ++inner;
          inner_lost += lost ? 1 : 0;
        }
      }
    }
  }
  ASSERT_GT(edge, 1000);
  EXPECT_NEAR(static_cast<double>(edge_lost) / static_cast<double>(edge),
              SceneOptions::kEdgeDropProbability, 0.08);
  // Inside the hand only holes (and rare self-shadows) remove readings: some, but few.
  EXPECT_LT(static_cast<double>(inner_lost) / static_cast<double>(inner), 0.03);

  // A wall alone: the holes are kHolesPerFrame discs of radius 2..6.
  so.scene.background = true;
  so.distance_mm = 2000;  // the hand smaller, the wall mostly clear
  SyntheticSequence wall(model, *renderer, so);
  std::int64_t total = 0;
  for (int i = 0; i < 5; ++i) {
    const SyntheticFrame g = wall.frame(i);
    std::int64_t lost = 0;
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW / 4; ++u) {  // the left quarter shows only the wall and table
        if (g.scene_depth[px(u, v)] <= 0.0F) ++lost;
      }
    }
    EXPECT_LE(lost, SceneOptions::kHolesPerFrame * 113);  // 6 discs of at most 113 pixels
    total += lost;
  }
  EXPECT_GT(total, 0);
}

}  // namespace
}  // namespace handtrack
