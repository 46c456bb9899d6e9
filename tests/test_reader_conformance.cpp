// The reader conformance suite: every format of the reader registry (registeredFrameFormats())
// goes through the same checks. A small recording is written in the format (with the library's
// writers, make_oni_recording.hpp, or by hand for the read-only NYU layout), with colour and
// depth-only, and read back: the frames in order with their indices and increasing timestamps,
// images of the camera's size and types, the colour and depth exactly as written, the format's
// intrinsics, the end of the source, detection of the path; and the errors for a missing path and
// a path of the wrong kind. A format registered without a recording maker here fails the suite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/io/frame_source.hpp>

#include "make_oni_recording.hpp"

namespace handtrack::io {

// gtest prints a format by its name (ctest lists "GetParam() = tum", not the enum's bytes); found
// by argument-dependent lookup, so in FrameFormat's namespace.
void PrintTo(FrameFormat format, std::ostream* os);
void PrintTo(FrameFormat format, std::ostream* os) { *os << formatName(format); }

namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 32;
constexpr int kHeight = 24;
constexpr int kFrames = 3;
constexpr double kFps = 30.0;

// The camera of the recordings written here (not test::smallCamera(), the renderer scenes').
CameraIntrinsics recordingCamera() {
  return CameraIntrinsics{40.0, 41.0, 15.5, 11.5, kWidth, kHeight};
}

cv::Mat colorImage(int seed) {
  cv::Mat image(kHeight, kWidth, CV_8UC3);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      image.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>(seed * 40), static_cast<uchar>(r * 7 + c),
                    static_cast<uchar>((seed * 31 + r + 3 * c) % 256));
    }
  }
  return image;
}

// Whole millimetres with a hole at (0, 0): every format stores them exactly (TUM in 0.2 mm).
cv::Mat depthMm16(int seed) {
  cv::Mat image(kHeight, kWidth, CV_16UC1);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      image.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(900 + seed * 100 + r * 37 + c);
    }
  }
  image.at<std::uint16_t>(0, 0) = 0;
  return image;
}

// What a maker wrote, for the reader to give back.
struct Recording {
  std::string path;
  FrameSourceOptions options;
  CameraIntrinsics camera;               // the intrinsics the reader must give
  std::vector<double> timestamps_s;      // per frame
  double timestamp_tolerance_s = 1e-12;  // the format's clock resolution
};

using Maker = std::function<Recording(const fs::path& root, bool with_color)>;

void writeWith(FrameFormat format, const std::string& dir, bool with_color) {
  auto writer = openFrameWriter(dir, format, recordingCamera());
  for (int i = 0; i < kFrames; ++i) {
    RgbdFrame frame;
    frame.index = i;
    frame.timestamp_s = 1.5 + i / kFps;
    if (with_color) frame.color = colorImage(i);
    depthMm16(i).convertTo(frame.depth, CV_32F);
    frame.camera = recordingCamera();
    writer->write(frame);
  }
  writer->close();
}

Recording written(FrameFormat format, const fs::path& root, bool with_color) {
  Recording r;
  r.path = (root / formatName(format)).string();
  writeWith(format, r.path, with_color);
  r.camera = recordingCamera();
  for (int i = 0; i < kFrames; ++i) r.timestamps_s.push_back(1.5 + i / kFps);
  return r;
}

// One maker per format name; the suite fails for a registered format missing here.
const std::map<std::string, Maker>& makers() {
  static const std::map<std::string, Maker> kMakers = {
      {"tum", [](const fs::path& root, bool c) { return written(FrameFormat::kTum, root, c); }},
      {"pairs", [](const fs::path& root, bool c) { return written(FrameFormat::kPairs, root, c); }},
      {"nyu",
       [](const fs::path& root, bool with_color) {
         // The NYU layout has no writer: depth in mm packed as (green << 8) | blue.
         Recording r;
         r.path = (root / "nyu").string();
         fs::create_directories(r.path);
         for (int i = 0; i < kFrames; ++i) {
           char number[16];
           std::snprintf(number, sizeof number, "%07d", i + 1);
           const cv::Mat mm = depthMm16(i);
           cv::Mat packed(kHeight, kWidth, CV_8UC3, cv::Scalar(0, 0, 0));
           for (int y = 0; y < kHeight; ++y) {
             for (int x = 0; x < kWidth; ++x) {
               const std::uint16_t v = mm.at<std::uint16_t>(y, x);
               packed.at<cv::Vec3b>(y, x) =
                   cv::Vec3b(static_cast<uchar>(v & 0xFF), static_cast<uchar>(v >> 8), 0);
             }
           }
           EXPECT_TRUE(cv::imwrite(r.path + "/depth_1_" + number + ".png", packed));
           if (with_color) {
             EXPECT_TRUE(cv::imwrite(r.path + "/rgb_1_" + number + ".png", colorImage(i)));
           }
           r.timestamps_s.push_back(i / kFps);
         }
         // The dataset's own intrinsics are for 640 x 480: give the small camera's.
         r.options.camera = recordingCamera();
         r.camera = recordingCamera();
         return r;
       }},
      {"oni",
       [](const fs::path& root, bool with_color) {
         Recording r;
         r.path = (root / "take.oni").string();
         std::vector<cv::Mat> colors, depths;
         for (int i = 0; i < kFrames; ++i) {
           if (with_color) colors.push_back(colorImage(i));
           depths.push_back(depthMm16(i));
         }
         const double hfov = 2.0 * std::atan(kWidth / 2.0 / 40.0);
         const double vfov = 2.0 * std::atan(kHeight / 2.0 / 41.0);
         test::writeOniRecording(r.path, colors, depths, hfov, vfov, kFps);
         // fx = w / (2 tan(hfov / 2)), the fields of view kept as float by OpenNI2.
         r.camera = recordingCamera();
         r.camera.fx =
             kWidth / (2.0 * std::tan(static_cast<double>(static_cast<float>(hfov)) / 2.0));
         r.camera.fy =
             kHeight / (2.0 * std::tan(static_cast<double>(static_cast<float>(vfov)) / 2.0));
         for (int i = 0; i < kFrames; ++i)
           r.timestamps_s.push_back(std::round(i * 1e6 / kFps) * 1e-6);
         r.timestamp_tolerance_s = 1e-9;
         return r;
       }},
  };
  return kMakers;
}

class ReaderConformance : public ::testing::TestWithParam<FrameFormat> {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    root_ = fs::temp_directory_path() /
            ("handtrack_conformance_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  const Maker& maker() const {
    const auto it = makers().find(formatName(GetParam()));
    if (it == makers().end()) {
      throw std::logic_error("no recording maker for format '" + formatName(GetParam()) +
                             "': add one to tests/test_reader_conformance.cpp");
    }
    return it->second;
  }

  void readsBack(bool with_color) {
    SCOPED_TRACE(with_color ? "colour and depth" : "depth only");
    const fs::path root = root_ / (with_color ? "rgbd" : "depth");
    fs::create_directories(root);
    const Recording rec = maker()(root, with_color);
    EXPECT_EQ(detectFrameFormat(rec.path), GetParam());
    const auto source = openFrameSource(rec.path, GetParam(), rec.options);
    ASSERT_NE(source, nullptr);
    EXPECT_EQ(source->format(), GetParam());
    EXPECT_NE(source->description().find(rec.path), std::string::npos) << source->description();
    if (source->size()) {
      EXPECT_EQ(*source->size(), kFrames);
    }
    double previous = -1.0;
    for (int i = 0; i < kFrames; ++i) {
      SCOPED_TRACE("frame " + std::to_string(i));
      RgbdFrame frame;
      ASSERT_TRUE(source->next(frame));
      EXPECT_EQ(frame.index, i);
      EXPECT_GT(frame.timestamp_s, previous);
      EXPECT_NEAR(frame.timestamp_s, rec.timestamps_s[static_cast<std::size_t>(i)],
                  rec.timestamp_tolerance_s);
      previous = frame.timestamp_s;
      EXPECT_EQ(frame.camera.width, rec.camera.width);
      EXPECT_EQ(frame.camera.height, rec.camera.height);
      EXPECT_NEAR(frame.camera.fx, rec.camera.fx, 1e-9);
      EXPECT_NEAR(frame.camera.fy, rec.camera.fy, 1e-9);
      EXPECT_NEAR(frame.camera.cx, rec.camera.cx, 1e-9);
      EXPECT_NEAR(frame.camera.cy, rec.camera.cy, 1e-9);
      ASSERT_EQ(frame.depth.type(), CV_32FC1);
      ASSERT_EQ(frame.depth.size(), cv::Size(kWidth, kHeight));
      cv::Mat expected_depth;
      depthMm16(i).convertTo(expected_depth, CV_32F);
      EXPECT_EQ(cv::norm(frame.depth, expected_depth, cv::NORM_INF), 0.0);
      if (with_color) {
        ASSERT_EQ(frame.color.type(), CV_8UC3);
        ASSERT_EQ(frame.color.size(), cv::Size(kWidth, kHeight));
        EXPECT_EQ(cv::norm(frame.color, colorImage(i), cv::NORM_INF), 0.0);
      } else {
        EXPECT_TRUE(frame.color.empty());
        EXPECT_EQ(frame.color_path, "");
      }
    }
    // The end: false, the frame left as it was.
    RgbdFrame end;
    end.index = 99;
    EXPECT_FALSE(source->next(end));
    EXPECT_EQ(end.index, 99);
    EXPECT_TRUE(end.depth.empty());
  }

  fs::path root_;
};

TEST_P(ReaderConformance, HasANameThatParsesBackAndARecordingMaker) {
  EXPECT_EQ(parseFrameFormat(formatName(GetParam())), GetParam());
  EXPECT_NO_THROW(maker());
}

// One recording per test (process): the .oni reader's OpenNI2 is initialised and shut down once.
TEST_P(ReaderConformance, ReadsBackAColourAndDepthRecording) {
  if (!formatAvailable(GetParam())) {
    GTEST_SKIP() << "this build cannot read '" << formatName(GetParam()) << "'";
  }
  readsBack(true);
}

TEST_P(ReaderConformance, ReadsBackADepthOnlyRecording) {
  if (!formatAvailable(GetParam())) {
    GTEST_SKIP() << "this build cannot read '" << formatName(GetParam()) << "'";
  }
  readsBack(false);
}

TEST_P(ReaderConformance, MissingPathIsARuntimeErrorNamingIt) {
  const std::string missing = (root_ / "no_such_recording").string();
  try {
    openFrameSource(missing, GetParam());
    FAIL() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(missing), std::string::npos) << what;
    EXPECT_NE(what.find("does not exist"), std::string::npos) << what;
  }
}

TEST_P(ReaderConformance, PathOfTheWrongKindOrAnUnavailableFormatIsRefusedNamingIt) {
  // A recording of the format made, then the other kind of path given: a file where a folder is
  // read, a folder where a file is.
  const Recording rec = maker()(root_, true);
  const bool is_directory = fs::is_directory(rec.path);
  const fs::path wrong = is_directory ? root_ / "a_file.oni" : root_ / "a_folder";
  if (is_directory) {
    std::ofstream(wrong) << "x";
  } else {
    fs::create_directories(wrong);
  }
  try {
    openFrameSource(wrong.string(), GetParam());
    FAIL() << "expected an error";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(formatAvailable(GetParam()));
    EXPECT_NE(std::string(e.what()).find(wrong.string()), std::string::npos) << e.what();
  } catch (const RuntimeError& e) {  // a build that cannot read the format says so first
    EXPECT_FALSE(formatAvailable(GetParam())) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot read format '" + formatName(GetParam())),
              std::string::npos)
        << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(EveryRegisteredReader, ReaderConformance,
                         ::testing::ValuesIn(registeredFrameFormats()),
                         [](const ::testing::TestParamInfo<FrameFormat>& p) {
                           return formatName(p.param);
                         });

}  // namespace
}  // namespace handtrack::io
