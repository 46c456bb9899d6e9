// SkinDetector: the chrominance lookup table, its training, persistence and the per-pixel
// classification with hysteresis (include/handtrack/skin_detector.hpp).
#include <handtrack/errors.hpp>
#include <handtrack/skin_detector.hpp>

#include "core/option_error.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

namespace handtrack {

namespace {

using Json = nlohmann::json;

constexpr int kBins = SkinDetector::kBins;
constexpr std::size_t kTableSize = static_cast<std::size_t>(kBins) * kBins;

const float kDefaultTable[kTableSize] = {
#include "default_skin_model.inc"
};

// Chrominance of one BGR pixel as cv::cvtColor(BGR2YCrCb) defines it for 8-bit images, in
// 16.16 fixed point: Cr = 0.713 (R - Y) + 128, Cb = 0.564 (B - Y) + 128 with
// Y = 0.299 R + 0.587 G + 0.114 B, rounded and clamped to [0, 255]. Linear in R, G, B, so three
// small tables per output give it with adds only.
struct ChromaTables {
  int cr[3][256]{};  // [channel B, G, R][value]
  int cb[3][256]{};
  ChromaTables() {
    constexpr double kScale = 65536.0;
    const double wy[3] = {0.114, 0.587, 0.299};  // B, G, R weights of Y
    for (int v = 0; v < 256; ++v) {
      for (int c = 0; c < 3; ++c) {
        const double r_coef = (c == 2 ? 1.0 : 0.0) - wy[c];
        const double b_coef = (c == 0 ? 1.0 : 0.0) - wy[c];
        cr[c][v] = static_cast<int>(std::lround(0.713 * r_coef * v * kScale));
        cb[c][v] = static_cast<int>(std::lround(0.564 * b_coef * v * kScale));
      }
    }
  }
};

const ChromaTables& chromaTables() {
  static const ChromaTables tables;
  return tables;
}

inline int clampByte(int v) { return v < 0 ? 0 : (v > 255 ? 255 : v); }

// The (Cr, Cb) bin of a BGR pixel.
inline int binOf(const ChromaTables& t, const std::uint8_t* bgr) {
  constexpr int kHalf = 1 << 15;
  constexpr int kOffset = (128 << 16) + kHalf;
  const int cr = clampByte((t.cr[0][bgr[0]] + t.cr[1][bgr[1]] + t.cr[2][bgr[2]] + kOffset) >> 16);
  const int cb = clampByte((t.cb[0][bgr[0]] + t.cb[1][bgr[1]] + t.cb[2][bgr[2]] + kOffset) >> 16);
  return ((cr >> SkinDetector::kShift) << 6) | (cb >> SkinDetector::kShift);
}

void checkColorImage(const cv::Mat& bgr, const char* function) {
  if (bgr.empty()) throw InvalidArgument(std::string(function) + ": the colour image is empty");
  if (bgr.type() != CV_8UC3) {
    throw InvalidArgument(
        std::string(function) + ": the colour image must be 8UC3 (BGR), got OpenCV type " +
        std::to_string(bgr.type()) + " with " + std::to_string(bgr.channels()) + " channel(s)");
  }
}

void checkTable(const std::vector<float>& table, const std::string& where) {
  if (table.size() != kTableSize) {
    throw InvalidArgument(where + ": a skin model table needs " + std::to_string(kTableSize) +
                          " entries (" + std::to_string(kBins) + " x " + std::to_string(kBins) +
                          "), got " + std::to_string(table.size()));
  }
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (!(table[i] >= 0.0F && table[i] <= 1.0F)) {
      throw InvalidArgument(where + ": table entry " + std::to_string(i) +
                            " must be a probability in [0, 1], got " + std::to_string(table[i]));
    }
  }
}

// A separable Gaussian blur of a kBins × kBins histogram (zero outside).
void blurHistogram(std::vector<double>& h, double sigma_bins) {
  if (sigma_bins <= 0.0) return;
  const int radius = static_cast<int>(std::ceil(3.0 * sigma_bins));
  std::vector<double> kernel(static_cast<std::size_t>(2 * radius + 1));
  for (int i = -radius; i <= radius; ++i) {
    kernel[static_cast<std::size_t>(i + radius)] =
        std::exp(-0.5 * i * i / (sigma_bins * sigma_bins));
  }
  std::vector<double> tmp(h.size(), 0.0);
  for (int pass = 0; pass < 2; ++pass) {
    std::fill(tmp.begin(), tmp.end(), 0.0);
    for (int a = 0; a < kBins; ++a) {
      for (int b = 0; b < kBins; ++b) {
        double s = 0.0;
        for (int i = -radius; i <= radius; ++i) {
          const int bb = b + i;
          if (bb < 0 || bb >= kBins) continue;
          const std::size_t idx = pass == 0 ? static_cast<std::size_t>(a * kBins + bb)
                                            : static_cast<std::size_t>(bb * kBins + a);
          s += kernel[static_cast<std::size_t>(i + radius)] * h[idx];
        }
        tmp[pass == 0 ? static_cast<std::size_t>(a * kBins + b)
                      : static_cast<std::size_t>(b * kBins + a)] = s;
      }
    }
    h.swap(tmp);
  }
}

}  // namespace

void SkinThresholds::validate() const {
  if (!(low >= 0.0 && low <= 1.0) || !(high >= 0.0 && high <= 1.0) || !(low <= high)) {
    std::ostringstream got;
    got << "low " << low << ", high " << high;
    detail::throwBadOption("SkinThresholds", "low and high", "0 <= low <= high <= 1", got.str());
  }
}

SkinDetector::SkinDetector() : table_(kDefaultTable, kDefaultTable + kTableSize) {}

SkinDetector::SkinDetector(std::vector<float> table) : table_(std::move(table)) {
  checkTable(table_, "SkinDetector");
}

float SkinDetector::probabilityOfBgr(std::uint8_t b, std::uint8_t g, std::uint8_t r) const {
  const std::uint8_t bgr[3] = {b, g, r};
  return table_[static_cast<std::size_t>(binOf(chromaTables(), bgr))];
}

void SkinTrainOptions::validate() const {
  const auto fail = [](const char* field, double value, const char* need) {
    detail::failOption("SkinTrainOptions", field, need, value);
  };
  if (!(smoothing >= 0.0) || !std::isfinite(smoothing)) {
    fail("smoothing", smoothing, "finite and >= 0");
  }
  if (!(blur_bins >= 0.0) || !std::isfinite(blur_bins)) {
    fail("blur_bins", blur_bins, "finite and >= 0");
  }
  if (!(prior < 1.0) || !std::isfinite(prior)) fail("prior", prior, "finite and < 1");
}

SkinDetector SkinDetector::train(const std::vector<cv::Mat>& images,
                                 const std::vector<cv::Mat>& masks,
                                 const SkinTrainOptions& options) {
  if (images.empty() || images.size() != masks.size()) {
    throw InvalidArgument(
        "SkinDetector::train: needs as many masks as images and at least one, "
        "got " +
        std::to_string(images.size()) + " images and " + std::to_string(masks.size()) + " masks");
  }
  options.validate();
  const ChromaTables& t = chromaTables();
  std::vector<double> skin(kTableSize, 0.0), other(kTableSize, 0.0);
  double skin_count = 0.0, other_count = 0.0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string where = "SkinDetector::train: image " + std::to_string(i);
    if (images[i].empty() || images[i].type() != CV_8UC3) {
      throw InvalidArgument(where + " must be a non-empty 8UC3 BGR image");
    }
    if (masks[i].type() != CV_8UC1 || masks[i].size() != images[i].size()) {
      throw InvalidArgument(
          where + ": its mask must be 8UC1 of the image's size (" + std::to_string(images[i].cols) +
          "x" + std::to_string(images[i].rows) + "), got " + std::to_string(masks[i].cols) + "x" +
          std::to_string(masks[i].rows) + " of type " + std::to_string(masks[i].type()));
    }
    for (int y = 0; y < images[i].rows; ++y) {
      const std::uint8_t* px = images[i].ptr<std::uint8_t>(y);
      const std::uint8_t* m = masks[i].ptr<std::uint8_t>(y);
      for (int x = 0; x < images[i].cols; ++x, px += 3) {
        const auto bin = static_cast<std::size_t>(binOf(t, px));
        if (m[x] != 0) {
          skin[bin] += 1.0;
          skin_count += 1.0;
        } else {
          other[bin] += 1.0;
          other_count += 1.0;
        }
      }
    }
  }
  if (skin_count == 0.0 || other_count == 0.0) {
    throw InvalidArgument("SkinDetector::train: the masks mark " +
                          std::to_string(static_cast<long long>(skin_count)) + " skin and " +
                          std::to_string(static_cast<long long>(other_count)) +
                          " non-skin pixels; both classes are needed");
  }
  const double prior =
      options.prior > 0.0 ? options.prior : skin_count / (skin_count + other_count);
  blurHistogram(skin, options.blur_bins);
  blurHistogram(other, options.blur_bins);
  double skin_total = 0.0, other_total = 0.0;
  for (std::size_t b = 0; b < kTableSize; ++b) {
    skin[b] += options.smoothing;
    other[b] += options.smoothing;
    skin_total += skin[b];
    other_total += other[b];
  }
  std::vector<float> table(kTableSize);
  for (std::size_t b = 0; b < kTableSize; ++b) {
    const double s = skin[b] / skin_total * prior;
    const double o = other[b] / other_total * (1.0 - prior);
    table[b] = s + o > 0.0 ? static_cast<float>(s / (s + o)) : 0.0F;
  }
  return SkinDetector(std::move(table));
}

void SkinDetector::save(const std::string& path) const {
  Json j;
  j["format"] = "handtrack-skin-model";
  j["version"] = 1;
  j["bins"] = kBins;
  j["table"] = table_;
  std::ofstream out(path);
  if (!out) throw RuntimeError("SkinDetector::save: cannot open '" + path + "' for writing");
  out << j.dump() << '\n';
  out.close();
  if (!out) throw RuntimeError("SkinDetector::save: error writing '" + path + "'");
}

SkinDetector SkinDetector::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RuntimeError("SkinDetector::load: cannot open '" + path + "'");
  Json j;
  try {
    in >> j;
  } catch (const Json::exception& e) {
    throw InvalidArgument("SkinDetector::load: '" + path + "' is not valid JSON: " + e.what());
  }
  const std::string where = "SkinDetector::load: '" + path + "'";
  if (!j.is_object() || !j.contains("format") || j["format"] != "handtrack-skin-model") {
    throw InvalidArgument(where +
                          " is not a handtrack-skin-model file (no \"format\": "
                          "\"handtrack-skin-model\")");
  }
  const auto field = [&j](const char* key) { return j.contains(key) ? j[key].dump() : "none"; };
  if (field("version") != "1" || field("bins") != std::to_string(kBins)) {
    throw InvalidArgument(where + ": need version 1 and " + std::to_string(kBins) +
                          " bins, got version " + field("version") + ", bins " + field("bins"));
  }
  if (!j.contains("table") || !j["table"].is_array()) {
    throw InvalidArgument(where + ": no \"table\" array");
  }
  std::vector<float> table;
  table.reserve(kTableSize);
  for (const Json& v : j["table"]) {
    if (!v.is_number()) throw InvalidArgument(where + ": the table holds a non-number " + v.dump());
    table.push_back(v.get<float>());
  }
  checkTable(table, where);
  return SkinDetector(std::move(table));
}

void SkinDetector::classify(const cv::Mat& bgr, const SkinThresholds& thresholds,
                            cv::Mat& classes_out) const {
  checkColorImage(bgr, "SkinDetector");
  thresholds.validate();
  std::uint8_t cls[kTableSize];
  for (std::size_t b = 0; b < kTableSize; ++b) {
    const double p = static_cast<double>(table_[b]);
    cls[b] = p >= thresholds.high && p > 0.0 ? 2 : (p >= thresholds.low && p > 0.0 ? 1 : 0);
  }
  classes_out.create(bgr.rows, bgr.cols, CV_8UC1);
  const ChromaTables& t = chromaTables();
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* out = classes_out.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, px += 3) out[x] = cls[binOf(t, px)];
  }
}

void SkinDetector::probabilityMap(const cv::Mat& bgr, cv::Mat& probability_out) const {
  checkColorImage(bgr, "SkinDetector::probabilityMap");
  std::uint8_t quantised[kTableSize];
  for (std::size_t b = 0; b < kTableSize; ++b) {
    quantised[b] = static_cast<std::uint8_t>(std::lround(255.0 * static_cast<double>(table_[b])));
  }
  probability_out.create(bgr.rows, bgr.cols, CV_8UC1);
  const ChromaTables& t = chromaTables();
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* out = probability_out.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, px += 3) out[x] = quantised[binOf(t, px)];
  }
}

void SkinDetector::detect(const cv::Mat& bgr, cv::Mat& mask_out,
                          const SkinThresholds& thresholds) const {
  cv::Mat classes, labels;
  classify(bgr, thresholds, classes);
  // Candidates are the non-zero classes; the components holding a seed (2) are skin.
  const int count = cv::connectedComponents(classes, labels, 8, CV_32S);
  std::vector<std::uint8_t> seeded(static_cast<std::size_t>(count), 0);
  for (int y = 0; y < classes.rows; ++y) {
    const std::uint8_t* c = classes.ptr<std::uint8_t>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < classes.cols; ++x) {
      if (c[x] == 2) seeded[static_cast<std::size_t>(l[x])] = 1;
    }
  }
  mask_out.create(bgr.rows, bgr.cols, CV_8UC1);
  for (int y = 0; y < classes.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* m = mask_out.ptr<std::uint8_t>(y);
    for (int x = 0; x < classes.cols; ++x) {
      m[x] = l[x] != 0 && seeded[static_cast<std::size_t>(l[x])] != 0 ? 1 : 0;
    }
  }
}

}  // namespace handtrack
