// SkinDetector: skin classification accuracy on generated images, the hysteresis classes,
// training (and its options) and persistence, bad input.
#include <gtest/gtest.h>

#include <handtrack/errors.hpp>
#include <handtrack/skin_detector.hpp>

#include "support/test_support.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>

#include <opencv2/imgproc.hpp>

namespace handtrack {
namespace {

// Camera-measured skin tones from light to dark (RGB hex), the classic five-tone palette plus
// photographs' skin swatches.
const char* const kSkinTones[] = {"ffdbac", "f1c27d", "e0ac69", "c68642", "8d5524", "e8beac",
                                  "d19f8c", "b57a66", "a05a43", "7d4330", "c58c85", "a1665e"};
// Backgrounds whose chrominance is not skin's: greys, blues, greens, purples, saturated red
// and yellow (wood, beige and brown are skin-like in chrominance and excluded; see
// docs/observation.md).
const cv::Vec3b kBackgrounds[] = {{128, 128, 128}, {30, 30, 30},   {235, 235, 235}, {200, 60, 40},
                                  {40, 160, 0},    {160, 40, 120}, {0, 0, 255},     {0, 255, 255},
                                  {90, 200, 90},   {220, 150, 60}};

cv::Vec3b hexBgr(const char* hex, double k) {
  unsigned r = 0, g = 0, b = 0;
  std::sscanf(hex, "%02x%02x%02x", &r, &g, &b);
  auto q = [k](unsigned v) { return cv::saturate_cast<std::uint8_t>(v * k); };
  return {q(b), q(g), q(r)};
}

// An image with a background of one colour (plus noise) and a few skin-coloured ellipses of one
// tone under a brightness gradient; mask = where the ellipses are.
void skinScene(std::mt19937& rng, int tone, int background, cv::Mat& image, cv::Mat& mask) {
  image.create(240, 320, CV_8UC3);
  mask = cv::Mat::zeros(240, 320, CV_8UC1);
  image.setTo(kBackgrounds[background]);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int e = 0; e < 3; ++e) {
    const cv::Point c(static_cast<int>(40 + 240 * u(rng)), static_cast<int>(40 + 160 * u(rng)));
    const cv::Size axes(static_cast<int>(15 + 30 * u(rng)), static_cast<int>(15 + 30 * u(rng)));
    cv::ellipse(mask, c, axes, 360 * u(rng), 0, 360, cv::Scalar(1), cv::FILLED);
  }
  // Brightness from 0.5–0.7 to 1.0 across the image (a dim side and a lit side), sensor noise
  // of σ = 5 levels per channel.
  const double k0 = 0.5 + 0.2 * u(rng);
  std::normal_distribution<double> noise(0.0, 5.0);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      cv::Vec3b& px = image.at<cv::Vec3b>(y, x);
      if (mask.at<std::uint8_t>(y, x) != 0)
        px = hexBgr(kSkinTones[tone], k0 + (1.0 - k0) * x / 319.0);
      for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<std::uint8_t>(px[c] + noise(rng));
    }
  }
}

TEST(SkinDetector, DefaultModelFindsVariedSkinTonesUnderVariedBrightness) {
  const SkinDetector detector;
  std::mt19937 rng(7);
  std::int64_t tp = 0, fp = 0, fn = 0;
  cv::Mat image, truth, detected;
  for (int tone = 0; tone < static_cast<int>(std::size(kSkinTones)); ++tone) {
    std::int64_t tone_tp = 0, tone_fn = 0;
    for (int bg = 0; bg < static_cast<int>(std::size(kBackgrounds)); ++bg) {
      skinScene(rng, tone, bg, image, truth);
      detector.detect(image, detected);
      for (int y = 0; y < image.rows; ++y) {
        for (int x = 0; x < image.cols; ++x) {
          const bool t = truth.at<std::uint8_t>(y, x) != 0;
          const bool d = detected.at<std::uint8_t>(y, x) != 0;
          tp += t && d;
          fp += !t && d;
          fn += t && !d;
          tone_tp += t && d;
          tone_fn += t && !d;
        }
      }
    }
    EXPECT_GE(static_cast<double>(tone_tp) / static_cast<double>(tone_tp + tone_fn), 0.9)
        << "tone " << kSkinTones[tone];
  }
  const double precision = static_cast<double>(tp) / static_cast<double>(tp + fp);
  const double recall = static_cast<double>(tp) / static_cast<double>(tp + fn);
  std::printf("default skin model: precision %.4f, recall %.4f\n", precision, recall);
  EXPECT_GE(precision, 0.95);
  EXPECT_GE(recall, 0.95);
}

// The (Cr, Cb) bin of a BGR colour as OpenCV's YCrCb conversion computes it.
std::size_t binOf(const cv::Vec3b& bgr) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), ycrcb;
  cv::cvtColor(px, ycrcb, cv::COLOR_BGR2YCrCb);
  const cv::Vec3b v = ycrcb.at<cv::Vec3b>(0, 0);
  return static_cast<std::size_t>((v[1] >> SkinDetector::kShift) * SkinDetector::kBins +
                                  (v[2] >> SkinDetector::kShift));
}

TEST(SkinDetector, HysteresisGrowsSeedsOnlyIntoConnectedCandidates) {
  // A table that is 0 everywhere but 0.3 for the field's colour and 0.9 for the seed's: with
  // thresholds (high 0.5, low 0.2) the field is a candidate, the seed a seed.
  const cv::Vec3b field(100, 150, 200), seed(60, 120, 230), wall(255, 0, 0);
  ASSERT_NE(binOf(field), binOf(seed));
  std::vector<float> table(SkinDetector::kBins * SkinDetector::kBins, 0.0F);
  table[binOf(field)] = 0.3F;
  table[binOf(seed)] = 0.9F;
  const SkinDetector detector(table);
  ASSERT_EQ(detector.probabilityOfBgr(field[0], field[1], field[2]), 0.3F);
  ASSERT_EQ(detector.probabilityOfBgr(seed[0], seed[1], seed[2]), 0.9F);
  ASSERT_EQ(detector.probabilityOfBgr(wall[0], wall[1], wall[2]), 0.0F);

  // Two fields of candidates split by a wall; no seed: nothing is skin.
  cv::Mat scene(30, 61, CV_8UC3, cv::Scalar(field[0], field[1], field[2])), mask;
  scene.col(30).setTo(cv::Scalar(wall[0], wall[1], wall[2]));
  const SkinThresholds thresholds{0.5, 0.2};
  detector.detect(scene, mask, thresholds);
  EXPECT_EQ(cv::countNonZero(mask), 0);
  // One seed in the left field: the whole left field (30 × 30) and nothing else.
  scene.at<cv::Vec3b>(5, 5) = seed;
  detector.detect(scene, mask, thresholds);
  EXPECT_EQ(cv::countNonZero(mask), 30 * 30);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 30, 30))), 30 * 30);
  // With low above the field's probability only the seed itself remains.
  detector.detect(scene, mask, {0.5, 0.4});
  EXPECT_EQ(cv::countNonZero(mask), 1);
}

TEST(SkinDetector, TrainedModelRoundTripsThroughSaveAndLoad) {
  std::mt19937 rng(3);
  std::vector<cv::Mat> images, masks;
  for (int i = 0; i < 4; ++i) {
    cv::Mat image, mask;
    skinScene(rng, i % 5, i % 4, image, mask);
    images.push_back(image);
    masks.push_back(mask);
  }
  const SkinDetector trained = SkinDetector::train(images, masks);
  const std::string path =
      (std::filesystem::temp_directory_path() / "handtrack_skin_model_test.json").string();
  trained.save(path);
  const SkinDetector loaded = SkinDetector::load(path);
  EXPECT_EQ(loaded.table(), trained.table());
  cv::Mat a, b, image, mask;
  skinScene(rng, 2, 5, image, mask);
  trained.detect(image, a);
  loaded.detect(image, b);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  // The trained model finds the tones it was trained on.
  EXPECT_GT(cv::countNonZero(a & mask), 0.9 * cv::countNonZero(mask));
  std::filesystem::remove(path);
}

TEST(SkinDetector, BadInputGivesClearErrors) {
  const SkinDetector detector;
  cv::Mat mask;
  EXPECT_THROW(detector.detect(cv::Mat(), mask), InvalidArgument);
  EXPECT_THROW(detector.detect(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), mask), InvalidArgument);
  EXPECT_THROW(detector.detect(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0)), mask, {0.2, 0.5}),
               InvalidArgument);
  EXPECT_THROW(SkinDetector(std::vector<float>(10, 0.5F)), InvalidArgument);
  EXPECT_THROW(SkinDetector(std::vector<float>(4096, 1.5F)), InvalidArgument);
  EXPECT_THROW(SkinDetector::load("/nonexistent/model.json"), RuntimeError);
  const std::string path =
      (std::filesystem::temp_directory_path() / "handtrack_skin_model_bad.json").string();
  std::ofstream(path) << "{\"format\": \"something-else\"}";
  try {
    SkinDetector::load(path);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::ofstream(path) << "{not json";
  EXPECT_THROW(SkinDetector::load(path), InvalidArgument);
  std::filesystem::remove(path);
  cv::Mat image(4, 4, CV_8UC3), wrong(5, 4, CV_8UC1);
  EXPECT_THROW(SkinDetector::train({image}, {wrong}), InvalidArgument);
  EXPECT_THROW(SkinDetector::train({image}, {cv::Mat::zeros(4, 4, CV_8UC1)}), InvalidArgument);
}

TEST(SkinDetector, ClassifyGivesTheHysteresisClassesThatDetectGrowsFrom) {
  std::mt19937 rng(7);
  cv::Mat image, mask;
  skinScene(rng, 2, 0, image, mask);
  const SkinDetector detector;
  const SkinThresholds thresholds;
  cv::Mat classes, detected;
  detector.classify(image, thresholds, classes);
  detector.detect(image, detected, thresholds);
  ASSERT_EQ(classes.type(), CV_8UC1);
  ASSERT_EQ(classes.size(), image.size());
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b px = image.at<cv::Vec3b>(y, x);
      const double p = static_cast<double>(detector.probabilityOfBgr(px[0], px[1], px[2]));
      const int expected =
          p >= thresholds.high && p > 0.0 ? 2 : (p >= thresholds.low && p > 0.0 ? 1 : 0);
      ASSERT_EQ(classes.at<std::uint8_t>(y, x), expected) << x << ", " << y;
      // Every detected pixel is a candidate, every seed is detected.
      if (detected.at<std::uint8_t>(y, x) != 0) {
        ASSERT_NE(expected, 0);
      }
      if (expected == 2) {
        ASSERT_NE(detected.at<std::uint8_t>(y, x), 0);
      }
    }
  }
  EXPECT_THROW(detector.classify(cv::Mat(), thresholds, classes), InvalidArgument);
  EXPECT_THROW(detector.classify(image, {0.2, 0.5}, classes), InvalidArgument);
}

TEST(SkinDetector, TrainOptionsValidateNamesTheBadField) {
  EXPECT_NO_THROW(SkinTrainOptions{}.validate());
  const auto expectField = [](const SkinTrainOptions& o, const std::string& field,
                              const std::string& value) {
    try {
      o.validate();
      FAIL() << "expected InvalidArgument for " << field;
    } catch (const InvalidArgument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("SkinTrainOptions::" + field), std::string::npos) << what;
      EXPECT_NE(what.find("got " + value), std::string::npos) << what;
    }
  };
  SkinTrainOptions o;
  o.smoothing = -1.0;
  expectField(o, "smoothing", "-1");
  o = {};
  o.blur_bins = std::numeric_limits<double>::infinity();
  expectField(o, "blur_bins", "inf");
  o = {};
  o.prior = 1.0;
  expectField(o, "prior", "1");
  o = {};
  o.prior = std::numeric_limits<double>::quiet_NaN();
  expectField(o, "prior", "nan");
  // train() validates them.
  std::mt19937 rng(3);
  cv::Mat image, mask;
  skinScene(rng, 0, 0, image, mask);
  SkinTrainOptions bad;
  bad.smoothing = -0.5;
  try {
    SkinDetector::train({image}, {mask}, bad);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("smoothing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handtrack
