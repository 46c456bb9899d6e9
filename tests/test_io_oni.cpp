// The OpenNI2 .oni reader (FrameFormat::kOni) on a real recording: make_oni_recording.hpp writes a
// few 640 × 480 frames of known images in the layout OpenNI2's recorder uses, and the test reads
// them back through openFrameSource, i.e. through OpenNI2's own OniFile player.
#include <gtest/gtest.h>

#ifdef HANDTRACK_HAVE_OPENNI2

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/io/frame_source.hpp>

#include "make_oni_recording.hpp"

namespace handtrack::io {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kFrames = 4;
constexpr double kFps = 30.0;
constexpr double kHfov = 1.0225999;  // a Kinect v1's colour camera, radians
constexpr double kVfov = 0.7941248;

// Colour: gradients that differ per frame, with a disc whose position depends on the frame.
cv::Mat colorFrame(int i) {
  cv::Mat image(kHeight, kWidth, CV_8UC3);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      image.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>((c + 7 * i) % 256), static_cast<uchar>((r + 13 * i) % 256),
                    static_cast<uchar>((r + c + 50 * i) % 256));
    }
  }
  const int cx = 200 + 40 * i;
  const int cy = 240;
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      if ((c - cx) * (c - cx) + (r - cy) * (r - cy) <= 60 * 60) {
        image.at<cv::Vec3b>(r, c) = cv::Vec3b(10, 200, static_cast<uchar>(30 + i));
      }
    }
  }
  return image;
}

// Depth in mm: a slanted plane, a nearer disc (moving with the colour one) and a hole of zeros.
cv::Mat depthFrame(int i) {
  cv::Mat image(kHeight, kWidth, CV_16UC1);
  const int cx = 200 + 40 * i;
  const int cy = 240;
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      std::uint16_t mm = static_cast<std::uint16_t>(1500 + 2 * c + r + 10 * i);
      if ((c - cx) * (c - cx) + (r - cy) * (r - cy) <= 60 * 60) {
        mm = static_cast<std::uint16_t>(700 + i);
      }
      if (r < 10 && c < 20) mm = 0;
      image.at<std::uint16_t>(r, c) = mm;
    }
  }
  return image;
}

class OniRecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("handtrack_oni_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    path_ = (root_ / "recording.oni").string();
    for (int i = 0; i < kFrames; ++i) {
      colors_.push_back(colorFrame(i));
      depths_.push_back(depthFrame(i));
    }
    test::writeOniRecording(path_, colors_, depths_, kHfov, kVfov, kFps);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  std::string path_;
  std::vector<cv::Mat> colors_;
  std::vector<cv::Mat> depths_;
};

TEST_F(OniRecordingTest, ReadsEveryFrameExactly) {
  ASSERT_TRUE(formatAvailable(FrameFormat::kOni));
  const auto source = openFrameSource(path_, FrameFormat::kOni);
  ASSERT_NE(source, nullptr);
  EXPECT_EQ(source->format(), FrameFormat::kOni);
  ASSERT_TRUE(source->size().has_value());
  EXPECT_EQ(*source->size(), kFrames);
  const std::string description = source->description();
  EXPECT_NE(description.find(path_), std::string::npos) << description;
  EXPECT_NE(description.find("4 depth and 4 colour frames"), std::string::npos) << description;
  // OpenNI2's file player cannot tell whether the recorded depth was registered; the
  // description says so.
  EXPECT_NE(description.find("registration as recorded"), std::string::npos) << description;

  // fx = w / (2 tan(hfov / 2)); OpenNI2 keeps the fields of view as float.
  const double hfov = static_cast<double>(static_cast<float>(kHfov));
  const double vfov = static_cast<double>(static_cast<float>(kVfov));
  const double fx = kWidth / (2.0 * std::tan(hfov / 2.0));
  const double fy = kHeight / (2.0 * std::tan(vfov / 2.0));

  double previous_timestamp = -1.0;
  for (int i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    RgbdFrame frame;
    ASSERT_TRUE(source->next(frame));
    EXPECT_EQ(frame.index, i);

    ASSERT_EQ(frame.color.type(), CV_8UC3);
    ASSERT_EQ(frame.color.size(), cv::Size(kWidth, kHeight));
    EXPECT_EQ(cv::norm(frame.color, colors_[i], cv::NORM_INF), 0.0);

    ASSERT_EQ(frame.depth.type(), CV_32FC1);
    ASSERT_EQ(frame.depth.size(), cv::Size(kWidth, kHeight));
    cv::Mat expected_depth;
    depths_[i].convertTo(expected_depth, CV_32FC1);
    EXPECT_EQ(cv::norm(frame.depth, expected_depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(frame.depth.at<float>(0, 0), 0.0F);
    EXPECT_EQ(frame.depth.at<float>(240, 200 + 40 * i), static_cast<float>(700 + i));

    EXPECT_GT(frame.timestamp_s, previous_timestamp);
    EXPECT_NEAR(frame.timestamp_s, i / kFps, 1e-6);
    previous_timestamp = frame.timestamp_s;

    EXPECT_EQ(frame.camera.width, kWidth);
    EXPECT_EQ(frame.camera.height, kHeight);
    EXPECT_NEAR(frame.camera.fx, fx, 1e-9 * fx);
    EXPECT_NEAR(frame.camera.fy, fy, 1e-9 * fy);
    EXPECT_NEAR(frame.camera.fx, kWidth / (2.0 * std::tan(kHfov / 2.0)), 1e-4);
    EXPECT_DOUBLE_EQ(frame.camera.cx, (kWidth - 1) / 2.0);
    EXPECT_DOUBLE_EQ(frame.camera.cy, (kHeight - 1) / 2.0);
    EXPECT_TRUE(frame.color_path.empty());
    EXPECT_TRUE(frame.depth_path.empty());
  }
  RgbdFrame after;
  after.index = -7;
  EXPECT_FALSE(source->next(after));
  EXPECT_EQ(after.index, -7);  // unchanged
  EXPECT_FALSE(source->next(after));
}

// A recording without a colour stream is depth-only: empty colour, intrinsics from the depth
// stream's fields of view, every depth frame read exactly.
TEST_F(OniRecordingTest, ReadsADepthOnlyRecording) {
  const std::string path = (root_ / "depth_only.oni").string();
  const double hfov = 1.0144686;  // a depth camera's, differing from the colour one above
  const double vfov = 0.7898090;
  test::writeOniRecording(path, {}, depths_, hfov, vfov, kFps);
  const auto source = openFrameSource(path, detectFrameFormat(path));
  ASSERT_TRUE(source->size().has_value());
  EXPECT_EQ(*source->size(), kFrames);
  const std::string description = source->description();
  EXPECT_NE(description.find("depth only"), std::string::npos) << description;
  EXPECT_NE(description.find("depth stream's fields of view"), std::string::npos) << description;
  const double fx = kWidth / (2.0 * std::tan(static_cast<double>(static_cast<float>(hfov)) / 2.0));
  for (int i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    RgbdFrame frame;
    frame.color = colors_[0].clone();  // must be replaced by an empty image
    frame.color_path = "stale";
    ASSERT_TRUE(source->next(frame));
    EXPECT_EQ(frame.index, i);
    EXPECT_TRUE(frame.color.empty());
    EXPECT_TRUE(frame.color_path.empty());
    cv::Mat expected_depth;
    depths_[i].convertTo(expected_depth, CV_32FC1);
    ASSERT_EQ(frame.depth.type(), CV_32FC1);
    EXPECT_EQ(cv::norm(frame.depth, expected_depth, cv::NORM_INF), 0.0);
    EXPECT_NEAR(frame.timestamp_s, i / kFps, 1e-6);
    EXPECT_NEAR(frame.camera.fx, fx, 1e-9 * fx);
    EXPECT_EQ(frame.camera.width, kWidth);
  }
  RgbdFrame after;
  EXPECT_FALSE(source->next(after));
}

}  // namespace
}  // namespace handtrack::io

#else  // !HANDTRACK_HAVE_OPENNI2

TEST(OniRecordingTest, ReadsEveryFrameExactly) {
  GTEST_SKIP() << "libhandtrack was built without OpenNI2 (libopenni2-dev not found)";
}

TEST(OniRecordingTest, ReadsADepthOnlyRecording) {
  GTEST_SKIP() << "libhandtrack was built without OpenNI2 (libopenni2-dev not found)";
}

#endif
