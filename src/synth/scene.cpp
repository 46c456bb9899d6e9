#include <handtrack/errors.hpp>
#include <handtrack/synth/scene.hpp>

#include "core/option_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "synth/noise.hpp"
#include "synth/scene_render.hpp"

namespace handtrack::synth {

// --- Names and options -----------------------------------------------------------------------

const char* toString(Forearm forearm) {
  switch (forearm) {
    case Forearm::kNone:
      return "none";
    case Forearm::kBare:
      return "bare";
    case Forearm::kSleeve:
      return "sleeve";
  }
  return "unknown";
}

const char* toString(SceneLabel label) {
  switch (label) {
    case SceneLabel::kNone:
      return "none";
    case SceneLabel::kHand:
      return "hand";
    case SceneLabel::kForearm:
      return "forearm";
    case SceneLabel::kHead:
      return "head";
    case SceneLabel::kTorso:
      return "torso";
    case SceneLabel::kPrint:
      return "print";
    case SceneLabel::kDistractor:
      return "distractor";
    case SceneLabel::kWall:
      return "wall";
    case SceneLabel::kTable:
      return "table";
  }
  return "unknown";
}

namespace {

[[noreturn]] void failSceneOption(const std::string& field, double value, const char* need) {
  handtrack::detail::failOption("SceneOptions", field, need, value);
}

bool gainOk(double g) { return std::isfinite(g) && g > 0.0 && g <= 10.0; }

}  // namespace

void SceneOptions::validate() const {
  if (forearm != Forearm::kNone && forearm != Forearm::kBare && forearm != Forearm::kSleeve) {
    failSceneOption("forearm", static_cast<double>(static_cast<int>(forearm)),
                    "Forearm::kNone, kBare or kSleeve");
  }
  if (!std::isfinite(body_distance_mm) || body_distance_mm < 150.0 || body_distance_mm > 400.0) {
    failSceneOption("body_distance_mm", body_distance_mm, "in [150, 400]");
  }
  if (!gainOk(exposure)) failSceneOption("exposure", exposure, "finite and in (0, 10]");
  static const char* const kChannels[3] = {"white_balance[0] (blue)", "white_balance[1] (green)",
                                           "white_balance[2] (red)"};
  for (std::size_t c = 0; c < 3; ++c) {
    if (!gainOk(white_balance[c]))
      failSceneOption(kChannels[c], white_balance[c], "finite and in (0, 10]");
  }
}

SceneOptions SceneOptions::all() {
  SceneOptions s;
  s.forearm = Forearm::kBare;
  s.body = true;
  s.skin_distractor = true;
  s.background = true;
  s.exposure = 1.8;
  s.white_balance = {0.8, 1.0, 1.15};
  s.kinect_depth = true;
  return s;
}

namespace detail {

namespace {

using Vec3 = Eigen::Vector3d;
using Bgr = std::array<double, 3>;

// Colours (B, G, R). Skin tones near the hand's (138, 172, 224); everything else far from skin.
constexpr Bgr kForearmSkin = {132.0, 166.0, 220.0};
constexpr Bgr kSleeve = {92.0, 48.0, 38.0};  // dark blue cloth
constexpr Bgr kFaceSkin = {128.0, 160.0, 214.0};
constexpr Bgr kHair = {30.0, 38.0, 52.0};
constexpr Bgr kShirt = {48.0, 46.0, 44.0};          // dark T-shirt
constexpr Bgr kPrintPeach = {150.0, 186.0, 240.0};  // bright, skin-toned stripes
constexpr Bgr kPrintWhite = {236.0, 240.0, 246.0};
constexpr Bgr kDistractorSkin = {136.0, 170.0, 222.0};

// Geometry (mm), see synth/scene.hpp.
constexpr double kForearmLength = 250.0;  // behind the wrist
constexpr double kForearmInside = 10.0;   // inside the hand in front of the wrist
constexpr double kForearmElbowHalfWidth = 35.0;
constexpr double kForearmElbowHalfThickness = 25.0;
constexpr double kForearmTaper = 30.0 / 35.0;  // wrist / elbow cross-section
// The forearm above is the default hand's; another hand's is scaled by its palm breadth over
// this (HandDescription::defaultRight()'s palm.half_width × scale).
constexpr double kDefaultPalmHalfWidth = 41.0;
const Vec3 kHeadSemiAxes{75.0, 100.0, 90.0};
constexpr double kFaceInFrontOfTorso = 40.0;
constexpr double kTorsoHalfWidth = 180.0;
constexpr double kTorsoHalfDepth = 110.0;
constexpr double kTorsoHeight = 650.0;
constexpr double kPrintHalfWidth = 80.0;
constexpr double kPrintTop = 90.0;  // below the torso's top
constexpr double kPrintHeight = 120.0;
constexpr double kPrintStripe = 20.0;
const Vec3 kDistractorSemiAxes{45.0, 35.0, 30.0};
constexpr double kDistractorBehind = 80.0;
constexpr double kWallBehindTorso = 600.0;
constexpr double kShadeDepth = 80.0;  // objects darken by 35 % over their first 80 mm

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

PrimitiveInstance instance(PrimitiveType type, const Eigen::Matrix3d& r, const Vec3& origin,
                           double d0, double d1, double d2, double d3) {
  PrimitiveInstance p{};
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) p.rotation[3 * c + k] = static_cast<float>(r(k, c));
    p.translation[c] = static_cast<float>(origin[c]);
  }
  p.dims[0] = static_cast<float>(d0);
  p.dims[1] = static_cast<float>(d1);
  p.dims[2] = static_cast<float>(d2);
  p.dims[3] = static_cast<float>(d3);
  p.type = type;
  p.part = HandPart::kPalm;
  p.index = 0;
  p.flags = 0;
  return p;
}

// Where the scene's objects are, for a hand whose mean palm depth is D.
struct Layout {
  double head_x, head_y, head_z;
  double torso_front, torso_top;
  Vec3 distractor;
  double wall_z, table_y;
};

Layout layout(const SceneOptions& s, double d) {
  Layout l{};
  l.torso_front = d + s.body_distance_mm;
  l.head_z = l.torso_front - kFaceInFrontOfTorso + kHeadSemiAxes.z();
  // The face's left edge 20 mm (at the hand's depth) right of the hand's mean palm centre; its
  // centre 50 mm (likewise) above it.
  l.head_x = kHeadSemiAxes.x() + 20.0 * l.head_z / d;
  l.head_y = -50.0 * l.head_z / d;
  l.torso_top = l.head_y + kHeadSemiAxes.y() - 10.0;
  const double dz = d + kDistractorBehind;
  l.distractor = Vec3(-170.0 * dz / d - kDistractorSemiAxes.x(), -40.0 * dz / d, dz);
  l.wall_z = l.torso_front + kWallBehindTorso;
  l.table_y = 0.45 * d + 100.0;
  return l;
}

// Composites one rendered object (object_depth) into the scene with its label; colour_of(point,
// shade) gives the pixel's colour and may change the label (the print on the torso).
template <typename ColourOf>
void composite(const CameraIntrinsics& cam, const std::vector<float>& object_depth,
               SceneLabel label, std::vector<float>& clean, std::vector<std::uint8_t>& labels,
               std::vector<std::uint8_t>& color, ColourOf colour_of) {
  const std::size_t n = clean.size();
  float nearest = std::numeric_limits<float>::infinity();
  for (std::size_t p = 0; p < n; ++p) {
    const float z = object_depth[p];
    if (z > 0.0F) nearest = std::min(nearest, z);
  }
  if (!std::isfinite(nearest)) return;
  const auto width = static_cast<std::size_t>(cam.width);
  for (std::size_t p = 0; p < n; ++p) {
    const float z = object_depth[p];
    if (z <= 0.0F || (clean[p] > 0.0F && clean[p] <= z)) continue;
    clean[p] = z;
    const double k = 1.0 - 0.35 * std::min(static_cast<double>(z - nearest) / kShadeDepth, 1.0);
    // p / width is the pixel's row, an integer division on purpose.
    const std::size_t row = p / width;
    const Vec3 point = cam.backProject(static_cast<double>(p % width), static_cast<double>(row),
                                       static_cast<double>(z));
    SceneLabel l = label;
    const Bgr c = colour_of(point, l);
    labels[p] = static_cast<std::uint8_t>(l);
    std::uint8_t* bgr = &color[3 * p];
    for (int ch = 0; ch < 3; ++ch) bgr[ch] = toByte(c[static_cast<std::size_t>(ch)] * k);
  }
}

}  // namespace

void renderStaticScene(const SceneOptions& scene, const CameraIntrinsics& cam, double distance_mm,
                       Renderer& renderer, std::vector<float>& object_depth,
                       std::vector<float>& depth, std::vector<std::uint8_t>& labels,
                       std::vector<std::uint8_t>& color) {
  const std::size_t n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  object_depth.resize(n);
  depth.assign(n, 0.0F);
  labels.assign(n, static_cast<std::uint8_t>(SceneLabel::kNone));
  color.resize(3 * n);
  const Layout l = layout(scene, distance_mm);
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();

  if (scene.body) {
    const PrimitiveInstance head =
        instance(PrimitiveType::kEllipsoid, identity, Vec3(l.head_x, l.head_y, l.head_z),
                 kHeadSemiAxes.x(), kHeadSemiAxes.y(), kHeadSemiAxes.z(), 0.0);
    renderer.renderDepth(cam, &head, 1, object_depth.data());
    const double hairline = l.head_y - 0.45 * kHeadSemiAxes.y();
    composite(cam, object_depth, SceneLabel::kHead, depth, labels, color,
              [&](const Vec3& p, SceneLabel&) { return p.y() < hairline ? kHair : kFaceSkin; });

    // A vertical elliptic cylinder: local z down the image (+y), local x = camera x, local y
    // toward the camera (−z).
    Eigen::Matrix3d r;
    r.col(0) = Vec3::UnitX();
    r.col(1) = -Vec3::UnitZ();
    r.col(2) = Vec3::UnitY();
    const PrimitiveInstance torso = instance(
        PrimitiveType::kCylinder, r, Vec3(l.head_x, l.torso_top, l.torso_front + kTorsoHalfDepth),
        kTorsoHalfWidth, kTorsoHalfDepth, kTorsoHeight, 1.0);
    renderer.renderDepth(cam, &torso, 1, object_depth.data());
    const double print_top = l.torso_top + kPrintTop;
    composite(
        cam, object_depth, SceneLabel::kTorso, depth, labels, color,
        [&](const Vec3& p, SceneLabel& label) {
          const double dy = p.y() - print_top;
          if (std::abs(p.x() - l.head_x) > kPrintHalfWidth || dy < 0.0 || dy >= kPrintHeight) {
            return kShirt;
          }
          label = SceneLabel::kPrint;
          return static_cast<int>(dy / kPrintStripe) % 2 == 0 ? kPrintPeach : kPrintWhite;
        });
  }

  if (scene.skin_distractor) {
    const PrimitiveInstance blob =
        instance(PrimitiveType::kEllipsoid, identity, l.distractor, kDistractorSemiAxes.x(),
                 kDistractorSemiAxes.y(), kDistractorSemiAxes.z(), 0.0);
    renderer.renderDepth(cam, &blob, 1, object_depth.data());
    composite(cam, object_depth, SceneLabel::kDistractor, depth, labels, color,
              [&](const Vec3&, SceneLabel&) { return kDistractorSkin; });
  }

  if (scene.background) {
    // Analytic planes: the wall z = wall_z everywhere, the table y = table_y where its
    // intersection is nearer than the wall (rows below the principal point).
    const auto width = static_cast<std::size_t>(cam.width);
    for (int v = 0; v < cam.height; ++v) {
      const double dv = (static_cast<double>(v) - cam.cy) / cam.fy;  // y / z of the ray
      const double table_z = dv > 0.0 ? l.table_y / dv : std::numeric_limits<double>::infinity();
      const bool table = table_z < l.wall_z;
      const auto z = static_cast<float>(table ? table_z : l.wall_z);
      for (int u = 0; u < cam.width; ++u) {
        const std::size_t p = static_cast<std::size_t>(v) * width + static_cast<std::size_t>(u);
        if (depth[p] > 0.0F && depth[p] <= z) continue;
        depth[p] = z;
        const double x = (static_cast<double>(u) - cam.cx) / cam.fx * static_cast<double>(z);
        Bgr c{};
        if (table) {
          // Dark blue-grey boards along z, 60 mm wide.
          const bool board = static_cast<long long>(std::floor(x / 60.0)) % 2 == 0;
          const double g = board ? 0.0 : 14.0;
          c = {110.0 + g, 90.0 + g, 80.0 + g};
          labels[p] = static_cast<std::uint8_t>(SceneLabel::kTable);
        } else {
          // Grey-green bricks 200 × 80 mm, every other course offset by half a brick, 10 mm
          // of lighter mortar; each brick's shade varies.
          const double y = dv * static_cast<double>(z);
          const auto course = static_cast<long long>(std::floor(y / 80.0));
          const double bx = x + (course % 2 == 0 ? 0.0 : 100.0);
          const auto brick = static_cast<long long>(std::floor(bx / 200.0));
          const double in_x = bx - 200.0 * static_cast<double>(brick);
          const double in_y = y - 80.0 * static_cast<double>(course);
          if (in_x < 10.0 || in_y < 10.0) {
            c = {170.0, 180.0, 165.0};
          } else {
            const auto h = static_cast<std::uint64_t>(brick * 73856093LL ^ course * 19349663LL);
            const double g = static_cast<double>(h % 31) - 15.0;
            c = {120.0 + g, 135.0 + g, 110.0 + g};
          }
          labels[p] = static_cast<std::uint8_t>(SceneLabel::kWall);
        }
        std::uint8_t* bgr = &color[3 * p];
        for (int ch = 0; ch < 3; ++ch) bgr[ch] = toByte(c[static_cast<std::size_t>(ch)]);
      }
    }
  }
}

void composeScene(const SceneOptions& scene, const CameraIntrinsics& cam, const HandModel& model,
                  const HandPose& truth, Renderer& renderer, const std::vector<float>& static_depth,
                  const std::vector<std::uint8_t>& static_labels,
                  const std::vector<std::uint8_t>& static_color, std::vector<float>& object_depth,
                  std::vector<float>& clean, std::vector<std::uint8_t>& labels,
                  std::vector<std::uint8_t>& color) {
  const std::size_t n = clean.size();
  object_depth.resize(n);
  if (scene.forearm != Forearm::kNone) {
    std::array<Eigen::Vector3f, HandModel::kNumKeypoints> kp;
    model.computeKeypoints(&truth, 1, kp.data());
    const Vec3 wrist = kp[0].cast<double>();
    const Vec3 axis = (kp[9].cast<double>() - wrist).normalized();  // wrist → middle MCP
    Vec3 across = truth.orientation() * Vec3::UnitX();              // the palm's width
    across = (across - across.dot(axis) * axis).normalized();
    Eigen::Matrix3d r;
    r.col(0) = across;
    r.col(2) = axis;
    r.col(1) = axis.cross(across);
    // The forearm's size follows the hand's: its dimensions are those of the default hand's
    // forearm times this hand's palm breadth over the default's (a wrist as wide as a small
    // hand's palm is no person's, and it made the wrist cut walk into that palm).
    const HandDescription& d = model.description();
    const double size = d.palm.half_width * d.scale / kDefaultPalmHalfWidth;
    const PrimitiveInstance arm =
        instance(PrimitiveType::kCylinder, r, wrist - size * kForearmLength * axis,
                 size * kForearmElbowHalfWidth, size * kForearmElbowHalfThickness,
                 size * (kForearmLength + kForearmInside), kForearmTaper);
    renderer.renderDepth(cam, &arm, 1, object_depth.data());
    const Bgr c = scene.forearm == Forearm::kBare ? kForearmSkin : kSleeve;
    composite(cam, object_depth, SceneLabel::kForearm, clean, labels, color,
              [&](const Vec3&, SceneLabel&) { return c; });
  }

  // The static layer, nearest surface first.
  if (static_depth.size() != n) return;
  for (std::size_t p = 0; p < n; ++p) {
    const float z = static_depth[p];
    if (z <= 0.0F || (clean[p] > 0.0F && clean[p] <= z)) continue;
    clean[p] = z;
    labels[p] = static_labels[p];
    color[3 * p] = static_color[3 * p];
    color[3 * p + 1] = static_color[3 * p + 1];
    color[3 * p + 2] = static_color[3 * p + 2];
  }
}

void applyColourGains(const SceneOptions& scene, std::vector<std::uint8_t>& color) {
  if (!scene.changesColour()) return;
  // A lookup table per channel: 256 values each.
  std::array<std::array<std::uint8_t, 256>, 3> lut{};
  for (std::size_t ch = 0; ch < 3; ++ch) {
    const double gain = scene.exposure * scene.white_balance[ch];
    for (int v = 0; v < 256; ++v) lut[ch][static_cast<std::size_t>(v)] = toByte(gain * v);
  }
  for (std::size_t p = 0; p + 2 < color.size(); p += 3) {
    color[p] = lut[0][color[p]];
    color[p + 1] = lut[1][color[p + 1]];
    color[p + 2] = lut[2][color[p + 2]];
  }
}

namespace {

constexpr std::uint64_t kEdgeStream = 12;
constexpr std::uint64_t kDisparityStream = 13;
constexpr std::uint64_t kHoleStream = 14;

// Φ⁻¹((k + 0.5) / 4096), k = 0..4095: a standard normal drawn by one table look-up (the
// Box–Muller transform per pixel would cost several ms a frame).
const std::array<float, 4096>& normalTable() {
  static const std::array<float, 4096> table = [] {
    std::array<float, 4096> t{};
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double q = (static_cast<double>(k) + 0.5) / static_cast<double>(t.size());
      // Solve 0.5 erfc(−x/√2) = q by bisection.
      double lo = -10.0, hi = 10.0;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < q ? lo : hi) = mid;
      }
      t[k] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

}  // namespace

void kinectDepth(const CameraIntrinsics& cam, std::uint64_t seed, int frame,
                 const std::vector<float>& clean, std::vector<std::uint8_t>& drop,
                 std::vector<float>& out) {
  const int w = cam.width, h = cam.height;
  const auto width = static_cast<std::size_t>(w);
  const std::size_t n = clean.size();
  drop.assign(n, 0);
  out.resize(n);
  // Disparity · depth, px · mm.
  const auto fb = static_cast<float>(cam.fx * SceneOptions::kProjectorBaselineMm);
  // out holds the noise-free disparity d = f·b/z (0 = no surface) until step 4.
  for (std::size_t p = 0; p < n; ++p) out[p] = clean[p] > 0.0F ? fb / clean[p] : 0.0F;

  // 1. The projector's shadow. The projector sits at +b on x, so the epipolar lines are the
  // image rows and a point at (u, z) lights projector column u − f·b/z. Scanning a row from the
  // right, a pixel whose projector column lies right of the smallest one seen so far is hidden
  // from the projector by a nearer surface to its right.
  for (int v = 0; v < h; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * width;
    float min_column = std::numeric_limits<float>::infinity();
    for (int u = w - 1; u >= 0; --u) {
      const float d = out[row + static_cast<std::size_t>(u)];
      if (d <= 0.0F) continue;
      const float column = static_cast<float>(u) - d;
      if (column > min_column) {
        drop[row + static_cast<std::size_t>(u)] = 1;
      } else {
        min_column = column;
      }
    }
  }

  // 2. Silhouette edges: a reading beside a depth jump (or beside no surface) is lost with a
  // probability.
  {
    detail::NoiseGenerator rng(seed, frame, kEdgeStream);
    const auto jump_mm = static_cast<float>(SceneOptions::kEdgeJumpMm);
    for (int v = 0; v < h; ++v) {
      const float* row = &clean[static_cast<std::size_t>(v) * width];
      const float* up = v > 0 ? row - width : nullptr;
      const float* down = v + 1 < h ? row + width : nullptr;
      for (int u = 0; u < w; ++u) {
        const float z = row[u];
        if (z <= 0.0F) continue;
        const float jump = std::max(jump_mm, 0.02F * z);
        auto edge = [z, jump](float zq) { return zq <= 0.0F || std::abs(zq - z) > jump; };
        const bool at_edge = (u > 0 && edge(row[u - 1])) || (u + 1 < w && edge(row[u + 1])) ||
                             (up != nullptr && edge(up[u])) || (down != nullptr && edge(down[u]));
        if (at_edge && rng.uniform() < SceneOptions::kEdgeDropProbability) {
          drop[static_cast<std::size_t>(v) * width + static_cast<std::size_t>(u)] = 1;
        }
      }
    }
  }

  // 3. Random holes: discs of radius 2–6 pixels.
  {
    detail::NoiseGenerator rng(seed, frame, kHoleStream);
    for (int k = 0; k < SceneOptions::kHolesPerFrame; ++k) {
      const int cu = static_cast<int>(rng.below(static_cast<std::uint32_t>(w)));
      const int cv = static_cast<int>(rng.below(static_cast<std::uint32_t>(h)));
      const int r = 2 + static_cast<int>(rng.below(5));
      for (int dv = -r; dv <= r; ++dv) {
        for (int du = -r; du <= r; ++du) {
          const int u = cu + du, v = cv + dv;
          if (du * du + dv * dv > r * r || u < 0 || v < 0 || u >= w || v >= h) continue;
          drop[static_cast<std::size_t>(v) * width + static_cast<std::size_t>(u)] = 1;
        }
      }
    }
  }

  // 4. Disparity noise and quantisation to 1/8 pixel: z = f·b / d.
  const std::array<float, 4096>& normal = normalTable();
  const auto sigma_d = static_cast<float>(SceneOptions::kDisparitySigma) * fb;
  const auto steps = static_cast<float>(SceneOptions::kDisparitySubpixels);
  const float step_depth = fb * steps;  // z = f·b·8 / k for a disparity of k/8 pixels
  detail::NoiseGenerator rng(seed, frame, kDisparityStream);
  for (std::size_t p = 0; p < n; ++p) {
    const float d0 = out[p];
    if (d0 <= 0.0F || drop[p] != 0) {
      out[p] = 0.0F;
      continue;
    }
    const float d = d0 + sigma_d * normal[static_cast<std::size_t>(rng.next() >> 52)];
    // NOLINTNEXTLINE(bugprone-incorrect-roundings): d > 0 here; half up is the rounding meant.
    const int k = static_cast<int>(d * steps + 0.5F);
    out[p] = k > 0 ? step_depth / static_cast<float>(k) : 0.0F;
  }
}

}  // namespace detail

}  // namespace handtrack::synth
