#include <handtrack/errors.hpp>
#include <handtrack/hand_description.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

namespace handtrack {

namespace {

using Json = nlohmann::json;

constexpr const char* kFingerNames[kNumFingers] = {"thumb", "index", "middle", "ring", "pinky"};

// Segment lengths after Buchholz, Armstrong & Goldstein (1992), "Anthropometric data for
// describing the kinematics of the human hand", Ergonomics 35(3), Table 1: bone lengths as
// fractions of hand length, times a hand length of 185 mm (between the adult male and female
// medians of Greiner 1991, US Army hand anthropometry). See docs/model.md.
constexpr double kHandLength = 185.0;

FingerDescription finger(std::array<double, 3> base, std::array<double, 3> rest,
                         std::array<double, 3> length_fractions, std::array<double, 4> radii) {
  FingerDescription f;
  f.base = base;
  f.rest = rest;
  for (int i = 0; i < 3; ++i) {
    f.lengths[static_cast<std::size_t>(i)] =
        std::round(length_fractions[static_cast<std::size_t>(i)] * kHandLength * 10.0) / 10.0;
  }
  f.radii = radii;
  return f;
}

void setRange(PoseBounds& b, int index, double lo, double hi) {
  b.lower[index] = lo;
  b.upper[index] = hi;
}

void setFingerRanges(PoseBounds& b, Finger f, std::array<double, 2> base_flexion,
                     std::array<double, 2> abduction, std::array<double, 2> middle,
                     std::array<double, 2> distal) {
  setRange(b, HandPose::index(f, FingerAngle::kBaseFlexion), base_flexion[0], base_flexion[1]);
  setRange(b, HandPose::index(f, FingerAngle::kBaseAbduction), abduction[0], abduction[1]);
  setRange(b, HandPose::index(f, FingerAngle::kMiddleFlexion), middle[0], middle[1]);
  setRange(b, HandPose::index(f, FingerAngle::kDistalFlexion), distal[0], distal[1]);
}

[[noreturn]] void fail(const std::string& field, const std::string& problem) {
  throw InvalidArgument("HandDescription: field '" + field + "' " + problem);
}

// A field's name for a message: a literal, or a callable that builds it. validate() runs
// for every hypothesis of a calibration (a HandModel per shape tried), so names are built only
// when a check fails.
std::string fieldName(const char* name) { return name; }
template <typename F, typename = decltype(std::declval<const F&>()())>
std::string fieldName(const F& build) {
  return build();
}

// The message of a failed check, built out of line: the checks themselves stay a compare and a
// branch inlined into validate(), which does about 130 of them (before, each check was a call
// with a 500-byte stack frame for its ostringstream: 387 ns per validate(), twice per
// hypothesis of a calibration; BM_DescriptionValidate).
template <typename Name>
[[noreturn]] __attribute__((noinline, cold)) void failValue(const Name& field, const char* need,
                                                            double v) {
  std::ostringstream msg;
  msg << need << ", got " << v;
  fail(fieldName(field), msg.str());
}

template <typename Name>
inline void checkPositive(const Name& field, double v) {
  if (__builtin_expect(!std::isfinite(v) || v <= 0.0, 0))
    failValue(field, "must be finite and > 0", v);
}

template <typename Name>
inline void checkFinite(const Name& field, double v) {
  if (__builtin_expect(!std::isfinite(v), 0)) failValue(field, "must be finite", v);
}

// ---- JSON ------------------------------------------------------------------------------------

const Json& member(const Json& j, const std::string& key, const std::string& path) {
  if (!j.is_object()) fail(path, "must be a JSON object, got " + std::string(j.type_name()));
  auto it = j.find(key);
  if (it == j.end()) fail(path.empty() ? key : path + "." + key, "is missing");
  return *it;
}

double number(const Json& j, const std::string& key, const std::string& path) {
  const Json& v = member(j, key, path);
  const std::string name = path.empty() ? key : path + "." + key;
  if (!v.is_number()) fail(name, "must be a number, got " + std::string(v.type_name()));
  return v.get<double>();
}

template <std::size_t N>
std::array<double, N> numbers(const Json& j, const std::string& key, const std::string& path) {
  const Json& v = member(j, key, path);
  const std::string name = path.empty() ? key : path + "." + key;
  if (!v.is_array() || v.size() != N) {
    fail(name, "must be an array of " + std::to_string(N) + " numbers, got " + v.dump());
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    if (!v[i].is_number()) fail(name, "must hold numbers only, got " + v.dump());
    out[i] = v[i].get<double>();
  }
  return out;
}

Json toArray(const HandPose::Vector& v) {
  Json a = Json::array();
  for (int i = 0; i < HandPose::kNumParameters; ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

HandDescription HandDescription::defaultRight() {
  HandDescription d;
  d.handedness = Handedness::kRight;
  d.scale = 1.0;
  // Palm breadth 82 mm and thickness 28 mm: Greiner (1991) metacarpal breadth and hand
  // thickness at the metacarpals, midway between the male and female medians.
  d.palm.half_width = 41.0;
  d.palm.half_thickness = 14.0;
  d.palm.length = 60.0;
  d.palm.cap_length = 10.0;
  d.palm.wrist = {0.0, 40.0, 0.0};

  // Thumb: CMC on the radial, palmar side of the palm; rest orientation spreads it ~43° from
  // the palm's long axis, tilts it 20° out of the palm and rolls it 52° about its own axis so
  // that its flexion opposes it to the fingers.
  d.fingers[0] =
      finger({22.0, 24.0, -6.0}, {0.75, 0.35, 0.9}, {0.251, 0.196, 0.158}, {12.0, 10.0, 9.0, 8.0});
  // MCP joints spread across the knuckles; radii from finger breadths at the joints.
  d.fingers[1] =
      finger({25.0, -34.0, 0.0}, {0.0, 0.0, 0.0}, {0.265, 0.143, 0.097}, {9.5, 8.5, 7.5, 6.5});
  d.fingers[2] =
      finger({5.5, -36.0, 0.0}, {0.0, 0.0, 0.0}, {0.277, 0.170, 0.108}, {9.8, 8.8, 7.8, 6.8});
  d.fingers[3] =
      finger({-13.5, -33.0, 0.0}, {0.0, 0.0, 0.0}, {0.259, 0.165, 0.107}, {9.2, 8.3, 7.3, 6.4});
  d.fingers[4] =
      finger({-30.0, -27.0, 0.0}, {0.0, 0.0, 0.0}, {0.206, 0.117, 0.093}, {8.2, 7.3, 6.5, 5.8});

  PoseBounds& b = d.bounds;
  // Global position: anywhere a depth sensor sees a hand (mm, camera frame).
  setRange(b, HandPose::kPositionX, -2000.0, 2000.0);
  setRange(b, HandPose::kPositionY, -2000.0, 2000.0);
  setRange(b, HandPose::kPositionZ, 100.0, 5000.0);
  for (int i = HandPose::kQuaternionX; i <= HandPose::kQuaternionW; ++i) setRange(b, i, -1.0, 1.0);
  // Joint limits after the AAOS normal ranges of motion (Greene & Heckman 1994): MCP flexion
  // 90°, hyperextension limited to 20° here; PIP 0–100°; DIP 90° flexion, 10° extension.
  // Abduction is absolute (from the palm's long axis), ±20° around each finger's neutral
  // spread (index +0.10, middle 0, ring −0.10, pinky −0.22 rad).
  constexpr double kMcp[2] = {-0.35, 1.57};
  constexpr double kPip[2] = {0.0, 1.75};
  constexpr double kDip[2] = {-0.17, 1.57};
  setFingerRanges(b, Finger::kIndex, {kMcp[0], kMcp[1]}, {-0.25, 0.45}, {kPip[0], kPip[1]},
                  {kDip[0], kDip[1]});
  setFingerRanges(b, Finger::kMiddle, {kMcp[0], kMcp[1]}, {-0.35, 0.35}, {kPip[0], kPip[1]},
                  {kDip[0], kDip[1]});
  setFingerRanges(b, Finger::kRing, {kMcp[0], kMcp[1]}, {-0.45, 0.25}, {kPip[0], kPip[1]},
                  {kDip[0], kDip[1]});
  setFingerRanges(b, Finger::kPinky, {kMcp[0], kMcp[1]}, {-0.57, 0.13}, {kPip[0], kPip[1]},
                  {kDip[0], kDip[1]});
  // Thumb (AAOS: MCP flexion 50°, widened to 57° here because the model's two CMC angles do
  // not capture all of the thumb's base motion; IP flexion 80° and 20° hyperextension; CMC
  // ranges narrowed about the rest orientation above).
  setFingerRanges(b, Finger::kThumb, {-0.35, 0.87}, {-0.35, 0.7}, {-0.17, 1.0}, {-0.35, 1.4});
  return d;
}

HandDescription HandDescription::defaultLeft() {
  HandDescription d = defaultRight();
  d.handedness = Handedness::kLeft;
  return d;
}

void HandDescription::validate() const {
  if (handedness != Handedness::kRight && handedness != Handedness::kLeft) {
    fail("handedness",
         "must be right or left, got " + std::to_string(static_cast<int>(handedness)));
  }
  checkPositive("scale", scale);
  checkPositive("palm.half_width", palm.half_width);
  checkPositive("palm.half_thickness", palm.half_thickness);
  checkPositive("palm.length", palm.length);
  checkPositive("palm.cap_length", palm.cap_length);
  for (int i = 0; i < 3; ++i) checkFinite("palm.wrist", palm.wrist[static_cast<std::size_t>(i)]);
  for (int f = 0; f < kNumFingers; ++f) {
    const FingerDescription& fd = fingers[static_cast<std::size_t>(f)];
    auto name = [f](const char* what) {
      return [f, what] { return std::string("fingers.") + kFingerNames[f] + what; };
    };
    for (double v : fd.base) checkFinite(name(".base"), v);
    for (double v : fd.rest) checkFinite(name(".rest"), v);
    for (double v : fd.lengths) checkPositive(name(".lengths"), v);
    for (double v : fd.radii) checkPositive(name(".radii"), v);
  }
  for (int i = 0; i < HandPose::kNumParameters; ++i) {
    auto name = [i](const char* what) {
      return [i, what] { return "bounds." + HandPose::parameterName(i) + what; };
    };
    checkFinite(name(".lower"), bounds.lower[i]);
    checkFinite(name(".upper"), bounds.upper[i]);
    if (!(bounds.lower[i] <= bounds.upper[i])) {
      std::ostringstream msg;
      msg << "must have lower <= upper, got [" << bounds.lower[i] << ", " << bounds.upper[i] << "]";
      fail(name("")(), msg.str());
    }
  }
  for (int i = HandPose::kQuaternionX; i <= HandPose::kQuaternionW; ++i) {
    if (bounds.lower[i] < -1.0 || bounds.upper[i] > 1.0) {
      fail("bounds." + HandPose::parameterName(i), "must lie within [-1, 1]");
    }
  }
}

std::string HandDescription::toJson() const {
  Json j;
  j["format"] = "handtrack.hand_description";
  j["version"] = 1;
  j["handedness"] = handedness == Handedness::kLeft ? "left" : "right";
  j["scale"] = scale;
  j["palm"] = {{"half_width", palm.half_width},
               {"half_thickness", palm.half_thickness},
               {"length", palm.length},
               {"cap_length", palm.cap_length},
               {"wrist", palm.wrist}};
  Json fs = Json::object();
  for (int f = 0; f < kNumFingers; ++f) {
    const FingerDescription& fd = fingers[static_cast<std::size_t>(f)];
    fs[kFingerNames[f]] = {
        {"base", fd.base}, {"rest", fd.rest}, {"lengths", fd.lengths}, {"radii", fd.radii}};
  }
  j["fingers"] = fs;
  Json names = Json::array();
  for (int i = 0; i < HandPose::kNumParameters; ++i) names.push_back(HandPose::parameterName(i));
  j["bounds"] = {
      {"parameters", names}, {"lower", toArray(bounds.lower)}, {"upper", toArray(bounds.upper)}};
  return j.dump(2);
}

HandDescription HandDescription::fromJson(const std::string& text) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for a number like 1e400
    throw InvalidArgument(std::string("HandDescription::fromJson: malformed JSON: ") + e.what());
  }
  if (!j.is_object()) {
    throw InvalidArgument("HandDescription::fromJson: expected a JSON object, got " +
                          std::string(j.type_name()));
  }
  HandDescription d;
  const Json& hand = member(j, "handedness", "");
  if (hand == "right") {
    d.handedness = Handedness::kRight;
  } else if (hand == "left") {
    d.handedness = Handedness::kLeft;
  } else {
    fail("handedness", "must be \"right\" or \"left\", got " + hand.dump());
  }
  d.scale = number(j, "scale", "");
  const Json& palm = member(j, "palm", "");
  d.palm.half_width = number(palm, "half_width", "palm");
  d.palm.half_thickness = number(palm, "half_thickness", "palm");
  d.palm.length = number(palm, "length", "palm");
  d.palm.cap_length = number(palm, "cap_length", "palm");
  d.palm.wrist = numbers<3>(palm, "wrist", "palm");
  const Json& fingers = member(j, "fingers", "");
  for (int f = 0; f < kNumFingers; ++f) {
    const std::string path = std::string("fingers.") + kFingerNames[f];
    const Json& fj = member(fingers, kFingerNames[f], "fingers");
    FingerDescription& fd = d.fingers[static_cast<std::size_t>(f)];
    fd.base = numbers<3>(fj, "base", path);
    fd.rest = numbers<3>(fj, "rest", path);
    fd.lengths = numbers<3>(fj, "lengths", path);
    fd.radii = numbers<4>(fj, "radii", path);
  }
  const Json& bounds = member(j, "bounds", "");
  const auto lower = numbers<HandPose::kNumParameters>(bounds, "lower", "bounds");
  const auto upper = numbers<HandPose::kNumParameters>(bounds, "upper", "bounds");
  for (int i = 0; i < HandPose::kNumParameters; ++i) {
    d.bounds.lower[i] = lower[static_cast<std::size_t>(i)];
    d.bounds.upper[i] = upper[static_cast<std::size_t>(i)];
  }
  return d;
}

HandDescription HandDescription::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw RuntimeError("HandDescription::load: cannot open '" + path +
                       "' for reading; check that the file exists and is readable");
  }
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return fromJson(text.str());
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(e.what()) + " (in '" + path + "')");
  }
}

void HandDescription::save(const std::string& path) const {
  std::ofstream out(path);
  if (!out) {
    throw RuntimeError("HandDescription::save: cannot open '" + path +
                       "' for writing; check that the folder exists and is writable");
  }
  out << toJson() << '\n';
  out.flush();
  if (!out) throw RuntimeError("HandDescription::save: writing '" + path + "' failed");
}

bool operator==(const HandDescription& a, const HandDescription& b) {
  auto sameFinger = [](const FingerDescription& x, const FingerDescription& y) {
    return x.base == y.base && x.rest == y.rest && x.lengths == y.lengths && x.radii == y.radii;
  };
  for (int f = 0; f < kNumFingers; ++f) {
    if (!sameFinger(a.fingers[static_cast<std::size_t>(f)], b.fingers[static_cast<std::size_t>(f)]))
      return false;
  }
  return a.handedness == b.handedness && a.scale == b.scale &&
         a.palm.half_width == b.palm.half_width && a.palm.half_thickness == b.palm.half_thickness &&
         a.palm.length == b.palm.length && a.palm.cap_length == b.palm.cap_length &&
         a.palm.wrist == b.palm.wrist && a.bounds.lower == b.bounds.lower &&
         a.bounds.upper == b.bounds.upper;
}

}  // namespace handtrack
