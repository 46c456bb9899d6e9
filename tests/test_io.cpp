// Tests of the RGB-D frame sources and writers (handtrack/io/frame_source.hpp): each reader on a
// small dataset written into a temporary folder, the writers' round trip, and every bad-input
// case giving its exception, with a message that names the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/io/frame_source.hpp>

#include "support/files.hpp"

namespace handtrack::io {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 32;
constexpr int kHeight = 24;

// The camera of the recordings these tests write (not test::smallCamera(), the renderer scenes').
CameraIntrinsics recordingCamera() {
  CameraIntrinsics c;
  c.fx = 40.0;
  c.fy = 41.0;
  c.cx = 15.5;
  c.cy = 11.5;
  c.width = kWidth;
  c.height = kHeight;
  return c;
}

// A colour image whose pixels encode `seed`, so a test can tell which file a frame came from.
cv::Mat colorImage(int seed, int width = kWidth, int height = kHeight) {
  cv::Mat image(height, width, CV_8UC3);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(seed), static_cast<uchar>(r * 7 + c),
                                            static_cast<uchar>((seed * 31 + r + 3 * c) % 256));
    }
  }
  return image;
}

// 16-bit depth units with a hole (0) and values that depend on `seed`.
cv::Mat depthUnits(int seed, int width = kWidth, int height = kHeight) {
  cv::Mat image(height, width, CV_16UC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      image.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(2000 + seed * 100 + r * 37 + c);
    }
  }
  image.at<std::uint16_t>(0, 0) = 0;
  return image;
}

cv::Mat scaled(const cv::Mat& units, double mm_per_unit) {
  cv::Mat mm(units.size(), CV_32FC1);
  for (int r = 0; r < units.rows; ++r) {
    for (int c = 0; c < units.cols; ++c) {
      mm.at<float>(r, c) =
          static_cast<float>(static_cast<double>(units.at<std::uint16_t>(r, c)) * mm_per_unit);
    }
  }
  return mm;
}

bool equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

void writePng(const fs::path& path, const cv::Mat& image) {
  fs::create_directories(path.parent_path());
  ASSERT_TRUE(cv::imwrite(path.string(), image)) << path;
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Runs `f`, expecting an exception of type E whose message contains every one of `parts`.
template <typename E, typename F>
void expectError(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const std::string& part : parts) {
      EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

// Reads every frame of a source.
std::vector<RgbdFrame> readAllFrames(FrameSource& source) {
  std::vector<RgbdFrame> frames;
  for (RgbdFrame frame; source.next(frame);) frames.push_back(frame);
  return frames;
}

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("handtrack_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A pairs folder with `n` frames (16-bit depth in mm) and intrinsics of recordingCamera().
  fs::path makePairs(int n, const std::string& name = "pairs") {
    const fs::path dir = root_ / name;
    fs::create_directories(dir);
    writeIntrinsicsJson((dir / "intrinsics.json").string(), recordingCamera(), 1.0);
    for (int i = 0; i < n; ++i) {
      char digits[16];
      std::snprintf(digits, sizeof digits, "%06d", i);
      writePng(dir / ("color_" + std::string(digits) + ".png"), colorImage(i));
      writePng(dir / ("depth_" + std::string(digits) + ".png"), depthUnits(i));
    }
    return dir;
  }

  // A TUM folder of `n` frames at 30 Hz, colour and depth at the same times.
  fs::path makeTum(int n, const std::string& name = "tum") {
    const fs::path dir = root_ / name;
    std::string rgb = "# color images\n# timestamp filename\n";
    std::string depth = "# depth maps\n# timestamp filename\n";
    for (int i = 0; i < n; ++i) {
      const std::string t = std::to_string(100 + i) + ".5";
      writePng(dir / "rgb" / (t + ".png"), colorImage(i));
      writePng(dir / "depth" / (t + ".png"), depthUnits(i));
      rgb += t + " rgb/" + t + ".png\n";
      depth += t + " depth/" + t + ".png\n";
    }
    writeText(dir / "rgb.txt", rgb);
    writeText(dir / "depth.txt", depth);
    return dir;
  }

  FrameSourceOptions smallOptions() const {
    FrameSourceOptions options;
    options.camera = recordingCamera();
    return options;
  }

  fs::path root_;
};

// ---- names, detection, options ------------------------------------------------------------

TEST_F(IoTest, FormatNamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (const FrameFormat f :
       {FrameFormat::kTum, FrameFormat::kPairs, FrameFormat::kNyu, FrameFormat::kOni}) {
    EXPECT_EQ(parseFrameFormat(formatName(f)), f);
  }
  expectError<InvalidArgument>([] { parseFrameFormat("kinect"); },
                               {"'kinect'", "tum", "pairs", "nyu", "oni"});
  EXPECT_TRUE(formatAvailable(FrameFormat::kTum));
  EXPECT_TRUE(formatAvailable(FrameFormat::kPairs));
  EXPECT_TRUE(formatAvailable(FrameFormat::kNyu));
}

TEST_F(IoTest, OptionsValidateNamesTheBadField) {
  FrameSourceOptions o;
  EXPECT_NO_THROW(o.validate());
  o.pairs.fps = 0.0;
  expectError<InvalidArgument>([&] { o.validate(); }, {"PairsOptions", "fps", "0"});
  o = {};
  o.nyu.fps = -2.0;
  expectError<InvalidArgument>([&] { o.validate(); }, {"NyuOptions", "fps", "-2"});
  o = {};
  o.tum.depth_per_metre = -1.0;
  expectError<InvalidArgument>([&] { o.validate(); }, {"TumOptions", "depth_per_metre", "-1"});
  o = {};
  o.tum.max_time_difference_s = std::numeric_limits<double>::quiet_NaN();
  expectError<InvalidArgument>([&] { o.validate(); }, {"TumOptions", "max_time_difference_s"});
  o = {};
  o.nyu.kinect = 4;
  expectError<InvalidArgument>([&] { o.validate(); }, {"NyuOptions", "kinect", "4"});
  o = {};
  o.oni.frame_timeout_ms = 0;
  expectError<InvalidArgument>([&] { o.validate(); }, {"OniOptions", "frame_timeout_ms", "0"});
  // Each format's options validate alone too.
  TumOptions tum;
  tum.depth_per_metre = 0.0;
  expectError<InvalidArgument>([&] { tum.validate(); }, {"TumOptions", "depth_per_metre"});
  o = {};
  o.camera = recordingCamera();
  o.intrinsics_path = "x.json";
  expectError<InvalidArgument>([&] { o.validate(); }, {"camera", "intrinsics_path"});
  o = {};
  o.camera = CameraIntrinsics{};
  expectError<InvalidArgument>([&] { o.validate(); }, {"fx"});
}

TEST_F(IoTest, DetectsEachLayout) {
  EXPECT_EQ(detectFrameFormat(makeTum(1).string()), FrameFormat::kTum);
  EXPECT_EQ(detectFrameFormat(makePairs(1).string()), FrameFormat::kPairs);
  const fs::path nyu = root_ / "nyu";
  writePng(nyu / "rgb_1_0000001.png", colorImage(0));
  EXPECT_EQ(detectFrameFormat(nyu.string()), FrameFormat::kNyu);
  const fs::path oni = root_ / "take.ONI";
  writeText(oni, "x");
  EXPECT_EQ(detectFrameFormat(oni.string()), FrameFormat::kOni);

  const fs::path empty = root_ / "empty";
  fs::create_directories(empty);
  expectError<InvalidArgument>([&] { detectFrameFormat(empty.string()); },
                               {empty.string(), "rgb.txt", "intrinsics.json", "rgb_1_"});
  expectError<RuntimeError>([&] { detectFrameFormat((root_ / "nowhere").string()); },
                            {(root_ / "nowhere").string(), "does not exist"});
}

// ---- readers --------------------------------------------------------------------------------

// Colour and depth clocks jitter by a few ms: each depth image must get its nearest colour image,
// greedily as TUM's associate.py, with unmatched images on either side left out.
TEST_F(IoTest, TumPairsDepthWithNearestColourDespiteJitter) {
  const fs::path dir = root_ / "tum";
  const double jitter_color[] = {0.004, -0.006, 0.007, -0.003, 0.005, -0.007};
  const double jitter_depth[] = {-0.003, 0.005, -0.002, 0.006, -0.004, 0.001};
  std::string rgb = "# color images\n# file: 'test'\n# timestamp filename\n";
  std::string depth = "# depth maps\n# timestamp filename\n";
  struct Expected {
    double t;
    int color_seed;
    int depth_seed;
  };
  std::vector<Expected> expected;
  char name[64];
  for (int i = 0; i < 6; ++i) {
    const double base = 1305031102.0 + i / 30.0;
    const double tc = base + jitter_color[i];
    const double td = base + jitter_depth[i];
    std::snprintf(name, sizeof name, "%.6f", tc);
    const std::string tc_text = name;
    std::snprintf(name, sizeof name, "%.6f", td);
    const std::string td_text = name;
    writePng(dir / "rgb" / (tc_text + ".png"), colorImage(10 + i));
    rgb += tc_text + " rgb/" + tc_text + ".png\n";
    if (i == 3) continue;  // a colour image without depth
    writePng(dir / "depth" / (td_text + ".png"), depthUnits(i));
    depth += td_text + " depth/" + td_text + ".png\n";
    expected.push_back({std::stod(td_text), 10 + i, i});
  }
  // A depth image 0.1 s after the last colour image: nothing within 0.02 s, left out.
  writePng(dir / "depth" / "1305031102.300000.png", depthUnits(9));
  depth += "1305031102.300000 depth/1305031102.300000.png\n";
  writeText(dir / "rgb.txt", rgb);
  writeText(dir / "depth.txt", depth);

  auto source = openFrameSource(dir.string(), FrameFormat::kTum, smallOptions());
  ASSERT_TRUE(source->size().has_value());
  EXPECT_EQ(*source->size(), 5);
  EXPECT_EQ(source->format(), FrameFormat::kTum);
  EXPECT_NE(source->description().find(dir.string()), std::string::npos);
  const std::vector<RgbdFrame> frames = readAllFrames(*source);
  ASSERT_EQ(frames.size(), expected.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(frames[k].index, static_cast<std::int64_t>(k));
    EXPECT_EQ(frames[k].timestamp_s, expected[k].t);
    EXPECT_TRUE(equal(frames[k].color, colorImage(expected[k].color_seed)));
    EXPECT_TRUE(equal(frames[k].depth, scaled(depthUnits(expected[k].depth_seed), 0.2)));
    EXPECT_EQ(frames[k].camera, recordingCamera());
    EXPECT_NE(frames[k].depth_path.find("depth/"), std::string::npos);
  }
  RgbdFrame untouched;
  untouched.index = 77;
  EXPECT_FALSE(source->next(untouched));
  EXPECT_EQ(untouched.index, 77);
}

// Greedy by difference: colour c is nearer to the second depth image, which takes it; the first
// then has no partner (a per-depth nearest search would have given c to both).
TEST_F(IoTest, TumPairingIsGreedyByTimeDifference) {
  const fs::path dir = root_ / "tum";
  writePng(dir / "rgb" / "c.png", colorImage(1));
  writePng(dir / "depth" / "a.png", depthUnits(1));
  writePng(dir / "depth" / "b.png", depthUnits(2));
  writeText(dir / "rgb.txt", "10.006 rgb/c.png\n");
  writeText(dir / "depth.txt", "10.000 depth/a.png\n10.010 depth/b.png\n");
  auto source = openFrameSource(dir.string(), FrameFormat::kTum, smallOptions());
  const std::vector<RgbdFrame> frames = readAllFrames(*source);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].timestamp_s, 10.010);
  EXPECT_TRUE(equal(frames[0].depth, scaled(depthUnits(2), 0.2)));
}

TEST_F(IoTest, TumDepthScaleIsSettable) {
  const fs::path dir = makeTum(1);
  FrameSourceOptions options = smallOptions();
  options.tum.depth_per_metre = 1000.0;
  auto source = openFrameSource(dir.string(), FrameFormat::kTum, options);
  RgbdFrame frame;
  ASSERT_TRUE(source->next(frame));
  EXPECT_TRUE(equal(frame.depth, scaled(depthUnits(0), 1.0)));
}

TEST_F(IoTest, TumDefaultsToTheRosCameraAndReadsAnIntrinsicsFileInTheFolder) {
  const fs::path dir = root_ / "tum";
  writePng(dir / "rgb" / "1.png", colorImage(0, 640, 480));
  writePng(dir / "depth" / "1.png", depthUnits(0, 640, 480));
  writeText(dir / "rgb.txt", "1.0 rgb/1.png\n");
  writeText(dir / "depth.txt", "1.0 depth/1.png\n");
  RgbdFrame frame;
  ASSERT_TRUE(openFrameSource(dir.string(), FrameFormat::kTum)->next(frame));
  EXPECT_EQ(frame.camera.fx, 525.0);
  EXPECT_EQ(frame.camera.fy, 525.0);
  EXPECT_EQ(frame.camera.cx, 319.5);
  EXPECT_EQ(frame.camera.cy, 239.5);
  EXPECT_EQ(frame.camera.width, 640);

  CameraIntrinsics mine = CameraIntrinsics::kinectV1();
  writeIntrinsicsJson((dir / "intrinsics.json").string(), mine, 0.2);
  ASSERT_TRUE(openFrameSource(dir.string(), FrameFormat::kTum)->next(frame));
  EXPECT_EQ(frame.camera, mine);

  // Its depth unit must agree with the TUM scale in use.
  writeIntrinsicsJson((dir / "intrinsics.json").string(), mine, 1.0);
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kTum); },
      {(dir / "intrinsics.json").string(), "depth_unit_mm", "tum.depth_per_metre"});
}

TEST_F(IoTest, PairsReadsDepthUnitTimestampsAndNumberGaps) {
  const fs::path dir = root_ / "pairs";
  fs::create_directories(dir);
  writeIntrinsicsJson((dir / "intrinsics.json").string(), recordingCamera(), 0.5);
  writePng(dir / "color_000000.png", colorImage(0));
  writePng(dir / "depth_000000.png", depthUnits(0));
  writePng(dir / "color_000002.png", colorImage(2));  // a gap in the numbering
  writePng(dir / "depth_000002.png", depthUnits(2));
  writeText(dir / "frames.txt", "# frame_number timestamp_s\n000002 7.25\n000000 7.125\n");

  auto source = openFrameSource(dir.string(), FrameFormat::kPairs);
  EXPECT_EQ(source->size(), std::optional<std::int64_t>(2));
  const std::vector<RgbdFrame> frames = readAllFrames(*source);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].index, 0);
  EXPECT_EQ(frames[1].index, 1);
  EXPECT_EQ(frames[0].timestamp_s, 7.125);
  EXPECT_EQ(frames[1].timestamp_s, 7.25);
  EXPECT_TRUE(equal(frames[1].color, colorImage(2)));
  EXPECT_TRUE(equal(frames[1].depth, scaled(depthUnits(2), 0.5)));
  EXPECT_EQ(frames[1].camera, recordingCamera());
  EXPECT_EQ(frames[1].color_path, (dir / "color_000002.png").string());
}

TEST_F(IoTest, PairsWithoutFramesFileTimesFramesByFps) {
  const fs::path dir = makePairs(3);
  FrameSourceOptions options;
  options.pairs.fps = 10.0;
  const std::vector<RgbdFrame> frames =
      readAllFrames(*openFrameSource(dir.string(), FrameFormat::kPairs, options));
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[2].timestamp_s, 0.2);
  EXPECT_TRUE(equal(frames[2].depth, scaled(depthUnits(2), 1.0)));
}

TEST_F(IoTest, PairsReadsFloatTiffDepth) {
  const fs::path dir = makePairs(1);
  fs::remove(dir / "depth_000000.png");
  cv::Mat depth = scaled(depthUnits(0), 0.25);
  ASSERT_TRUE(cv::imwrite((dir / "depth_000000.tiff").string(), depth));
  RgbdFrame frame;
  ASSERT_TRUE(openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame));
  EXPECT_TRUE(equal(frame.depth, depth));
  EXPECT_EQ(frame.depth_path, (dir / "depth_000000.tiff").string());
}

TEST_F(IoTest, ReadsOwnAndOpen3dIntrinsicsJson) {
  const fs::path own = root_ / "own.json";
  writeIntrinsicsJson(own.string(), recordingCamera(), 0.125);
  double unit = 0.0;
  EXPECT_EQ(readIntrinsicsJson(own.string(), &unit), recordingCamera());
  EXPECT_EQ(unit, 0.125);

  const fs::path open3d = root_ / "open3d.json";
  writeText(
      open3d,
      R"({"width": 32, "height": 24, "intrinsic_matrix": [40.0, 0, 0, 0, 41.0, 0, 15.5, 11.5, 1]})");
  EXPECT_EQ(readIntrinsicsJson(open3d.string(), &unit), recordingCamera());
  EXPECT_EQ(unit, 1.0);

  // An intrinsics file given in the options overrides the folder's own.
  const fs::path dir = makePairs(1);
  writeIntrinsicsJson((dir / "intrinsics.json").string(), CameraIntrinsics::kinectV1(), 1.0);
  FrameSourceOptions options;
  options.intrinsics_path = open3d.string();
  RgbdFrame frame;
  ASSERT_TRUE(openFrameSource(dir.string(), FrameFormat::kPairs, options)->next(frame));
  EXPECT_EQ(frame.camera, recordingCamera());
}

// Depth values spanning both bytes, the hole and the maximum decode exactly from (G << 8) | B.
TEST_F(IoTest, NyuDecodesPackedDepthExactly) {
  const fs::path dir = root_ / "nyu";
  cv::Mat packed(480, 640, CV_8UC3);
  cv::Mat expected(480, 640, CV_32FC1);
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) {
      const int mm = (r * 640 + c) * 211 % 65536;
      packed.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(mm & 0xFF),
                                             static_cast<uchar>(mm >> 8), static_cast<uchar>(c));
      expected.at<float>(r, c) = static_cast<float>(mm);
    }
  }
  packed.at<cv::Vec3b>(1, 1) = cv::Vec3b(255, 255, 9);
  expected.at<float>(1, 1) = 65535.0F;
  writePng(dir / "rgb_1_0000001.png", colorImage(1, 640, 480));
  writePng(dir / "depth_1_0000001.png", packed);
  writePng(dir / "rgb_1_0000002.png", colorImage(2, 640, 480));
  writePng(dir / "depth_1_0000002.png", packed);
  writePng(dir / "rgb_2_0000001.png", colorImage(9, 640, 480));  // another Kinect: not read

  auto source = openFrameSource(dir.string(), FrameFormat::kNyu);
  EXPECT_EQ(source->size(), std::optional<std::int64_t>(2));
  const std::vector<RgbdFrame> frames = readAllFrames(*source);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_TRUE(equal(frames[0].depth, expected));
  EXPECT_TRUE(equal(frames[1].color, colorImage(2, 640, 480)));
  EXPECT_EQ(frames[1].timestamp_s, 1.0 / 30.0);
  EXPECT_EQ(frames[0].camera.fx, 588.03);
  EXPECT_EQ(frames[0].camera.fy, 587.07);
  EXPECT_EQ(frames[0].camera.cx, 320.0);
  EXPECT_EQ(frames[0].camera.cy, 240.0);
  EXPECT_EQ(frames[0].camera.width, 640);
  EXPECT_EQ(frames[0].camera.height, 480);
}

// ---- writers --------------------------------------------------------------------------------

std::vector<RgbdFrame> sampleFrames(double mm_per_unit) {
  std::vector<RgbdFrame> frames;
  const double times[] = {1305031102.175304, 1305031102.2086, 1305031103.0 + 1.0 / 3.0};
  for (int i = 0; i < 3; ++i) {
    RgbdFrame f;
    f.index = i;
    f.timestamp_s = times[i];
    f.color = colorImage(i);
    f.depth = scaled(depthUnits(i), mm_per_unit);
    f.camera = recordingCamera();
    frames.push_back(f);
  }
  return frames;
}

void expectRoundTrip(const fs::path& dir, FrameFormat format, const std::vector<RgbdFrame>& in) {
  EXPECT_EQ(detectFrameFormat(dir.string()), format);
  auto source = openFrameSource(dir.string(), format);
  const std::vector<RgbdFrame> out = readAllFrames(*source);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(out[i].timestamp_s, in[i].timestamp_s);
    EXPECT_TRUE(equal(out[i].color, in[i].color));
    EXPECT_TRUE(equal(out[i].depth, in[i].depth));
    EXPECT_EQ(out[i].camera, in[i].camera);
  }
}

TEST_F(IoTest, TumWriterRoundTrips) {
  const std::vector<RgbdFrame> frames = sampleFrames(0.2);  // TUM's 0.2 mm steps
  const fs::path dir = root_ / "out_tum";
  {
    auto writer = openFrameWriter(dir.string(), FrameFormat::kTum, recordingCamera());
    for (const RgbdFrame& f : frames) writer->write(f);
    writer->close();
    expectError<InvalidArgument>([&] { writer->write(frames[0]); }, {dir.string(), "close"});
  }
  expectRoundTrip(dir, FrameFormat::kTum, frames);
}

TEST_F(IoTest, PairsWriterRoundTripsWithItsDepthUnit) {
  const std::vector<RgbdFrame> frames = sampleFrames(0.5);
  const fs::path dir = root_ / "out_pairs";
  FrameWriterOptions options;
  options.depth_unit_mm = 0.5;
  {
    auto writer = openFrameWriter(dir.string(), FrameFormat::kPairs, recordingCamera(), options);
    for (const RgbdFrame& f : frames) writer->write(f);
  }  // closed by the destructor
  expectRoundTrip(dir, FrameFormat::kPairs, frames);
}

// Any source can be recorded: a pairs folder replayed through the TUM writer.
TEST_F(IoTest, ASourceRecordedAsTumReplaysTheSameFrames) {
  const fs::path pairs = makePairs(3);
  const std::vector<RgbdFrame> original =
      readAllFrames(*openFrameSource(pairs.string(), FrameFormat::kPairs));
  const fs::path dir = root_ / "recorded";
  auto writer = openFrameWriter(dir.string(), FrameFormat::kTum, original[0].camera);
  for (const RgbdFrame& f : original) writer->write(f);
  writer->close();
  expectRoundTrip(dir, FrameFormat::kTum, original);
}

TEST_F(IoTest, WriterRejectsBadFramesAndDirectories) {
  const fs::path busy = makePairs(1, "busy");
  expectError<InvalidArgument>(
      [&] { openFrameWriter(busy.string(), FrameFormat::kPairs, recordingCamera()); },
      {busy.string(), "not empty"});
  expectError<InvalidArgument>(
      [&] { openFrameWriter((root_ / "n").string(), FrameFormat::kNyu, recordingCamera()); },
      {"tum or pairs"});

  const fs::path dir = root_ / "w";
  auto writer = openFrameWriter(dir.string(), FrameFormat::kTum, recordingCamera());
  RgbdFrame frame = sampleFrames(1.0)[0];
  frame.index = 4;
  RgbdFrame wrong = frame;
  wrong.color = colorImage(0, 16, 12);
  expectError<InvalidArgument>([&] { writer->write(wrong); },
                               {dir.string(), "frame 4", "16x12", "32x24"});
  wrong = frame;
  wrong.depth = frame.depth.clone();  // RgbdFrame copies share pixels
  wrong.depth.at<float>(2, 3) = std::numeric_limits<float>::quiet_NaN();
  expectError<InvalidArgument>([&] { writer->write(wrong); }, {"frame 4", "(3, 2)"});
  wrong.depth.at<float>(2, 3) = 20000.0F;  // > 65535 / 5 mm
  expectError<InvalidArgument>([&] { writer->write(wrong); }, {"frame 4", "16-bit range"});
  writer->write(frame);
  expectError<InvalidArgument>([&] { writer->write(frame); }, {"frame 4", "timestamp"});
}

// ---- bad input ------------------------------------------------------------------------------

TEST_F(IoTest, MismatchedColourAndDepthSizes) {
  const fs::path dir = makePairs(2);
  writePng(dir / "depth_000001.png", depthUnits(1, 16, 12));
  auto source = openFrameSource(dir.string(), FrameFormat::kPairs);
  RgbdFrame frame;
  ASSERT_TRUE(source->next(frame));
  expectError<InvalidArgument>([&] { source->next(frame); },
                               {"frame 1", (dir / "color_000001.png").string(),
                                (dir / "depth_000001.png").string(), "32x24", "16x12"});
  EXPECT_FALSE(source->next(frame));  // the bad frame was passed over
}

TEST_F(IoTest, EightBitDepthPng) {
  const fs::path dir = makeTum(1);
  const fs::path depth = dir / "depth" / "100.5.png";
  writePng(depth, cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(9)));
  auto source = openFrameSource(dir.string(), FrameFormat::kTum, smallOptions());
  RgbdFrame frame;
  expectError<InvalidArgument>([&] { source->next(frame); },
                               {"frame 0", depth.string(), "8-bit 1-channel", "16-bit"});
}

TEST_F(IoTest, ColourImageOfTheWrongType) {
  const fs::path dir = makePairs(1);
  writePng(dir / "color_000000.png", cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(3)));
  RgbdFrame frame;
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
      {(dir / "color_000000.png").string(), "8-bit 3-channel"});
}

TEST_F(IoTest, MissingImage) {
  const fs::path dir = makeTum(2);
  fs::remove(dir / "rgb" / "101.5.png");
  auto source = openFrameSource(dir.string(), FrameFormat::kTum, smallOptions());
  RgbdFrame frame;
  ASSERT_TRUE(source->next(frame));
  expectError<RuntimeError>([&] { source->next(frame); },
                            {"frame 1", (dir / "rgb" / "101.5.png").string(), "does not exist"});

  const fs::path pairs = makePairs(1);
  fs::remove(pairs / "depth_000000.png");
  expectError<RuntimeError>(
      [&] { openFrameSource(pairs.string(), FrameFormat::kPairs)->next(frame); },
      {(pairs / "depth_000000.png").string(), "does not exist"});
}

TEST_F(IoTest, EmptyImageFile) {
  const fs::path dir = makePairs(1);
  writeText(dir / "depth_000000.png", "");
  RgbdFrame frame;
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
      {"frame 0", (dir / "depth_000000.png").string(), "empty"});
}

TEST_F(IoTest, TruncatedPng) {
  const fs::path dir = makePairs(1);
  const fs::path color = dir / "color_000000.png";
  const std::string bytes = test::readFile(color);
  for (const std::size_t keep :
       {std::size_t{8}, std::size_t{30}, bytes.size() / 2, bytes.size() - 6}) {
    SCOPED_TRACE(keep);
    writeBytes(color, bytes.substr(0, keep));
    RgbdFrame frame;
    expectError<InvalidArgument>(
        [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
        {"frame 0", color.string(), "truncated PNG"});
  }
}

TEST_F(IoTest, CorruptPng) {
  const fs::path dir = makePairs(1);
  const fs::path depth = dir / "depth_000000.png";
  std::string bytes = test::readFile(depth);
  const std::size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  bytes[idat + 10] = static_cast<char>(bytes[idat + 10] ^ 0x5A);
  writeBytes(depth, bytes);
  RgbdFrame frame;
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
      {"frame 0", depth.string(), "CRC mismatch", "IDAT"});

  writeBytes(depth, std::string(500, '\x07'));  // not an image at all
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
      {"frame 0", depth.string(), "cannot be decoded"});
}

TEST_F(IoTest, NanOrNegativeFloatDepth) {
  const fs::path dir = makePairs(1);
  fs::remove(dir / "depth_000000.png");
  const fs::path tiff = dir / "depth_000000.tiff";
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), -5.0F, std::numeric_limits<float>::infinity()}) {
    SCOPED_TRACE(bad);
    cv::Mat depth = scaled(depthUnits(0), 1.0);
    depth.at<float>(4, 6) = bad;
    ASSERT_TRUE(cv::imwrite(tiff.string(), depth));
    RgbdFrame frame;
    expectError<InvalidArgument>(
        [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
        {"frame 0", tiff.string(), "finite and >= 0", "(6, 4)"});
  }
  ASSERT_TRUE(cv::imwrite(tiff.string(), cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(3))));
  RgbdFrame frame;
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
      {tiff.string(), "32-bit float"});
  writePng(dir / "depth_000000.png", depthUnits(0));  // both a PNG and a TIFF
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {tiff.string(), "both"});
}

TEST_F(IoTest, MissingIndexFile) {
  const fs::path dir = makeTum(1);
  fs::remove(dir / "depth.txt");
  expectError<RuntimeError>([&] { openFrameSource(dir.string(), FrameFormat::kTum); },
                            {(dir / "depth.txt").string(), "does not exist"});
  const fs::path pairs = makePairs(1);
  fs::remove(pairs / "intrinsics.json");
  expectError<RuntimeError>([&] { openFrameSource(pairs.string(), FrameFormat::kPairs); },
                            {(pairs / "intrinsics.json").string(), "does not exist"});
}

TEST_F(IoTest, OutOfOrderOrDuplicateTimestamps) {
  const fs::path dir = makeTum(1);
  const std::string rgb = (dir / "rgb.txt").string();
  writeText(rgb, "# c\n2.0 rgb/a.png\n1.5 rgb/b.png\n");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kTum); },
                               {rgb + ":3", "out of order", "line 2"});
  writeText(rgb, "2.0 rgb/a.png\n2.0 rgb/b.png\n");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kTum); },
                               {rgb + ":2", "duplicate", "line 1"});
  writeText(rgb, "2.0 rgb/a.png extra\n");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kTum); },
                               {rgb + ":1", "3 fields"});
  writeText(rgb, "two rgb/a.png\n");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kTum); },
                               {rgb + ":1", "'two'"});

  const fs::path pairs = makePairs(2);
  const std::string frames = (pairs / "frames.txt").string();
  writeText(frames, "000000 1.0\n000001 1.0\n");
  expectError<InvalidArgument>([&] { openFrameSource(pairs.string(), FrameFormat::kPairs); },
                               {frames, "increase strictly"});
  writeText(frames, "000000 1.0\n000000 2.0\n");
  expectError<InvalidArgument>([&] { openFrameSource(pairs.string(), FrameFormat::kPairs); },
                               {frames + ":2", "listed twice"});
  writeText(frames, "000000 1.0\n");
  expectError<InvalidArgument>([&] { openFrameSource(pairs.string(), FrameFormat::kPairs); },
                               {frames, "no timestamp for frame 000001"});
}

TEST_F(IoTest, TumWithNoPairWithinTolerance) {
  const fs::path dir = makeTum(1);
  writeText(dir / "depth.txt", "100.6 depth/100.5.png\n");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kTum); },
                               {dir.string(), "within 0.02 s"});
}

TEST_F(IoTest, BadIntrinsics) {
  const fs::path dir = makePairs(1);
  const std::string json = (dir / "intrinsics.json").string();
  writeText(json, R"({"width": 32, "height": 24, "fx": 0, "fy": 41, "cx": 15.5, "cy": 11.5})");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {json, "fx"});
  writeText(json, R"({"width": 32, "height": -24, "fx": 40, "fy": 41, "cx": 15.5, "cy": 11.5})");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {json, "height"});
  writeText(json, R"({"width": 32, "height": 24, "fx": 40, "fy": 41, "cx": 15.5})");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {json, "'cy' is missing"});
  writeText(json,
            R"({"width": 32, "height": 24, "intrinsic_matrix": [40, 1, 0, 0, 41, 0, 15, 11, 1]})");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {json, "intrinsic_matrix"});
  writeText(json, R"({"width": 32, "height": 24, "fx": 40, "fy": 41, "cx": 15.5, "cy": 11.5,)");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {json, "not valid JSON"});
  writeText(
      json,
      R"({"width": 32, "height": 24, "fx": 40, "fy": 41, "cx": 15.5, "cy": 11.5, "depth_unit_mm": 0})");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {json, "depth_unit_mm"});
}

TEST_F(IoTest, IntrinsicsThatDoNotMatchTheImages) {
  const fs::path dir = makePairs(1);
  writeIntrinsicsJson((dir / "intrinsics.json").string(), CameraIntrinsics::kinectV1(), 1.0);
  RgbdFrame frame;
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs)->next(frame); },
      {"frame 0", (dir / "color_000000.png").string(), "32x24", "intrinsics are for 640x480"});
  const fs::path tum = makeTum(1);  // 32 x 24 images, ROS default camera 640 x 480
  expectError<InvalidArgument>(
      [&] { openFrameSource(tum.string(), FrameFormat::kTum)->next(frame); },
      {"frame 0", tum.string(), "intrinsics are for 640x480"});
}

TEST_F(IoTest, WrongKindOfPath) {
  const fs::path file = root_ / "file.txt";
  writeText(file, "x");
  expectError<InvalidArgument>([&] { openFrameSource(file.string(), FrameFormat::kTum); },
                               {file.string(), "directory"});
  expectError<RuntimeError>([&] { openFrameSource((root_ / "none").string(), FrameFormat::kNyu); },
                            {(root_ / "none").string(), "does not exist"});
  const fs::path nyu = root_ / "nyu";
  writePng(nyu / "rgb_1_0000001.png", colorImage(0, 640, 480));
  writePng(nyu / "depth_1_0000001.png", depthUnits(0, 640, 480));  // 16-bit, not NYU's packing
  RgbdFrame frame;
  expectError<InvalidArgument>(
      [&] { openFrameSource(nyu.string(), FrameFormat::kNyu)->next(frame); },
      {(nyu / "depth_1_0000001.png").string(), "8-bit 3-channel"});
}

// A valid .oni needs a sensor to record; here only the failures are checked: a missing and a
// corrupt recording give a RuntimeError naming the file (or, without OpenNI2, saying so).
TEST_F(IoTest, OniMissingOrCorruptRecording) {
  const fs::path missing = root_ / "missing.oni";
  expectError<RuntimeError>([&] { openFrameSource(missing.string(), FrameFormat::kOni); },
                            {missing.string(), "does not exist"});
  const fs::path corrupt = root_ / "corrupt.oni";
  writeBytes(corrupt, std::string(4096, '\x13'));
  if (formatAvailable(FrameFormat::kOni)) {
    expectError<RuntimeError>([&] { openFrameSource(corrupt.string(), FrameFormat::kOni); },
                              {corrupt.string(), "cannot open the recording"});
  } else {
    expectError<RuntimeError>([&] { openFrameSource(corrupt.string(), FrameFormat::kOni); },
                              {corrupt.string(), "without OpenNI2"});
  }
}

// ---- depth-only recordings ------------------------------------------------------------------

// Expects every frame of `source` to be depth-only with the given depth images (mm), in order.
void expectDepthOnly(FrameSource& source, const std::vector<cv::Mat>& depths_mm,
                     const CameraIntrinsics& camera) {
  const std::vector<RgbdFrame> frames = readAllFrames(source);
  ASSERT_EQ(frames.size(), depths_mm.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(frames[i].index, static_cast<std::int64_t>(i));
    EXPECT_TRUE(frames[i].color.empty());
    EXPECT_TRUE(frames[i].color_path.empty());
    EXPECT_FALSE(frames[i].depth_path.empty());
    EXPECT_TRUE(equal(frames[i].depth, depths_mm[i]));
    EXPECT_EQ(frames[i].camera, camera);
  }
}

TEST_F(IoTest, PairsFolderWithoutColourIsDepthOnly) {
  const fs::path dir = root_ / "pairs";
  fs::create_directories(dir);
  writeIntrinsicsJson((dir / "intrinsics.json").string(), recordingCamera(), 0.5);
  writePng(dir / "depth_000003.png", depthUnits(3));
  writePng(dir / "depth_000001.png", depthUnits(1));
  const cv::Mat tiff = scaled(depthUnits(7), 0.25);
  ASSERT_TRUE(cv::imwrite((dir / "depth_000007.tiff").string(), tiff));  // float: × 0.5 too
  EXPECT_EQ(detectFrameFormat(dir.string()), FrameFormat::kPairs);
  auto source = openFrameSource(dir.string(), FrameFormat::kPairs);
  EXPECT_NE(source->description().find("depth only"), std::string::npos) << source->description();
  expectDepthOnly(*source, {scaled(depthUnits(1), 0.5), scaled(depthUnits(3), 0.5), tiff * 0.5},
                  recordingCamera());

  // frames.txt works as for colour folders and names the depth file a number lacks.
  writeText(dir / "frames.txt", "000001 1.5\n000003 2.5\n000009 3.5\n");
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {"frames.txt:3", "'000009'", "depth_000009.png"});
  writeText(dir / "frames.txt", "000001 1.5\n000003 2.5\n000007 3.5\n");
  const std::vector<RgbdFrame> frames =
      readAllFrames(*openFrameSource(dir.string(), FrameFormat::kPairs));
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[2].timestamp_s, 3.5);
}

// 0.png, 20.png, 100.png: frames in increasing number (not name) order, intrinsics and depth unit
// from the options' intrinsics file, else the folder's, else a clear error.
TEST_F(IoTest, PlainFolderOfNumberedDepthImages) {
  const fs::path dir = root_ / "numbered";
  writePng(dir / "100.png", depthUnits(5));
  writePng(dir / "0.png", depthUnits(0));
  writePng(dir / "20.png", depthUnits(2));
  writeText(dir / "LICENSE", "not a frame");
  EXPECT_EQ(detectFrameFormat(dir.string()), FrameFormat::kPairs);

  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {dir.string(), "0.png", "needs intrinsics", "--intrinsics",
                                "intrinsics_path", "intrinsics.json"});

  const double unit = 0.12498664727900177;  // a RealSense SR305's 1/8000 m
  const fs::path json = root_ / "sr305.json";
  writeIntrinsicsJson(json.string(), recordingCamera(), unit);
  FrameSourceOptions options;
  options.intrinsics_path = json.string();
  auto source = openFrameSource(dir.string(), FrameFormat::kPairs, options);
  EXPECT_EQ(source->size(), std::optional<std::int64_t>(3));
  EXPECT_NE(source->description().find(json.string()), std::string::npos);
  expectDepthOnly(
      *source,
      {scaled(depthUnits(0), unit), scaled(depthUnits(2), unit), scaled(depthUnits(5), unit)},
      recordingCamera());

  // The camera alone from the options: the folder's intrinsics.json (when there) gives the unit.
  FrameSourceOptions camera_only;
  camera_only.camera = recordingCamera();
  expectDepthOnly(
      *openFrameSource(dir.string(), FrameFormat::kPairs, camera_only),
      {scaled(depthUnits(0), 1.0), scaled(depthUnits(2), 1.0), scaled(depthUnits(5), 1.0)},
      recordingCamera());
  writeIntrinsicsJson((dir / "intrinsics.json").string(), recordingCamera(), 2.0);
  expectDepthOnly(
      *openFrameSource(dir.string(), FrameFormat::kPairs),
      {scaled(depthUnits(0), 2.0), scaled(depthUnits(2), 2.0), scaled(depthUnits(5), 2.0)},
      recordingCamera());
  // An intrinsics file in the options that states a unit overrides the folder's.
  expectDepthOnly(
      *openFrameSource(dir.string(), FrameFormat::kPairs, options),
      {scaled(depthUnits(0), unit), scaled(depthUnits(2), unit), scaled(depthUnits(5), unit)},
      recordingCamera());

  // A float TIFF and a PNG of the same number: one frame, two files.
  ASSERT_TRUE(cv::imwrite((dir / "20.tiff").string(), scaled(depthUnits(2), 1.0)));
  expectError<InvalidArgument>([&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
                               {(dir / "20.png").string(), (dir / "20.tiff").string(), "keep one"});
}

TEST_F(IoTest, PairsIntrinsicsFileInTheOptionsGivesTheDepthUnitWhenItStatesOne) {
  const fs::path dir = makePairs(1);  // its intrinsics.json says 1 mm
  const fs::path json = root_ / "mine.json";
  writeIntrinsicsJson(json.string(), recordingCamera(), 0.25);
  FrameSourceOptions options;
  options.intrinsics_path = json.string();
  RgbdFrame frame;
  ASSERT_TRUE(openFrameSource(dir.string(), FrameFormat::kPairs, options)->next(frame));
  EXPECT_TRUE(equal(frame.depth, scaled(depthUnits(0), 0.25)));
  EXPECT_FALSE(frame.color.empty());
}

TEST_F(IoTest, EmptyPairsFolderSaysWhatWasLookedFor) {
  const fs::path dir = root_ / "nothing";
  fs::create_directories(dir);
  writeIntrinsicsJson((dir / "intrinsics.json").string(), recordingCamera(), 1.0);
  expectError<InvalidArgument>(
      [&] { openFrameSource(dir.string(), FrameFormat::kPairs); },
      {dir.string(), "color_<number>.png", "depth_<number>.png", "<number>.png"});
}

TEST_F(IoTest, TumFolderWithoutRgbTxtIsDepthOnly) {
  const fs::path dir = makeTum(3);
  fs::remove(dir / "rgb.txt");
  EXPECT_EQ(detectFrameFormat(dir.string()), FrameFormat::kTum);
  auto source = openFrameSource(dir.string(), FrameFormat::kTum, smallOptions());
  EXPECT_NE(source->description().find("no colour"), std::string::npos) << source->description();
  const std::vector<RgbdFrame> frames = readAllFrames(*source);
  ASSERT_EQ(frames.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(frames[i].color.empty());
    EXPECT_TRUE(frames[i].color_path.empty());
    EXPECT_EQ(frames[i].timestamp_s, 100.5 + i);
    EXPECT_TRUE(equal(frames[i].depth, scaled(depthUnits(i), 0.2)));
  }
  // Without intrinsics.json: TUM's ROS default, as with colour.
  RgbdFrame frame;
  auto defaults = openFrameSource(dir.string(), FrameFormat::kTum);
  expectError<InvalidArgument>([&] { defaults->next(frame); }, {"32x24", "640x480"});
}

TEST_F(IoTest, NyuFramesWithoutRgbAreDepthOnly) {
  const fs::path dir = root_ / "nyu";
  cv::Mat packed(480, 640, CV_8UC3, cv::Scalar(0x34, 0x02, 0));  // 0x0234 = 564 mm
  writePng(dir / "depth_1_0000002.png", packed);
  writePng(dir / "depth_1_0000001.png", packed);
  EXPECT_EQ(detectFrameFormat(dir.string()), FrameFormat::kNyu);
  auto source = openFrameSource(dir.string(), FrameFormat::kNyu);
  EXPECT_NE(source->description().find("depth only"), std::string::npos);
  const cv::Mat expected(480, 640, CV_32FC1, cv::Scalar(564.0));
  CameraIntrinsics nyu{588.03, 587.07, 320.0, 240.0, 640, 480};
  expectDepthOnly(*source, {expected, expected}, nyu);
}

// Colour for some frames only: the first frame (in frame order) without its colour file is named.
TEST_F(IoTest, FolderWithColourForSomeFramesOnlyIsAnError) {
  const fs::path pairs = makePairs(4);
  fs::remove(pairs / "color_000002.png");
  fs::remove(pairs / "color_000003.png");
  expectError<InvalidArgument>(
      [&] { openFrameSource(pairs.string(), FrameFormat::kPairs); },
      {"frame 2", (pairs / "depth_000002.png").string(), (pairs / "color_000002.png").string(),
       "other frames", "depth-only"});

  const fs::path nyu = root_ / "nyu";
  const cv::Mat packed(480, 640, CV_8UC3, cv::Scalar(1, 2, 0));
  writePng(nyu / "rgb_1_0000001.png", colorImage(1, 640, 480));
  writePng(nyu / "depth_1_0000001.png", packed);
  writePng(nyu / "depth_1_0000005.png", packed);
  expectError<InvalidArgument>([&] { openFrameSource(nyu.string(), FrameFormat::kNyu); },
                               {"frame 1", (nyu / "depth_1_0000005.png").string(),
                                (nyu / "rgb_1_0000005.png").string(), "other frames"});
}

std::vector<RgbdFrame> depthOnlyFrames(double mm_per_unit) {
  std::vector<RgbdFrame> frames = sampleFrames(mm_per_unit);
  for (RgbdFrame& f : frames) f.color = cv::Mat();
  return frames;
}

TEST_F(IoTest, DepthOnlyRecordingsRoundTripThroughBothWriters) {
  for (const FrameFormat format : {FrameFormat::kTum, FrameFormat::kPairs}) {
    SCOPED_TRACE(formatName(format));
    const std::vector<RgbdFrame> frames = depthOnlyFrames(format == FrameFormat::kTum ? 0.2 : 1.0);
    const fs::path dir = root_ / ("out_" + formatName(format));
    auto writer = openFrameWriter(dir.string(), format, recordingCamera());
    for (const RgbdFrame& f : frames) writer->write(f);
    writer->close();
    EXPECT_FALSE(fs::exists(dir / "rgb.txt"));
    EXPECT_FALSE(fs::exists(dir / "rgb"));
    EXPECT_FALSE(fs::exists(dir / "color_000000.png"));
    expectRoundTrip(dir, format, frames);
    for (RgbdFrame& f : readAllFrames(*openFrameSource(dir.string(), format))) {
      EXPECT_TRUE(f.color.empty());
    }
  }
}

TEST_F(IoTest, WriterRefusesToMixColourAndDepthOnlyFrames) {
  for (const FrameFormat format : {FrameFormat::kTum, FrameFormat::kPairs}) {
    SCOPED_TRACE(formatName(format));
    std::vector<RgbdFrame> frames = sampleFrames(1.0);
    const fs::path dir = root_ / ("mixed_" + formatName(format));
    auto writer = openFrameWriter(dir.string(), format, recordingCamera());
    writer->write(frames[0]);
    frames[1].color = cv::Mat();
    expectError<InvalidArgument>([&] { writer->write(frames[1]); },
                                 {dir.string(), "frame 1", "no colour image", "first frame"});

    const fs::path dir2 = root_ / ("mixed2_" + formatName(format));
    auto depth_only = openFrameWriter(dir2.string(), format, recordingCamera());
    depth_only->write(frames[1]);
    expectError<InvalidArgument>([&] { depth_only->write(frames[2]); },
                                 {dir2.string(), "frame 2", "has a colour image", "depth-only"});
  }
}

// The real frames of ../shared/realdata (a RealSense SR305: 0.png, 20.png, ... 220.png, 16-bit,
// 1/8000 m per unit) read as a depth-only folder with examples/data/sr305_intrinsics.json: in
// frame-number order, without colour, and at the depths of the person in view (0.4-0.9 m;
// millimetre units would put them at 3-7 m).
TEST_F(IoTest, RealDepthOnlyFramesOfASr305ReadInMillimetres) {
  const fs::path dir = fs::path(HANDTRACK_REALDATA_DIR) / "sr305-20210326-231615";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " does not exist";
  EXPECT_EQ(detectFrameFormat(dir.string()), FrameFormat::kPairs);
  FrameSourceOptions options;
  options.intrinsics_path = HANDTRACK_SR305_INTRINSICS;
  auto source = openFrameSource(dir.string(), FrameFormat::kPairs, options);
  const std::vector<RgbdFrame> frames = readAllFrames(*source);
  const int numbers[] = {0, 20, 40, 60, 80, 100, 140, 160, 180, 200, 220};  // no 120.png
  ASSERT_EQ(frames.size(), std::size(numbers));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(frames[i].depth_path);
    EXPECT_EQ(frames[i].depth_path, (dir / (std::to_string(numbers[i]) + ".png")).string());
    EXPECT_TRUE(frames[i].color.empty());
    EXPECT_EQ(frames[i].camera.fx, 476.0068);
    EXPECT_EQ(frames[i].camera.width, 640);
    std::vector<float> readings;
    for (int r = 0; r < frames[i].depth.rows; ++r) {
      for (int c = 0; c < frames[i].depth.cols; ++c) {
        const float z = frames[i].depth.at<float>(r, c);
        if (z > 0.0F) readings.push_back(z);
      }
    }
    ASSERT_GT(readings.size(), 10000U);
    std::nth_element(readings.begin(), readings.begin() + readings.size() / 2, readings.end());
    const float median = readings[readings.size() / 2];
    EXPECT_GT(median, 300.0F);
    EXPECT_LT(median, 1500.0F);
  }
}

}  // namespace
}  // namespace handtrack::io
