// The example programs end to end: handtrack_track and handtrack_segment on a small recording
// the test writes, their outputs parsed and compared with the library's own results for the
// same frames, --help, and bad command lines. The programs' paths are compiled in by
// tests/CMakeLists.txt (environment variables of the same names override them).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <handtrack/handtrack.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace handtrack {
namespace {

namespace fs = std::filesystem;

std::string exe(const std::string& variable) {
  if (const char* v = std::getenv(variable.c_str())) return v;
  if (variable == "HANDTRACK_TRACK_EXE") return HANDTRACK_TRACK_EXE;
  if (variable == "HANDTRACK_CALIBRATE_EXE") return HANDTRACK_CALIBRATE_EXE;
  return HANDTRACK_SEGMENT_EXE;
}

struct ProgramRun {
  int code = -1;
  std::string err;
};

// Runs a command line with stdout and stderr captured (stderr returned).
ProgramRun run(const std::string& command, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string line = command + " > " + (dir / "stdout.txt").string() + " 2> " + err.string();
  const int status = std::system(line.c_str());
  ProgramRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}

std::vector<nlohmann::json> readJsonLines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

class Examples : public ::testing::Test {
 protected:
  static constexpr int kFrames = 6;

  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("handtrack_examples_test_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // The first frames of the synthetic sequence as an image-pair recording.
    const HandModel model;
    RendererOptions ro;
    ro.backend = "cpu";
    auto renderer = createRenderer(ro);
    synth::SyntheticSequence sequence(model, *renderer);
    auto writer = io::openFrameWriter((*dir_ / "recording").string(), io::FrameFormat::kPairs,
                                      sequence.options().camera);
    // The same frames without colour: a depth-only recording (TUM layout without rgb.txt).
    auto depth_only = io::openFrameWriter((*dir_ / "depth_only").string(), io::FrameFormat::kTum,
                                          sequence.options().camera);
    for (int i = 0; i < kFrames; ++i) {
      synth::SyntheticFrame f = sequence.frame(i);
      io::RgbdFrame rgbd;
      rgbd.index = i;
      rgbd.timestamp_s = f.timestamp_s;
      rgbd.camera = f.observation.camera;
      rgbd.color =
          cv::Mat(rgbd.camera.height, rgbd.camera.width, CV_8UC3, f.color_bgr.data()).clone();
      rgbd.depth =
          cv::Mat(rgbd.camera.height, rgbd.camera.width, CV_32FC1, f.observation.depth.data())
              .clone();
      writer->write(rgbd);
      rgbd.color = cv::Mat();
      depth_only->write(rgbd);
    }
    writer->close();
    depth_only->close();
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* Examples::dir_ = nullptr;

TEST_F(Examples, TrackWritesWhatTheLibraryComputes) {
  const fs::path out = *dir_ / "track";
  const ProgramRun r =
      run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              out.string() +
              " --particles 16 --generations 6 --threads 2 --csv --overlay --overlay-every 3",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<nlohmann::json> lines = readJsonLines(out / "track.jsonl");
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
  EXPECT_TRUE(fs::exists(out / "overlay_000000.png"));
  EXPECT_TRUE(fs::exists(out / "overlay_000003.png"));

  // The same pipeline in process: frame source → builder → tracker, same options.
  const HandModel model;
  TrackerOptions to;
  to.particles = 16;
  to.generations = 6;
  to.renderer.threads = 2;
  Tracker tracker(model, to);
  ObservationBuilderOptions bo;
  bo.method = SegmentationMethod::kCombined;  // the program's default
  ObservationBuilder builder(bo);
  auto source = io::openFrameSource((*dir_ / "recording").string(), io::FrameFormat::kPairs);
  io::RgbdFrame frame;
  Observation obs;
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(source->next(frame));
    builder.build(frame.color, frame.depth, frame.camera, obs, tracker.handPrior());
    const TrackResult mine = tracker.track(obs);
    const nlohmann::json& j = lines[static_cast<std::size_t>(i)];
    EXPECT_EQ(j["frame"], i);
    EXPECT_EQ(j["state"], toString(mine.state));
    EXPECT_DOUBLE_EQ(j["energy"].get<double>(), mine.energy) << "frame " << i;
    EXPECT_DOUBLE_EQ(j["timestamp_s"].get<double>(), frame.timestamp_s);
    for (int p = 0; p < HandPose::kNumParameters; ++p) {
      EXPECT_DOUBLE_EQ(j["pose"][HandPose::parameterName(p)].get<double>(), mine.pose[p])
          << "frame " << i << " " << HandPose::parameterName(p);
    }
    ASSERT_EQ(j["keypoints"].size(), 21U);
    EXPECT_EQ(j["keypoints"][0]["name"], "wrist");
    EXPECT_FLOAT_EQ(j["keypoints"][20]["xyz_mm"][2].get<float>(), mine.keypoints[20].z());
  }
  EXPECT_EQ(lines.front()["state"], "initialising");

  // The CSV: a header and one row per frame, 5 + 27 + 63 columns.
  std::ifstream csv(out / "track.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(csv, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kFrames + 1));
  EXPECT_EQ(rows.front(), io::ResultWriter::csvHeader());
  for (const std::string& row : rows) EXPECT_EQ(std::count(row.begin(), row.end(), ','), 94);
}

TEST_F(Examples, SegmentWritesTheBuildersStages) {
  const fs::path out = *dir_ / "segment";
  const ProgramRun r =
      run(exe("HANDTRACK_SEGMENT_EXE") + " --input " + (*dir_ / "recording").string() +
              " --format pairs --output " + out.string(),
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<nlohmann::json> lines = readJsonLines(out / "segment.jsonl");
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
  ObservationBuilderOptions bo;
  bo.method = SegmentationMethod::kCombined;  // the program's default
  ObservationBuilder builder(bo);
  auto source = io::openFrameSource((*dir_ / "recording").string(), io::FrameFormat::kPairs);
  io::RgbdFrame frame;
  std::optional<HandPrior> previous;  // the program's: the previous frame's kept centroid
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(source->next(frame));
    BuildReport report;
    const Observation obs =
        builder.build(frame.color, frame.depth, frame.camera, previous, &report);
    previous =
        report.hand_found ? std::optional<HandPrior>(HandPrior(report.centroid_mm)) : std::nullopt;
    const nlohmann::json& j = lines[static_cast<std::size_t>(i)];
    EXPECT_TRUE(j["hand_found"].get<bool>());
    EXPECT_EQ(j["roi"]["x"], obs.roi.x);
    EXPECT_EQ(j["roi"]["width"], obs.roi.width);
    EXPECT_EQ(j["depth_pixels"], report.depth_pixels);
    char name[32];
    std::snprintf(name, sizeof name, "_%06d.png", i);
    for (const char* stem : {"skin", "blob", "depth", "stages"}) {
      EXPECT_TRUE(fs::exists(out / (std::string(stem) + name))) << stem << name;
    }
  }
}

// A depth-only recording (no colour) tracks with the default (combined) and the depth method:
// every frame gets a record and an overlay drawn on the depth. Needs the builder's depth
// segmentation (ObservationBuilderOptions::method).
TEST_F(Examples, TrackRunsOnADepthOnlyRecording) {
  for (const char* method : {"combined", "depth"}) {
    SCOPED_TRACE(method);
    const fs::path out = *dir_ / (std::string("track_depth_only_") + method);
    const ProgramRun r =
        run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "depth_only").string() +
                " --segmentation " + method + " --output " + out.string() +
                " --particles 16 --generations 6 --threads 2 --overlay",
            *dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("no colour"), std::string::npos) << r.err;  // the source's description
    const std::vector<nlohmann::json> lines = readJsonLines(out / "track.jsonl");
    ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
    for (int i = 0; i < kFrames; ++i) {
      EXPECT_EQ(lines[static_cast<std::size_t>(i)]["frame"], i);
      EXPECT_EQ(lines[static_cast<std::size_t>(i)]["keypoints"].size(), 21U);
      char name[32];
      std::snprintf(name, sizeof name, "overlay_%06d.png", i);
      EXPECT_TRUE(fs::exists(out / name)) << name;
    }
    EXPECT_NE(lines.back()["state"], "no_hand");
  }
}

TEST_F(Examples, SegmentRunsOnADepthOnlyRecording) {
  for (const char* method : {"combined", "depth"}) {
    SCOPED_TRACE(method);
    const fs::path out = *dir_ / (std::string("segment_depth_only_") + method);
    const ProgramRun r =
        run(exe("HANDTRACK_SEGMENT_EXE") + " --input " + (*dir_ / "depth_only").string() +
                " --segmentation " + method + " --output " + out.string(),
            *dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::vector<nlohmann::json> lines = readJsonLines(out / "segment.jsonl");
    ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
    for (int i = 0; i < kFrames; ++i) {
      EXPECT_TRUE(lines[static_cast<std::size_t>(i)]["hand_found"].get<bool>()) << i;
      char name[32];
      std::snprintf(name, sizeof name, "_%06d.png", i);
      for (const char* stem : {"skin", "blob", "depth", "stages"}) {
        EXPECT_TRUE(fs::exists(out / (std::string(stem) + name))) << stem << name;
      }
    }
  }
}

// Skin segmentation needs colour: on a depth-only recording both programs stop with one line
// (exit 1) naming the recording and the way out; a method that does not exist is a bad command
// line (exit 2) listing the choices.
TEST_F(Examples, SkinOnADepthOnlyRecordingIsAOneLineError) {
  for (const char* program : {"HANDTRACK_TRACK_EXE", "HANDTRACK_SEGMENT_EXE"}) {
    SCOPED_TRACE(program);
    ProgramRun r = run(exe(program) + " --input " + (*dir_ / "depth_only").string() +
                           " --segmentation skin --output " + (*dir_ / "skin_depth_only").string(),
                       *dir_);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("--segmentation skin"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("depth-only"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find((*dir_ / "depth_only").string()), std::string::npos) << r.err;

    r = run(exe(program) + " --input " + (*dir_ / "recording").string() +
                " --segmentation colour --output " + (*dir_ / "bad").string(),
            *dir_);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("colour"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("combined"), std::string::npos) << r.err;
  }
}

TEST_F(Examples, HelpAndBadCommandLines) {
  for (const char* program : {"HANDTRACK_TRACK_EXE", "HANDTRACK_SEGMENT_EXE"}) {
    EXPECT_EQ(run(exe(program) + " --help", *dir_).code, 0) << program;
    // A missing input, an unknown format, bad intrinsics: non-zero, one line saying why.
    ProgramRun r = run(exe(program) + " --input " + (*dir_ / "nowhere").string() + " --output " +
                           (*dir_ / "bad").string(),
                       *dir_);
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    r = run(exe(program) + " --input " + (*dir_ / "recording").string() + " --format avi", *dir_);
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.err.find("avi"), std::string::npos) << r.err;
    const fs::path bad = *dir_ / "bad_intrinsics.json";
    std::ofstream(bad)
        << R"({"width": 640, "height": 480, "fx": -5, "fy": 575, "cx": 320, "cy": 240})";
    r = run(exe(program) + " --input " + (*dir_ / "recording").string() + " --intrinsics " +
                bad.string() + " --output " + (*dir_ / "bad").string(),
            *dir_);
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.err.find("fx"), std::string::npos) << r.err;
  }
  EXPECT_NE(run(exe("HANDTRACK_TRACK_EXE") + " --particles 0 --input x", *dir_).code, 0);
}

// handtrack_calibrate writes a HandDescription that round-trips and that handtrack_track
// --hand-model tracks with; handtrack_track --calibrate writes one beside its results.
TEST_F(Examples, CalibrateWritesAHandThatTrackLoads) {
  const fs::path hand = *dir_ / "calibrated" / "hand.json";
  const fs::path report = *dir_ / "calibrated" / "report.json";
  ProgramRun r = run(exe("HANDTRACK_CALIBRATE_EXE") + " --input " + (*dir_ / "recording").string() +
                         " --output " + hand.string() + " --frames " + std::to_string(kFrames) +
                         " --threads 2 --report " + report.string(),
                     *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const HandDescription d = HandDescription::load(hand.string());
  EXPECT_NO_THROW(HandModel{d});
  EXPECT_EQ(HandDescription::fromJson(d.toJson()), d);
  EXPECT_NE(d, HandDescription::defaultRight());  // something was fitted
  // The frames are the default hand: the fit stays near it.
  EXPECT_NEAR(d.scale, 1.0, 0.1);
  std::ifstream rin(report);
  const nlohmann::json rep = nlohmann::json::parse(rin);
  EXPECT_EQ(rep["frames"], kFrames);
  EXPECT_DOUBLE_EQ(rep["scale"].get<double>(), d.scale);

  const fs::path out = *dir_ / "track_calibrated";
  r = run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              out.string() + " --hand-model " + hand.string() +
              " --particles 16 --generations 6 --threads 2",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readJsonLines(out / "track.jsonl").size(), static_cast<std::size_t>(kFrames));

  const fs::path online = *dir_ / "track_online";
  r = run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              online.string() + " --calibrate 5 --threads 2",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readJsonLines(online / "track.jsonl").size(), static_cast<std::size_t>(kFrames));
  EXPECT_NO_THROW(HandModel{HandDescription::load((online / "hand_calibrated.json").string())});
  EXPECT_NE(r.err.find("calibrated the hand on 5 frames"), std::string::npos) << r.err;
}

TEST_F(Examples, CalibrateRejectsTooFewFramesAndRecordingsWithoutAHand) {
  // Too few frames: 3 of the at least 5 needed.
  ProgramRun r = run(exe("HANDTRACK_CALIBRATE_EXE") + " --input " + (*dir_ / "recording").string() +
                         " --output " + (*dir_ / "few.json").string() + " --frames 3 --threads 2",
                     *dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("at least 5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(*dir_ / "few.json"));
  // A recording of the background alone.
  const fs::path empty = *dir_ / "empty_recording";
  {
    const CameraIntrinsics cam = synth::SequenceOptions::kinectCamera();
    auto writer = io::openFrameWriter(empty.string(), io::FrameFormat::kPairs, cam);
    for (int i = 0; i < 6; ++i) {
      io::RgbdFrame f;
      f.index = i;
      f.timestamp_s = i / 30.0;
      f.camera = cam;
      f.color = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(120, 80, 60));
      f.depth = cv::Mat(cam.height, cam.width, CV_32FC1, cv::Scalar(0.0));
      writer->write(f);
    }
    writer->close();
  }
  r = run(exe("HANDTRACK_CALIBRATE_EXE") + " --input " + empty.string() + " --output " +
              (*dir_ / "none.json").string() + " --frames 6 --threads 2",
          *dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no hand in any of the 6 frames"), std::string::npos) << r.err;
  EXPECT_EQ(run(exe("HANDTRACK_CALIBRATE_EXE") + " --help", *dir_).code, 0);
  EXPECT_EQ(run(exe("HANDTRACK_CALIBRATE_EXE") + " --input x --output y --frames 0", *dir_).code,
            2);
}

}  // namespace
}  // namespace handtrack
