// ObservationBuilder and its segmenters (HandSegmenter): blob selection, dilation, depth window,
// ROI, bad input, the synthetic sequence end to end through builder and objective, and a
// caller's segmenter. SkinDetector's tests are in test_skin_detector.cpp.
#include <gtest/gtest.h>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/objective.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/skin_detector.hpp>
#include <handtrack/synth/sequence.hpp>

#include "support/test_support.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <opencv2/imgproc.hpp>

namespace handtrack {
namespace {

// ---- ObservationBuilder ---------------------------------------------------------------------

constexpr int kSmallW = 160;
constexpr int kSmallH = 120;

// The builder tests' own 160×120 camera (not test::smallCamera(), the renderer scenes').
CameraIntrinsics builderCamera() {
  return CameraIntrinsics{150.0, 150.0, 79.5, 59.5, kSmallW, kSmallH};
}

// The paper's segmentation (the tests below are of its steps).
ObservationBuilderOptions skinMethod() {
  ObservationBuilderOptions o;
  o.method = SegmentationMethod::kSkin;
  return o;
}

// A synthetic frame's images as a camera gives them (views, no copies): its colour, and its
// scene depth (the hand-only sequence's scene depth is its observation's depth).
cv::Mat colorOf(const synth::SyntheticFrame& f) {
  const CameraIntrinsics& c = f.observation.camera;
  return cv::Mat(c.height, c.width, CV_8UC3, const_cast<std::uint8_t*>(f.color_bgr.data()));
}
cv::Mat sceneDepthOf(const synth::SyntheticFrame& f) {
  const CameraIntrinsics& c = f.observation.camera;
  return cv::Mat(c.height, c.width, CV_32FC1, const_cast<float*>(f.scene_depth.data()));
}

// Draws a skin disc of radius r at (x, y) with depth z (mm) into colour + 16-bit depth.
void drawDisc(cv::Mat& color, cv::Mat& depth, cv::Point centre, int radius, std::uint16_t z) {
  cv::circle(color, centre, radius, cv::Scalar(105, 150, 210), cv::FILLED);  // BGR skin
  cv::circle(depth, centre, radius, cv::Scalar(z), cv::FILLED);
}

// A caller's segmenter: every reading nearer than 700 mm is the hand, the ROI its box.
class NearerThan700 final : public HandSegmenter {
 public:
  std::unique_ptr<HandSegmenter> clone() const override {
    return std::make_unique<NearerThan700>();
  }
  SegmentationMethod method() const override { return SegmentationMethod::kDepth; }
  bool needsColor() const override { return false; }
  bool usesColor() const override { return false; }
  void segment(const SegmentationFrame& frame, Observation& out, BuildReport& report) override {
    const CameraIntrinsics& c = frame.camera;
    out.camera = c;
    out.depth.assign(static_cast<std::size_t>(c.width * c.height), 0.0F);
    out.skin.assign(out.depth.size(), 0);
    cv::compare(frame.depth_mm, 700.0, region_, cv::CMP_LT);
    region_ &= frame.depth_mm > 0.0;
    region_ /= 255;
    const cv::Rect box = cv::boundingRect(region_);
    for (int y = 0; y < c.height; ++y) {
      for (int x = 0; x < c.width; ++x) {
        if (region_.at<std::uint8_t>(y, x) == 0) continue;
        const std::size_t p = static_cast<std::size_t>(y * c.width + x);
        out.depth[p] = frame.depth_mm.at<float>(y, x);
        out.skin[p] = 1;
        ++report.depth_pixels;
      }
    }
    out.roi = {box.x, box.y, box.width, box.height};
    report.hand_found = report.depth_pixels > 0;
    report.roi = out.roi;
    ++calls;
  }
  const cv::Mat& skinMask() const override { return empty_; }
  const cv::Mat& region() const override { return region_; }
  const cv::Mat& keptRegion() const override { return region_; }

  int calls = 0;

 private:
  cv::Mat region_, empty_;
};

TEST(ObservationBuilder, BuiltInSegmentersAreTheMethodsAndACallersSegmenterRuns) {
  cv::Mat color(kSmallH, kSmallW, CV_8UC3, cv::Scalar(200, 60, 40));
  cv::Mat depth(kSmallH, kSmallW, CV_16UC1, cv::Scalar(900));
  drawDisc(color, depth, {50, 60}, 20, 500);
  drawDisc(color, depth, {130, 30}, 8, 520);
  // The enum's method and createHandSegmenter's give the same observation and report.
  for (const SegmentationMethod m :
       {SegmentationMethod::kSkin, SegmentationMethod::kDepth, SegmentationMethod::kCombined}) {
    SCOPED_TRACE(toString(m));
    ObservationBuilderOptions o;
    o.method = m;
    ObservationBuilder by_enum(o);
    ObservationBuilder by_factory(o, createHandSegmenter(m, o));
    EXPECT_EQ(by_enum.segmenter().method(), m);
    BuildReport ra, rb;
    const Observation a = by_enum.build(color, depth, builderCamera(), {}, &ra);
    const Observation b = by_factory.build(color, depth, builderCamera(), {}, &rb);
    EXPECT_EQ(a.depth, b.depth);
    EXPECT_EQ(a.skin, b.skin);
    EXPECT_EQ(a.roi.x, b.roi.x);
    EXPECT_EQ(a.roi.width, b.roi.width);
    EXPECT_EQ(ra.hand_found, rb.hand_found);
    EXPECT_EQ(ra.depth_pixels, rb.depth_pixels);
    EXPECT_EQ(ra.method, m);
    // A copy segments alike, with its own buffers.
    ObservationBuilder copy(by_enum);
    const Observation c = copy.build(color, depth, builderCamera());
    EXPECT_EQ(c.depth, a.depth);
    EXPECT_NE(copy.lastBlob().data, by_enum.lastBlob().data);
  }
  auto mine = std::make_unique<NearerThan700>();
  NearerThan700* raw = mine.get();
  ObservationBuilder builder(ObservationBuilderOptions{}, std::move(mine));
  BuildReport report;
  // No colour needed: the segmenter says so.
  const Observation obs = builder.build(cv::Mat(), depth, builderCamera(), {}, &report);
  EXPECT_EQ(raw->calls, 1);
  EXPECT_TRUE(report.hand_found);
  EXPECT_EQ(report.depth_pixels, cv::countNonZero(builder.lastBlob()));
  // Both discs (500 and 520 mm) and nothing of the 900 mm wall.
  EXPECT_EQ(obs.roi.x, 30);
  EXPECT_EQ(obs.roi.y, 22);
  EXPECT_EQ(obs.roi.x + obs.roi.width, 139);
  EXPECT_GT(report.depth_pixels, 0);
  EXPECT_EQ(&builder.lastDilatedBlob(), &raw->keptRegion());
  // A copy clones it.
  ObservationBuilder copy(builder);
  EXPECT_NE(&copy.segmenter(), &builder.segmenter());
  copy.build(cv::Mat(), depth, builderCamera());
  EXPECT_EQ(raw->calls, 1);
  EXPECT_THROW(ObservationBuilder(ObservationBuilderOptions{}, std::unique_ptr<HandSegmenter>()),
               InvalidArgument);
}

TEST(ObservationBuilder, KeepsTheLargestBlobDilatesItAndWindowsItsDepth) {
  cv::Mat color(kSmallH, kSmallW, CV_8UC3, cv::Scalar(200, 60, 40));
  cv::Mat depth(kSmallH, kSmallW, CV_16UC1, cv::Scalar(900));  // a wall at 900 mm behind everything
  drawDisc(color, depth, {50, 60}, 20, 500);                   // the hand: the largest blob
  drawDisc(color, depth, {130, 30}, 8, 520);                   // a smaller skin blob
  ObservationBuilder builder(skinMethod());
  BuildReport report;
  const Observation obs = builder.build(color, depth, builderCamera(), {}, &report);
  ASSERT_TRUE(report.hand_found);
  EXPECT_EQ(report.blobs, 2);
  EXPECT_NEAR(report.reference_depth_mm, 500.0, 1e-9);
  // o_s: exactly the big disc.
  cv::Mat disc = cv::Mat::zeros(kSmallH, kSmallW, CV_8UC1);
  cv::circle(disc, {50, 60}, 20, cv::Scalar(1), cv::FILLED);
  std::int64_t skin_mismatch = 0, depth_kept = 0;
  for (int y = 0; y < kSmallH; ++y) {
    for (int x = 0; x < kSmallW; ++x) {
      const std::size_t p = static_cast<std::size_t>(y * kSmallW + x);
      skin_mismatch += (obs.skin[p] != 0) != (disc.at<std::uint8_t>(y, x) != 0);
      // o_d: the disc's 500 mm readings only; the 900 mm wall inside the dilated ring is more
      // than 250 mm away, the small blob is not the largest.
      if (obs.depth[p] > 0.0F) {
        ++depth_kept;
        EXPECT_EQ(obs.depth[p], 500.0F);
        EXPECT_EQ(disc.at<std::uint8_t>(y, x), 1) << x << "," << y;
      }
    }
  }
  EXPECT_EQ(skin_mismatch, 0);
  EXPECT_EQ(depth_kept, cv::countNonZero(disc));
  EXPECT_EQ(report.blob_pixels, cv::countNonZero(disc));
  // Dilation by exactly 5 px: a pixel is in the dilated blob iff within 5 px of the disc.
  cv::Mat dist;
  cv::distanceTransform(1 - disc, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const cv::Mat& dilated = builder.lastDilatedBlob();
  std::int64_t wrong = 0;
  for (int y = 0; y < kSmallH; ++y) {
    for (int x = 0; x < kSmallW; ++x) {
      const bool inside = dist.at<float>(y, x) <= 5.0F + 1e-4F;
      wrong += inside != (dilated.at<std::uint8_t>(y, x) != 0);
    }
  }
  EXPECT_EQ(wrong, 0);
  // ROI: the disc's box grown by the margin.
  EXPECT_EQ(obs.roi, (RegionOfInterest{30 - 10, 40 - 10, 41 + 20, 41 + 20}));
  EXPECT_NEAR(report.centroid_mm.z(), 500.0, 1e-6);
}

TEST(ObservationBuilder, DepthWindowIsExactlyPlusMinus250mmAroundTheReference) {
  cv::Mat color(kSmallH, kSmallW, CV_8UC3, cv::Scalar(200, 60, 40));
  cv::Mat depth(kSmallH, kSmallW, CV_32FC1, cv::Scalar(0));
  cv::circle(color, {80, 60}, 30, cv::Scalar(105, 150, 210), cv::FILLED);
  // Five vertical bands of the disc at depths around a previous hand at 700 mm.
  const float bands[] = {449.0F, 450.0F, 700.0F, 950.0F, 951.0F};
  for (int y = 0; y < kSmallH; ++y) {
    for (int x = 50; x <= 110; ++x) depth.at<float>(y, x) = bands[std::min(4, (x - 50) / 13)];
  }
  ObservationBuilder builder(skinMethod());
  BuildReport report;
  const Observation obs =
      builder.build(color, depth, builderCamera(), Eigen::Vector3d(10.0, 0.0, 700.0), &report);
  ASSERT_TRUE(report.hand_found);
  EXPECT_EQ(report.reference_depth_mm, 700.0);
  for (std::size_t p = 0; p < obs.depth.size(); ++p) {
    if (obs.depth[p] > 0.0F) {
      EXPECT_GE(obs.depth[p], 450.0F);
      EXPECT_LE(obs.depth[p], 950.0F);
    }
  }
  std::set<float> kept(obs.depth.begin(), obs.depth.end());
  EXPECT_EQ(kept, (std::set<float>{0.0F, 450.0F, 700.0F, 950.0F}));
  // Skin pixels whose reading is outside the window are not o_s.
  for (int y = 0; y < kSmallH; ++y) {
    for (int x = 0; x < kSmallW; ++x) {
      const std::size_t p = static_cast<std::size_t>(y * kSmallW + x);
      const float d = depth.at<float>(y, x);
      if (d == 449.0F || d == 951.0F) {
        EXPECT_EQ(obs.skin[p], 0);
      }
    }
  }
  // A narrower window from the options.
  ObservationBuilderOptions narrow = skinMethod();
  narrow.depth_window_mm = 10.0;
  ObservationBuilder narrow_builder(narrow);
  const Observation n =
      narrow_builder.build(color, depth, builderCamera(), Eigen::Vector3d(0, 0, 700));
  std::set<float> kept_narrow(n.depth.begin(), n.depth.end());
  EXPECT_EQ(kept_narrow, (std::set<float>{0.0F, 700.0F}));
}

TEST(ObservationBuilder, CallerMaskReplacesSkinDetection) {
  cv::Mat mask = cv::Mat::zeros(kSmallH, kSmallW, CV_8UC1);
  cv::rectangle(mask, cv::Rect(40, 30, 30, 20), cv::Scalar(255), cv::FILLED);
  cv::Mat depth(kSmallH, kSmallW, CV_16UC1, cv::Scalar(600));
  ObservationBuilder builder(skinMethod());
  Observation obs;
  BuildReport report;
  builder.buildFromMask(mask, depth, builderCamera(), obs, {}, &report);
  ASSERT_TRUE(report.hand_found);
  EXPECT_EQ(report.blob_pixels, 600);
  EXPECT_EQ(std::count(obs.skin.begin(), obs.skin.end(), 1), 600);
  // o_d covers the dilated rectangle (the wall is at the hand's depth here).
  EXPECT_GT(report.depth_pixels, 600);
}

TEST(ObservationBuilder, FramesWithoutAHandGiveAnEmptyObservationNotAnError) {
  ObservationBuilder builder(skinMethod());
  BuildReport report;
  cv::Mat color(kSmallH, kSmallW, CV_8UC3, cv::Scalar(200, 60, 40));
  cv::Mat depth(kSmallH, kSmallW, CV_16UC1, cv::Scalar(800));
  Observation obs = builder.build(color, depth, builderCamera(), {}, &report);
  EXPECT_FALSE(report.hand_found);
  EXPECT_EQ(std::count(obs.skin.begin(), obs.skin.end(), 1), 0);
  EXPECT_EQ(std::count_if(obs.depth.begin(), obs.depth.end(), [](float d) { return d > 0; }), 0);
  EXPECT_EQ(obs.roi, (RegionOfInterest{0, 0, kSmallW, kSmallH}));
  EXPECT_NO_THROW(obs.validate());
  // A tiny blob is no hand either, nor a skin blob with no depth readings.
  cv::circle(color, {20, 20}, 2, cv::Scalar(105, 150, 210), cv::FILLED);
  obs = builder.build(color, depth, builderCamera(), {}, &report);
  EXPECT_FALSE(report.hand_found);
  EXPECT_GT(report.blob_pixels, 0);
  cv::circle(color, {80, 60}, 20, cv::Scalar(105, 150, 210), cv::FILLED);
  obs = builder.build(color, cv::Mat(kSmallH, kSmallW, CV_16UC1, cv::Scalar(0)), builderCamera(),
                      {}, &report);
  EXPECT_FALSE(report.hand_found);
  // A blob at the image border: found, and the ROI is clipped to the image.
  cv::Mat edge(kSmallH, kSmallW, CV_8UC3, cv::Scalar(200, 60, 40));
  cv::circle(edge, {0, 0}, 25, cv::Scalar(105, 150, 210), cv::FILLED);
  obs = builder.build(edge, depth, builderCamera(), {}, &report);
  EXPECT_TRUE(report.hand_found);
  EXPECT_EQ(obs.roi.x, 0);
  EXPECT_EQ(obs.roi.y, 0);
  EXPECT_NO_THROW(obs.validate());
}

TEST(ObservationBuilder, BadInputGivesClearErrors) {
  ObservationBuilder builder(skinMethod());
  const CameraIntrinsics cam = builderCamera();
  cv::Mat color(kSmallH, kSmallW, CV_8UC3, cv::Scalar(0)),
      depth(kSmallH, kSmallW, CV_16UC1, cv::Scalar(0));
  auto expectMessage = [](auto&& call, const std::string& needle) {
    try {
      call();
      ADD_FAILURE() << "expected InvalidArgument mentioning '" << needle << "'";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectMessage([&] { builder.build(cv::Mat(kSmallH, kSmallW + 1, CV_8UC3), depth, cam); },
                "161x120");
  expectMessage([&] { builder.build(color, cv::Mat(kSmallH, kSmallW, CV_8UC1), cam); }, "8-bit");
  expectMessage([&] { builder.build(cv::Mat(), depth, cam); }, "skin method needs a colour image");
  expectMessage([&] { builder.build(cv::Mat(kSmallH, kSmallW, CV_8UC1), depth, cam); }, "8UC3");
  cv::Mat nan_depth(kSmallH, kSmallW, CV_32FC1, cv::Scalar(0));
  nan_depth.at<float>(3, 4) = std::nanf("");
  expectMessage([&] { builder.build(color, nan_depth, cam); }, "(4, 3)");
  nan_depth.at<float>(3, 4) = -5.0F;
  expectMessage([&] { builder.build(color, nan_depth, cam); }, "-5");
  expectMessage(
      [&] {
        builder.build(color, depth, CameraIntrinsics{0, 150, 80, 60, kSmallW, kSmallH});
      },
      "fx");
  expectMessage([&] { builder.build(color, depth, cam, Eigen::Vector3d(0, 0, -1)); }, "z > 0");
  ObservationBuilderOptions bad;
  bad.depth_window_mm = 0;
  expectMessage([&] { ObservationBuilder{bad}; }, "depth_window_mm");
  bad = {};
  bad.skin.low = 0.9;
  expectMessage([&] { ObservationBuilder{bad}; }, "low");
  // The depth-surface methods: an empty colour image is a depth-only frame, anything else must
  // still fit; their options are checked by name.
  for (const SegmentationMethod m : {SegmentationMethod::kDepth, SegmentationMethod::kCombined}) {
    ObservationBuilderOptions o;
    o.method = m;
    ObservationBuilder surfaces(o);
    EXPECT_NO_THROW(surfaces.build(cv::Mat(), depth, cam));
    expectMessage([&] { surfaces.build(color, cv::Mat(), cam); }, "depth image is empty");
    if (m == SegmentationMethod::kCombined) {
      expectMessage([&] { surfaces.build(cv::Mat(kSmallH, kSmallW + 1, CV_8UC3), depth, cam); },
                    "161x120");
      expectMessage([&] { surfaces.build(cv::Mat(kSmallH, kSmallW, CV_8UC1), depth, cam); },
                    "8UC3");
    } else {  // kDepth ignores the colour image, whatever it is
      EXPECT_NO_THROW(surfaces.build(cv::Mat(kSmallH, kSmallW + 1, CV_8UC3), depth, cam));
      EXPECT_NO_THROW(surfaces.build(cv::Mat(kSmallH, kSmallW, CV_8UC1), depth, cam));
    }
    expectMessage([&] { surfaces.build(cv::Mat(), nan_depth, cam); }, "-5");
    expectMessage([&] { surfaces.build(cv::Mat(), depth, cam, Eigen::Vector3d(0, 0, -1)); },
                  "z > 0");
    HandPrior no_direction(Eigen::Vector3d(0, 0, 500));
    no_direction.wrist_mm = Eigen::Vector3d(0, 60, 500);
    expectMessage([&] { surfaces.build(cv::Mat(), depth, cam, no_direction); }, "together");
    no_direction.wrist_direction = Eigen::Vector3d(0, 2, 0);
    expectMessage([&] { surfaces.build(cv::Mat(), depth, cam, no_direction); }, "unit vector");
  }
  bad = {};
  bad.surface_jump_mm = -1;
  expectMessage([&] { ObservationBuilder{bad}; }, "surface_jump_mm");
  bad = {};
  bad.max_hand_area_mm2 = bad.min_hand_area_mm2;
  expectMessage([&] { ObservationBuilder{bad}; }, "max_hand_area_mm2");
  bad = {};
  bad.hand_length_mm = std::nan("");
  expectMessage([&] { ObservationBuilder{bad}; }, "hand_length_mm");
  expectMessage([] { parseSegmentationMethod("colour"); }, "skin, depth or combined");
  EXPECT_EQ(parseSegmentationMethod("depth"), SegmentationMethod::kDepth);
  EXPECT_STREQ(toString(parseSegmentationMethod("combined")), "combined");
}

TEST(ObservationBuilder, SyntheticFrameGivesTheGroundTruthEnergy) {
  // The synthetic sequence's colour image through skin detection, blob and depth window must
  // give the observation the generator rendered: same o_s, o_d, ROI, hence the same energy.
  const HandModel model;
  auto renderer = test::cpuRenderer();
  synth::SequenceOptions so;
  so.frames = 40;
  synth::SyntheticSequence sequence(model, *renderer, so);
  Objective objective(model, *renderer);
  for (const SegmentationMethod method :
       {SegmentationMethod::kSkin, SegmentationMethod::kCombined, SegmentationMethod::kDepth}) {
    SCOPED_TRACE(toString(method));
    ObservationBuilderOptions options;
    options.method = method;
    ObservationBuilder builder(options);
    for (int i : {0, 12, 25, 39}) {
      const synth::SyntheticFrame frame = sequence.frame(i);
      const CameraIntrinsics& cam = frame.observation.camera;
      const cv::Mat color(cam.height, cam.width, CV_8UC3,
                          const_cast<std::uint8_t*>(frame.color_bgr.data()));
      const cv::Mat depth(cam.height, cam.width, CV_32FC1,
                          const_cast<float*>(frame.observation.depth.data()));
      BuildReport report;
      const Observation built = builder.build(color, depth, cam, {}, &report);
      ASSERT_TRUE(report.hand_found) << "frame " << i;
      EXPECT_EQ(built.roi, frame.observation.roi)
          << "frame " << i << ", wrist cut " << toString(report.wrist_cut) << " removing "
          << report.forearm_pixels << ", area " << report.area_mm2;
      std::int64_t skin_diff = 0;
      for (std::size_t p = 0; p < built.skin.size(); ++p) {
        skin_diff += built.skin[p] != frame.observation.skin[p];
      }
      EXPECT_LE(static_cast<double>(skin_diff), 0.005 * static_cast<double>(report.blob_pixels))
          << "frame " << i;
      double e_tolerance = 0.02;
      if (method == SegmentationMethod::kSkin) {
        EXPECT_EQ(built.depth, frame.observation.depth) << "frame " << i;
      } else {
        // Depth surfaces lose a reading that lies more than attach_behind_mm behind a nearer one of
        // its 4 x 4 cell (a few at the edges of a finger over the palm): at most 0.5 % of them.
        std::int64_t depth_diff = 0, readings = 0;
        for (std::size_t p = 0; p < built.depth.size(); ++p) {
          readings += frame.observation.depth[p] > 0.0F;
          depth_diff += built.depth[p] != frame.observation.depth[p];
        }
        EXPECT_LE(static_cast<double>(depth_diff), 0.005 * static_cast<double>(readings))
            << "frame " << i;
        e_tolerance = 0.15;
      }
      double e_truth = 0.0, e_built = 0.0;
      objective.setObservation(makeTile(frame.observation, 64, 64));
      objective.evaluate(&frame.truth, 1, &e_truth);
      objective.setObservation(makeTile(built, 64, 64));
      objective.evaluate(&frame.truth, 1, &e_built);
      EXPECT_NEAR(e_built, e_truth, e_tolerance * e_truth + 0.01) << "frame " << i;
    }
  }
}

// ---- Real scenes: depth surfaces ---------------------------------------------------------

struct SceneCase {
  const char* name;
  synth::SceneOptions scene;
};

std::vector<SceneCase> distractorScenes() {
  std::vector<SceneCase> cases;
  synth::SceneOptions body;  // face and torso (with its bright print) behind the hand
  body.body = true;
  cases.push_back({"face, torso and print", body});
  synth::SceneOptions near_body = body;  // the torso only 15 cm behind the hand
  near_body.body_distance_mm = 150;
  cases.push_back({"torso at 15 cm", near_body});
  synth::SceneOptions distractor;
  distractor.skin_distractor = true;
  cases.push_back({"skin-coloured object", distractor});
  synth::SceneOptions background;
  background.background = true;
  cases.push_back({"wall and table", background});
  cases.push_back({"everything", synth::SceneOptions::all()});
  return cases;
}

// Of the kept pixels (o_s), the share that shows the hand or the forearm within `forearm_mm`
// of the wrist plane; and of the hand's pixels, the share kept.
void keptAgainstTruth(const HandModel& model, const synth::SyntheticFrame& frame,
                      const Observation& obs, double forearm_mm, double& precision,
                      double& recall) {
  const std::vector<Eigen::Vector3f> k = model.keypoints(frame.truth);
  const Eigen::Vector3d wrist = k[0].cast<double>();
  const Eigen::Vector3d axis = (k[9] - k[0]).cast<double>().normalized();
  const CameraIntrinsics& cam = obs.camera;
  std::int64_t kept = 0, kept_hand = 0, hand = 0, hand_kept = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * cam.width + x;
      const auto label = static_cast<synth::SceneLabel>(frame.scene_labels[p]);
      const bool is_hand = label == synth::SceneLabel::kHand;
      bool near_wrist = false;
      if (label == synth::SceneLabel::kForearm && frame.scene_depth[p] > 0.0F) {
        const Eigen::Vector3d X = cam.backProject(x, y, static_cast<double>(frame.scene_depth[p]));
        near_wrist = (X - wrist).dot(axis) >= -forearm_mm;
      }
      const bool reading = frame.scene_depth[p] > 0.0F;
      if (obs.skin[p] != 0) {
        ++kept;
        kept_hand += is_hand || near_wrist;
      }
      if (is_hand && reading) {
        ++hand;
        hand_kept += obs.skin[p] != 0;
      }
    }
  }
  precision = kept > 0 ? static_cast<double>(kept_hand) / static_cast<double>(kept) : 0.0;
  recall = hand > 0 ? static_cast<double>(hand_kept) / static_cast<double>(hand) : 0.0;
}

TEST(ObservationBuilderScenes, EachMethodChoosesTheHandOverEachDistractor) {
  // Without a prior (the first frame: the hardest case) and with the previous frame's pose as
  // the prior. The paper's skin method is held to the cases it can handle: skin-coloured things
  // that are smaller than the hand or behind it in depth; the face is larger than the hand in
  // these scenes, so it picks the face (documented in docs/observation.md).
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (const SceneCase& c : distractorScenes()) {
    synth::SequenceOptions so;
    so.frames = 40;
    so.distance_mm = 700;
    so.scene = c.scene;
    synth::SyntheticSequence sequence(model, *renderer, so);
    for (const SegmentationMethod method :
         {SegmentationMethod::kCombined, SegmentationMethod::kDepth, SegmentationMethod::kSkin}) {
      if (method == SegmentationMethod::kSkin && (c.scene.body || c.scene.exposure != 1.0)) {
        continue;
      }
      ObservationBuilderOptions options;
      options.method = method;
      ObservationBuilder builder(options);
      for (const int i : {0, 10, 20, 39}) {
        SCOPED_TRACE(std::string(c.name) + ", " + toString(method) + ", frame " +
                     std::to_string(i));
        const synth::SyntheticFrame frame = sequence.frame(i);
        const CameraIntrinsics& cam = frame.observation.camera;
        const cv::Mat color = colorOf(frame);
        const cv::Mat depth = sceneDepthOf(frame);
        const HandPose previous = sequence.groundTruth(std::max(0, i - 1));
        for (const bool with_prior : {false, true}) {
          SCOPED_TRACE(with_prior ? "with a prior" : "without a prior");
          std::optional<HandPrior> prior;
          if (with_prior) prior = HandPrior::fromPose(model, previous);
          BuildReport report;
          const Observation obs = builder.build(color, depth, cam, prior, &report);
          ASSERT_TRUE(report.hand_found);
          double precision = 0.0, recall = 0.0;
          keptAgainstTruth(model, frame, obs, 20.0, precision, recall);
          EXPECT_GE(precision, 0.95);
          EXPECT_GE(recall, 0.85);  // a shape-based wrist cut may take a little of the palm
        }
      }
    }
  }
}

TEST(ObservationBuilderScenes, TheWristCutLandsWithin15mmOfTheTrueWrist) {
  // A bare forearm (the hardest: skin-coloured) and a sleeve, over the sequence's poses; without
  // a prior the region's shape decides, with the previous frame's pose its wrist plane.
  const HandModel model;
  auto renderer = test::cpuRenderer();
  for (const synth::Forearm forearm : {synth::Forearm::kBare, synth::Forearm::kSleeve}) {
    synth::SequenceOptions so;
    so.frames = 60;
    so.distance_mm = 700;
    so.scene.forearm = forearm;
    so.scene.body = true;
    synth::SyntheticSequence sequence(model, *renderer, so);
    ObservationBuilder builder;
    int shape_cuts = 0;
    for (int i = 0; i < so.frames; i += 3) {
      const synth::SyntheticFrame frame = sequence.frame(i);
      const CameraIntrinsics& cam = frame.observation.camera;
      const cv::Mat color = colorOf(frame);
      const cv::Mat depth = sceneDepthOf(frame);
      const std::vector<Eigen::Vector3f> k = model.keypoints(frame.truth);
      const Eigen::Vector3d wrist = k[0].cast<double>();
      const Eigen::Vector3d axis = (k[9] - k[0]).cast<double>().normalized();
      for (const bool with_prior : {false, true}) {
        SCOPED_TRACE(std::string(toString(forearm)) + ", frame " + std::to_string(i) +
                     (with_prior ? ", with a prior" : ", without a prior"));
        std::optional<HandPrior> prior;
        if (with_prior)
          prior = HandPrior::fromPose(model, sequence.groundTruth(std::max(0, i - 1)));
        BuildReport report;
        builder.build(color, depth, cam, prior, &report);
        ASSERT_TRUE(report.hand_found);
        ASSERT_NE(report.wrist_cut, WristCut::kNone);
        EXPECT_EQ(report.wrist_cut, with_prior ? WristCut::kPrior : WristCut::kShape);
        shape_cuts += report.wrist_cut == WristCut::kShape;
        EXPECT_LE(std::abs((report.wrist_mm - wrist).dot(axis)), 15.0)
            << "cut at " << report.wrist_mm.transpose() << ", wrist at " << wrist.transpose();
      }
    }
    EXPECT_EQ(shape_cuts, so.frames / 3);
  }
}

TEST(ObservationBuilderOptions, HandLengthOfAModelIsTheDefaultLengthTimesItsSize) {
  // handLengthMm(): the builder's convention, 185 mm for the default hand of either side, and
  // proportional to the wrist-to-middle-fingertip distance otherwise.
  EXPECT_NEAR(handLengthMm(HandModel()), ObservationBuilderOptions().hand_length_mm, 1e-9);
  EXPECT_NEAR(handLengthMm(HandModel(HandDescription::defaultLeft())), 185.0, 1e-3);
  EXPECT_NEAR(handLengthMm(test::scaledDefaultHand(1.2)), 222.0, 1e-3);  // float keypoints
  EXPECT_NEAR(handLengthMm(test::scaledDefaultHand(0.8)), 148.0, 1e-3);
  // A longer middle finger makes a longer hand, by less than the finger's own share.
  HandDescription longer = HandDescription::defaultRight();
  for (double& l : longer.fingers[static_cast<std::size_t>(Finger::kMiddle)].lengths) l *= 1.1;
  const double length = handLengthMm(HandModel(longer));
  EXPECT_GT(length, 190.0);
  EXPECT_LT(length, 185.0 * 1.1);
}

TEST(ObservationBuilderScenes, ALargeHandIsKeptAsWellAsTheDefaultHandWithoutAPrior) {
  // Without a prior the candidate part grows from the nearest reading up to search_radius_mm,
  // scaled by hand_length_mm / 185. Unscaled (250 mm), a hand 1.2 x the default (222 mm long)
  // seen fingertip first stopped short of its wrist, and the shape-based cut took that edge for
  // a forearm: in frame 40 it kept only the four fingers (34 % of the hand), where the default
  // hand is kept whole (docs/observation.md, "Choosing"). Same poses, the same frames: the
  // large hand keeps within 5 points of the default hand's share in every 10th frame.
  auto renderer = test::cpuRenderer();
  auto keptShares = [&](double scale) {
    const HandModel model = test::scaledDefaultHand(scale);
    synth::SequenceOptions so;
    so.frames = 120;
    synth::SyntheticSequence sequence(model, *renderer, so);
    ObservationBuilderOptions options;
    options.hand_length_mm = handLengthMm(model);
    ObservationBuilder builder(options);
    std::vector<double> shares;
    for (int i = 0; i < so.frames; i += 10) {
      const synth::SyntheticFrame frame = sequence.frame(i);
      Observation built;
      builder.build(colorOf(frame), sceneDepthOf(frame), frame.observation.camera, built,
                    std::nullopt, nullptr);
      long hand = 0, kept = 0;
      for (std::size_t p = 0; p < built.depth.size(); ++p) {
        hand += frame.observation.skin[p] != 0;
        kept += frame.observation.skin[p] != 0 && built.depth[p] > 0.0F;
      }
      shares.push_back(static_cast<double>(kept) / static_cast<double>(std::max(1L, hand)));
    }
    return shares;
  };
  const std::vector<double> standard = keptShares(1.0), large = keptShares(1.2);
  ASSERT_EQ(standard.size(), large.size());
  for (std::size_t k = 0; k < large.size(); ++k) {
    EXPECT_GE(large[k], standard[k] - 0.05)
        << "frame " << 10 * k << ": the 1.2 hand kept " << large[k] << " of its pixels, the "
        << "default hand " << standard[k];
  }
}

TEST(ObservationBuilderScenes, CombinedSeesTheOverExposedHandAndFallsBackToDepthWithoutSkin) {
  const HandModel model;
  auto renderer = test::cpuRenderer();
  synth::SequenceOptions so;
  so.frames = 10;
  so.distance_mm = 700;
  so.scene.body = true;
  so.scene.exposure = 2.0;  // the hand near white, as in an over-exposed Kinect frame
  synth::SyntheticSequence sequence(model, *renderer, so);
  const synth::SyntheticFrame frame = sequence.frame(0);
  const CameraIntrinsics& cam = frame.observation.camera;
  cv::Mat color = colorOf(frame);
  const cv::Mat depth = sceneDepthOf(frame);
  ObservationBuilder builder;
  BuildReport report;
  Observation obs = builder.build(color, depth, cam, {}, &report);
  ASSERT_TRUE(report.hand_found);
  double precision = 0.0, recall = 0.0;
  keptAgainstTruth(model, frame, obs, 20.0, precision, recall);
  EXPECT_GE(precision, 0.95);
  EXPECT_GE(recall, 0.9);
  // A grey world: no skin anywhere, so the nearest hand-like surface, said in the report.
  cv::Mat grey;
  cv::cvtColor(color, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  obs = builder.build(grey, depth, cam, {}, &report);
  ASSERT_TRUE(report.hand_found);
  EXPECT_TRUE(report.fell_back_to_depth);
  EXPECT_FALSE(report.skin_seen);
  keptAgainstTruth(model, frame, obs, 20.0, precision, recall);
  EXPECT_GE(precision, 0.95);
  // No colour at all: the same region as the depth method.
  BuildReport depth_only;
  const Observation none = builder.build(cv::Mat(), depth, cam, {}, &depth_only);
  EXPECT_EQ(none.skin, obs.skin);
  EXPECT_TRUE(depth_only.fell_back_to_depth);
}

TEST(ObservationBuilderScenes, AWallJustBehindTheHandStaysOutAndBuffersFollowTheImageSize) {
  // A wall 70 mm behind the palm: further than the surface jump, nearer than attach_behind_mm,
  // and far larger than a hand, so it must not join the hand.
  const HandModel model;
  auto renderer = test::cpuRenderer();
  synth::SequenceOptions so;
  so.frames = 10;
  synth::SyntheticSequence sequence(model, *renderer, so);
  const synth::SyntheticFrame frame = sequence.frame(0);
  const CameraIntrinsics& cam = frame.observation.camera;
  cv::Mat depth(cam.height, cam.width, CV_32FC1);
  const auto wall = static_cast<float>(frame.truth.position().z() + 70.0);
  std::int64_t hand = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const float z = frame.observation.depth[static_cast<std::size_t>(y) * cam.width + x];
      depth.at<float>(y, x) = z > 0.0F ? std::min(z, wall) : wall;
      hand += z > 0.0F;
    }
  }
  for (const bool with_prior : {false, true}) {
    SCOPED_TRACE(with_prior ? "with a prior" : "without a prior");
    ObservationBuilderOptions o;
    o.method = SegmentationMethod::kDepth;
    ObservationBuilder builder(o);
    std::optional<HandPrior> prior;
    if (with_prior) prior = HandPrior::fromPose(model, frame.truth);
    BuildReport report;
    const Observation obs = builder.build(cv::Mat(), depth, cam, prior, &report);
    const auto kept = std::count(obs.skin.begin(), obs.skin.end(), std::uint8_t{1});
    if (report.hand_found) {
      EXPECT_LE(static_cast<double>(kept), 1.2 * static_cast<double>(hand))
          << "the wall joined the hand";
    }
  }
  // The same builder on a smaller image after a larger one (its buffers are per image size),
  // and a moved-from builder is usable again.
  ObservationBuilder builder;
  const cv::Mat big_depth(cam.height, cam.width, CV_32FC1,
                          const_cast<float*>(frame.observation.depth.data()));
  BuildReport report;
  builder.build(cv::Mat(), big_depth, cam, {}, &report);
  ASSERT_TRUE(report.hand_found);
  CameraIntrinsics small = cam;
  small.width = 160;
  small.height = 120;
  small.cx = 79.5;
  small.cy = 59.5;
  cv::Mat small_depth(120, 160, CV_32FC1, cv::Scalar(0));
  cv::circle(small_depth, {80, 60}, 45, cv::Scalar(500), cv::FILLED);  // ~4800 mm²: hand-sized
  EXPECT_NO_THROW(builder.build(cv::Mat(), small_depth, small, {}, &report));
  EXPECT_TRUE(report.hand_found);
  ObservationBuilder moved = std::move(builder);
  EXPECT_NO_THROW(moved.build(cv::Mat(), small_depth, small, {}, &report));
  EXPECT_NO_THROW(builder.build(cv::Mat(), small_depth, small, {}, &report));  // NOLINT: reuse
  EXPECT_TRUE(report.hand_found);
  EXPECT_TRUE(builder.lastSurfaceCells().empty() || builder.lastSurfaceCells().cols == 40);
}

}  // namespace
}  // namespace handtrack
