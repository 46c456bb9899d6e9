// The example programs end to end: handtrack_track and handtrack_segment on a small recording
// the test writes, their outputs parsed and compared with the library's own results for the
// same frames, --help, and bad command lines. The programs' paths are compiled in by
// tests/CMakeLists.txt (environment variables of the same names override them).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <handtrack/handtrack.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "make_oni_recording.hpp"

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
  std::string out, err;
};

// A file's bytes ("" when it does not exist).
std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a command line with stdout and stderr captured (both returned; also left in
// dir/stdout.txt and dir/stderr.txt).
ProgramRun run(const std::string& command, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string line = command + " > " + out.string() + " 2> " + err.string();
  const int status = std::system(line.c_str());
  ProgramRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readText(out);
  r.err = readText(err);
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
  static constexpr int kFarStep = 60;  // far_recording: every 60th frame of the sequence

  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("handtrack_examples_test_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // The first frames of the synthetic sequence as an image-pair recording.
    const HandModel model;
    RendererOptions ro;
    ro.backend = RendererBackend::kCpu;
    auto renderer = createRenderer(ro);
    synth::SyntheticSequence sequence(model, *renderer);
    auto writer = io::openFrameWriter((*dir_ / "recording").string(), io::FrameFormat::kPairs,
                                      sequence.options().camera);
    // The same frames without colour: a depth-only recording (TUM layout without rgb.txt).
    auto depth_only = io::openFrameWriter((*dir_ / "depth_only").string(), io::FrameFormat::kTum,
                                          sequence.options().camera);
    for (int i = 0; i < kFrames; ++i) {
      io::RgbdFrame rgbd = recordingFrame(sequence, i);
      writer->write(rgbd);
      rgbd.color = cv::Mat();
      depth_only->write(rgbd);
    }
    writer->close();
    depth_only->close();
    // A hand 1.4 x as thick as the default for the same lengths (every radius and the palm's
    // thickness), its first frames as an image-pair recording.
    ShapeParameters thick;
    thick.thickness = 1.4;
    const HandModel thick_model(thick.apply(HandDescription::defaultRight()));
    synth::SyntheticSequence thick_sequence(thick_model, *renderer);
    auto thick_writer = io::openFrameWriter((*dir_ / "thick_recording").string(),
                                            io::FrameFormat::kPairs, sequence.options().camera);
    for (int i = 0; i < kFrames; ++i) thick_writer->write(recordingFrame(thick_sequence, i));
    thick_writer->close();
    // Every 60th frame of the sequence, renumbered: frames farther apart than the tracker
    // follows (as in the SR305 recording of docs/calibration.md, "On the real frames", every
    // 20th frame of faster motion).
    auto far_writer = io::openFrameWriter((*dir_ / "far_recording").string(),
                                          io::FrameFormat::kPairs, sequence.options().camera);
    for (int i = 0; i < kFrames; ++i) {
      io::RgbdFrame rgbd = recordingFrame(sequence, kFarStep * i);
      rgbd.index = i;
      far_writer->write(rgbd);
    }
    far_writer->close();
  }
  // Frame i of `sequence` as a recording's frame: its colour and its clean depth.
  static io::RgbdFrame recordingFrame(synth::SyntheticSequence& sequence, int i) {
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
    return rgbd;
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
              online.string() + " --calibrate 5 --threads 2 --overlay --overlay-every 1",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  // Frame 4, the last of the calibration, is drawn with the model that tracked it, as a run
  // without the calibration draws it (it was drawn with the fit at that model's pose).
  const fs::path plain = *dir_ / "track_plain";
  ProgramRun p =
      run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              plain.string() + " --frames 5 --threads 2 --overlay --overlay-every 1",
          *dir_);
  ASSERT_EQ(p.code, 0) << p.err;
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    return all.str();
  };
  EXPECT_FALSE(bytes(plain / "overlay_000004.png").empty());
  EXPECT_EQ(bytes(online / "overlay_000004.png"), bytes(plain / "overlay_000004.png"));
  const std::vector<nlohmann::json> online_records = readJsonLines(online / "track.jsonl");
  EXPECT_EQ(online_records.size(), static_cast<std::size_t>(kFrames));
  // The frames after the calibration keep the recording's numbering (the tracker made for the
  // fit starts its own count again).
  for (std::size_t i = 0; i < online_records.size(); ++i)
    EXPECT_EQ(online_records[i]["frame"].get<int>(), static_cast<int>(i));
  EXPECT_NO_THROW(HandModel{HandDescription::load((online / "hand_calibrated.json").string())});
  EXPECT_NE(r.err.find("calibrated the hand on 5 frames"), std::string::npos) << r.err;
  // Once, on the first 5 frames: the frames after them are tracked, not collected again.
  EXPECT_EQ(r.err.find("calibrated the hand on", r.err.find("calibrated the hand on") + 1),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find("not calibrated"), std::string::npos) << r.out;

  // Calibrated on the whole recording: no frame follows, so nothing is tracked again, and the
  // summary does not call it uncalibrated.
  r = run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              (*dir_ / "track_whole").string() + " --calibrate " + std::to_string(kFrames) +
              " --threads 2",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("calibrated the hand on 6 frames"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("again with the fit"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("not calibrated"), std::string::npos) << r.out;

  // More frames asked for than the recording has: every frame tracked, nothing fitted, and the
  // summary says so.
  const fs::path longer = *dir_ / "track_longer";
  r = run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              longer.string() + " --calibrate " + std::to_string(kFrames + 1) + " --threads 2",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(
      r.out.find("--calibrate " + std::to_string(kFrames + 1) + ": the recording ended after " +
                 std::to_string(kFrames) + " frames; not calibrated"),
      std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(longer / "hand_calibrated.json"));
  EXPECT_EQ(readJsonLines(longer / "track.jsonl").size(), static_cast<std::size_t>(kFrames));
}

// After --calibrate N the fit takes over from a pose of its own: it tracks the N frames again
// before the next one. Started from the default model's last pose instead (until session 16),
// the fit inherited the fingers that the default model had curled to fit a hand 0.8 × its size
// and lost the hand: on this recording (the demo's 0.8 hand, 90 frames, the motion at 4 ×
// speed) frames 60–89 were 20.9 mm off on average; with the re-tracking 7.7 mm
// (docs/calibration.md, "The hand-over after --calibrate").
TEST_F(Examples, CalibrateHandsOverToTheFitWithoutLosingTheHand) {
#ifndef HANDTRACK_DEMO_EXE
  GTEST_SKIP() << "handtrack_demo was not built";
#else
  constexpr int kRecorded = 90, kCalibrate = 60;
  const fs::path rec = *dir_ / "small_hand";
  ProgramRun r = run(std::string(HANDTRACK_DEMO_EXE) + " --hand-scale 0.8 --frames " +
                         std::to_string(kRecorded) + " --threads 2 --overlay-every 0 --output " +
                         rec.string() + " --save-frames " + (rec / "frames").string(),
                     *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path out = *dir_ / "small_hand_track";
  r = run(exe("HANDTRACK_TRACK_EXE") + " --input " + (rec / "frames").string() + " --output " +
              out.string() + " --calibrate " + std::to_string(kCalibrate) + " --threads 2",
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("tracked the 60 calibration frames again with the fit"), std::string::npos)
      << r.err;

  HandDescription small = HandDescription::defaultRight();
  small.scale *= 0.8;
  const HandModel truth_model(small);
  const HandModel fit(HandDescription::load((out / "hand_calibrated.json").string()));
  RendererOptions ro;
  ro.backend = RendererBackend::kCpu;
  auto renderer = createRenderer(ro);
  synth::SequenceOptions so;
  so.frames = kRecorded;
  const synth::SyntheticSequence sequence(truth_model, *renderer, so);
  const std::vector<nlohmann::json> records = readJsonLines(out / "track.jsonl");
  ASSERT_EQ(records.size(), static_cast<std::size_t>(kRecorded));
  double sum = 0.0;
  for (int f = kCalibrate; f < kRecorded; ++f) {
    HandPose pose;
    for (int k = 0; k < HandPose::kNumParameters; ++k)
      pose[k] = records[static_cast<std::size_t>(f)]["pose"][HandPose::parameterName(k)];
    sum += eval::keypointError(fit, pose, truth_model, sequence.groundTruth(f));
  }
  EXPECT_LT(sum / (kRecorded - kCalibrate), 12.0);
#endif
}

// Frames farther apart than the tracker follows: handtrack_calibrate tracks a frame it fits
// poorly (below the tracker's lost_confidence) again from that frame's own initialisation and
// starts the calibration from the better fit; it says how many, and the report lists them with
// every frame's tracking confidence.
TEST_F(Examples, CalibrateInitialisesTheFramesItCannotFollow) {
  const fs::path report = *dir_ / "far" / "report.json";
  const ProgramRun r =
      run(exe("HANDTRACK_CALIBRATE_EXE") + " --input " + (*dir_ / "far_recording").string() +
              " --output " + (*dir_ / "far" / "hand.json").string() + " --frames " +
              std::to_string(kFrames) + " --threads 2 --report " + report.string(),
          *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("fitted better from their own initialisation"), std::string::npos) << r.err;
  std::ifstream rin(report);
  const nlohmann::json rep = nlohmann::json::parse(rin);
  ASSERT_EQ(rep["tracking_confidence"].size(), static_cast<std::size_t>(kFrames));
  ASSERT_FALSE(rep["reinitialised_frames"].empty());
  double lowest = 1.0;
  for (const auto& c : rep["tracking_confidence"]) lowest = std::min(lowest, c.get<double>());
  EXPECT_GE(lowest, TrackerOptions().lost_confidence);
  const HandDescription d = HandDescription::load((*dir_ / "far" / "hand.json").string());
  EXPECT_NEAR(d.scale, 1.0, 0.05);  // the frames are the default hand
}

// On a terminal the programs draw the fit's progress (stderr, redrawn in place), and the fit is
// the one they write without a terminal: handtrack_calibrate from ShapeCalibrator's reports,
// handtrack_track --calibrate from OnlineShapeCalibration::progress() while the fit runs on a
// thread of its own. script(1) (util-linux; Debian's essential bsdutils) gives the terminal.
TEST_F(Examples, CalibrationDrawsItsProgressOnATerminal) {
  if (std::system("script -qec true /dev/null < /dev/null > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "needs util-linux's script(1) to run a program on a terminal";
  const fs::path base = *dir_ / "progress";
  fs::create_directories(base);
  const std::string recording = (*dir_ / "recording").string();
  auto onTerminal = [&](const std::string& command) {
    return run("script -qec '" + command + "' /dev/null < /dev/null",
               base);  // the session on stdout
  };
  const std::string calibrate = exe("HANDTRACK_CALIBRATE_EXE") + " --input " + recording +
                                " --frames " + std::to_string(kFrames) + " --threads 2 --output ";
  ProgramRun t = onTerminal(calibrate + (base / "tty.json").string());
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("\rhandtrack_calibrate: fitting the hand   0 % (pass 1 of 3, round 1 of 6"),
            std::string::npos)
      << t.out;
  EXPECT_NE(t.out.find("handtrack_calibrate: fitting the hand 100 % (pass 3 of 3, last pose "
                       "searches"),
            std::string::npos)
      << t.out;
  ProgramRun p = run(calibrate + (base / "plain.json").string(), base);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.err.find("fitting the hand"), std::string::npos) << p.err;  // not a terminal
  EXPECT_EQ(HandDescription::load((base / "tty.json").string()),
            HandDescription::load((base / "plain.json").string()));

  const std::string track =
      exe("HANDTRACK_TRACK_EXE") + " --input " + recording + " --calibrate 5 --threads 2 --output ";
  t = onTerminal(track + (base / "track_tty").string());
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("\rhandtrack_track: fitting the hand 100 %"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("calibrated the hand on 5 frames"), std::string::npos) << t.out;
  p = run(track + (base / "track_plain").string(), base);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.err.find("fitting the hand"), std::string::npos) << p.err;
  EXPECT_EQ(HandDescription::load((base / "track_tty" / "hand_calibrated.json").string()),
            HandDescription::load((base / "track_plain" / "hand_calibrated.json").string()));
  EXPECT_EQ(readJsonLines(base / "track_tty" / "track.jsonl").size(),
            static_cast<std::size_t>(kFrames));
}

// A hand much thicker for its length than the model: without --thickness the scale takes the
// radii and the lengths end on their lower bound, and handtrack_calibrate says to try
// --thickness; with it, or for the default hand, it does not.
TEST_F(Examples, CalibrateHintsAtThicknessWhenTheLengthsEndOnTheirLowerBound) {
  auto calibrate = [&](const std::string& recording, const std::string& flags) {
    const ProgramRun r =
        run(exe("HANDTRACK_CALIBRATE_EXE") + " --input " + (*dir_ / recording).string() +
                " --output " + (*dir_ / "hint" / (recording + ".json")).string() + " --frames " +
                std::to_string(kFrames) + " --threads 2" + flags,
            *dir_);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out;
  };
  const std::string thick = calibrate("thick_recording", "");
  EXPECT_NE(thick.find("ended on their lower bound"), std::string::npos) << thick;
  EXPECT_NE(thick.find("try --thickness"), std::string::npos) << thick;
  const std::string fitted = calibrate("thick_recording", " --thickness");
  EXPECT_EQ(fitted.find("try --thickness"), std::string::npos) << fitted;
  const std::string plain = calibrate("recording", "");
  EXPECT_EQ(plain.find("try --thickness"), std::string::npos) << plain;
}

// handtrack_track --calibrate gives the same hint, naming --calibrate-thickness, with the
// summary; with --calibrate-thickness it fits the thickness (the written hand's radii change,
// the hint goes), and that flag without --calibrate is a command-line error.
TEST_F(Examples, TrackCalibrateFitsTheThicknessOnRequestAndHintsAtIt) {
  auto track = [&](const std::string& name, const std::string& flags) {
    const fs::path out = *dir_ / name;
    const ProgramRun r =
        run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "thick_recording").string() +
                " --output " + out.string() + " --calibrate " + std::to_string(kFrames) +
                " --threads 2" + flags,
            *dir_);
    EXPECT_EQ(r.code, 0) << r.err;
    return std::make_pair(r.out, HandDescription::load((out / "hand_calibrated.json").string()));
  };
  const auto [plain_out, plain_hand] = track("track_thick", "");
  EXPECT_NE(plain_out.find("try --calibrate-thickness"), std::string::npos) << plain_out;
  EXPECT_DOUBLE_EQ(plain_hand.palm.half_thickness,
                   HandDescription::defaultRight().palm.half_thickness);
  const auto [thick_out, thick_hand] = track("track_thick_fitted", " --calibrate-thickness");
  EXPECT_EQ(thick_out.find("try --calibrate-thickness"), std::string::npos) << thick_out;
  // The frames' hand is 1.4 x as thick: the fitted thickness factor is well above 1.
  EXPECT_GT(thick_hand.palm.half_thickness,
            1.1 * HandDescription::defaultRight().palm.half_thickness)
      << thick_out;

  const ProgramRun bad =
      run(exe("HANDTRACK_TRACK_EXE") + " --input " + (*dir_ / "recording").string() + " --output " +
              (*dir_ / "bad_thickness").string() + " --calibrate-thickness",
          *dir_);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--calibrate-thickness needs --calibrate"), std::string::npos) << bad.err;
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

// handtrack_demo --scene all --hand-scale 0.8 --save-frames writes the realistic scene of a
// smaller hand as a camera would give it: the recording's depth is the scene sensor's depth of
// that hand (holes, the wall and the body behind it), frame for frame what the library renders;
// an unknown scene or a hand scale off the model's range is a bad command line that names what
// is wrong.
TEST_F(Examples, DemoRecordsARealisticSceneOfAnotherHand) {
#ifndef HANDTRACK_DEMO_EXE
  GTEST_SKIP() << "handtrack_demo was not built";
#else
  const std::string demo = HANDTRACK_DEMO_EXE;
  const fs::path out = *dir_ / "demo_scene";
  ProgramRun r = run(demo +
                         " --scene all --hand-scale 0.8 --frames 3 --particles 8 "
                         "--generations 3 --threads 2 --overlay-every 0 --output " +
                         out.string() + " --save-frames " + (out / "frames").string(),
                     *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("scene all, hand 0.8 x the default"), std::string::npos) << r.out;
  EXPECT_EQ(readJsonLines(out / "track.jsonl").size(), 3U);

  HandDescription small = HandDescription::defaultRight();
  small.scale *= 0.8;
  const HandModel small_model(small);
  RendererOptions ro;
  ro.backend = RendererBackend::kCpu;
  auto renderer = createRenderer(ro);
  synth::SequenceOptions so;
  so.frames = 3;
  so.scene = synth::SceneOptions::all();
  synth::SyntheticSequence sequence(small_model, *renderer, so);
  auto source = io::openFrameSource((out / "frames").string(), io::FrameFormat::kPairs);
  io::RgbdFrame frame;
  int frames = 0;
  while (source->next(frame)) {
    SCOPED_TRACE("frame " + std::to_string(frames));
    const synth::SyntheticFrame truth = sequence.frame(frames);
    const cv::Mat& depth_mm = frame.depth;
    const cv::Mat expected(frame.camera.height, frame.camera.width, CV_32FC1,
                           const_cast<float*>(truth.scene_depth.data()));
    // The recording holds whole millimetres (at most); the scene's sensor gives the wall and
    // the body behind the hand, and drops readings on the hand.
    EXPECT_LE(cv::norm(depth_mm, expected, cv::NORM_INF), 0.5 + 1e-3);
    int scene_readings = 0, hand_readings = 0, dropped = 0;
    for (std::size_t p = 0; p < truth.scene_depth.size(); ++p) {
      scene_readings += truth.scene_depth[p] > 0.0F;
      hand_readings += truth.observation.depth[p] > 0.0F;
      dropped += truth.observation.depth[p] > 0.0F && truth.scene_depth[p] <= 0.0F;
    }
    EXPECT_GT(scene_readings, 10 * hand_readings);
    EXPECT_GT(dropped, 0);
    ++frames;
  }
  EXPECT_EQ(frames, 3);

  r = run(demo + " --scene nope --frames 1 --output " + out.string(), *dir_);
  EXPECT_EQ(r.code, 2);  // a bad command line
  EXPECT_NE(r.err.find("--scene: nope not in"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("kinect_depth"), std::string::npos) << r.err;
  r = run(demo + " --hand-scale 1.5 --frames 1 --output " + out.string(), *dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--hand-scale"), std::string::npos) << r.err;
#endif
}

// ---------------------------------------------------------------------------------------------
// Faults in a run and determinism (docs/reliability_faults.md): a run killed with SIGKILL leaves
// only whole records; a recording that fails mid-run stops the run at that frame with one line
// and every record before it on disk; the same seed gives byte-identical track.jsonl whatever
// the renderer's threads and kernels.

// A running program: started with posix_spawn (stdout and stderr to files in `dir`), so that
// the test knows its pid and can kill it.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& dir)
      : out_(dir / "stdout.txt"), err_(dir / "stderr.txt") {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw RuntimeError("posix_spawn " + args[0] + ": " + std::strerror(rc));
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == 0) return true;
    status_ = status;
    pid_ = -1;
    return false;
  }
  void kill(int signal) {
    if (pid_ > 0) ::kill(pid_, signal);
  }
  // Waits for the end; the raw wait status.
  int wait() {
    if (pid_ > 0) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
      status_ = status;
      pid_ = -1;
    }
    return status_;
  }
  std::string err() const { return readText(err_); }
  std::string out() const { return readText(out_); }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
  int status_ = 0;
};

// Newlines in a file (0 when it does not exist yet).
std::size_t lineCount(const fs::path& path) {
  const std::string text = readText(path);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Waits (up to `limit`) until `path` has at least `lines` lines or the child ended.
bool waitForLines(Child& child, const fs::path& path, std::size_t lines,
                  std::chrono::seconds limit = std::chrono::seconds(60)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (lineCount(path) >= lines) return true;
    if (!child.running()) return lineCount(path) >= lines;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// Every line of a JSONL file must be a whole record: it ends with a newline, parses, and has
// the schema's fields, frames 0, 1, 2, ... Returns the records.
std::vector<nlohmann::json> wholeRecords(const fs::path& path) {
  const std::string text = readText(path);
  std::vector<nlohmann::json> records;
  if (text.empty()) return records;
  EXPECT_EQ(text.back(), '\n') << path << " ends in a torn line: ..."
                               << text.substr(text.size() - std::min<std::size_t>(80, text.size()));
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      ADD_FAILURE() << path << " line " << records.size() << " is not whole JSON (" << e.what()
                    << "): " << line.substr(0, 120) << "...";
      break;
    }
    EXPECT_EQ(j["frame"], records.size()) << path;
    EXPECT_EQ(j["pose"].size(), static_cast<std::size_t>(HandPose::kNumParameters)) << path;
    EXPECT_EQ(j["keypoints"].size(), static_cast<std::size_t>(HandModel::kNumKeypoints)) << path;
    EXPECT_TRUE(j.contains("units")) << path;  // the last field: the record is complete
    records.push_back(std::move(j));
  }
  return records;
}

// Every row of a CSV file is whole: the header, then rows of its column count, each ending with
// a newline. Returns the number of data rows.
std::size_t wholeCsvRows(const fs::path& path) {
  const std::string text = readText(path);
  if (text.empty()) return 0;
  EXPECT_EQ(text.back(), '\n') << path << " ends in a torn row";
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, io::ResultWriter::csvHeader());
  const auto columns = std::count(line.begin(), line.end(), ',');
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << path << " row " << rows;
    EXPECT_EQ(line.rfind(std::to_string(rows) + ",", 0), 0U) << path << " row " << rows;
    ++rows;
  }
  return rows;
}

class ExampleFaults : public ::testing::Test {
 protected:
  static constexpr int kFrames = 40;

  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("handtrack_example_faults_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const HandModel model;
    RendererOptions ro;
    ro.backend = RendererBackend::kCpu;
    auto renderer = createRenderer(ro);
    synth::SyntheticSequence sequence(model, *renderer);
    auto writer = io::openFrameWriter(recording().string(), io::FrameFormat::kPairs,
                                      sequence.options().camera);
    for (int i = 0; i < kFrames; ++i) {
      synth::SyntheticFrame f = sequence.frame(i);
      io::RgbdFrame rgbd;
      rgbd.index = i;
      rgbd.timestamp_s = f.timestamp_s;
      rgbd.camera = f.observation.camera;
      rgbd.color = cv::Mat(rgbd.camera.height, rgbd.camera.width, CV_8UC3, f.color_bgr.data());
      rgbd.depth =
          cv::Mat(rgbd.camera.height, rgbd.camera.width, CV_32FC1, f.observation.depth.data());
      writer->write(rgbd);
      if (i < 6) {  // the first frames, for the .oni recording
        cv::Mat depth16;
        rgbd.depth.convertTo(depth16, CV_16UC1);
        oni_colors().push_back(rgbd.color.clone());
        oni_depths().push_back(depth16);
      }
    }
    writer->close();
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path recording() { return *dir_ / "recording"; }
  static std::vector<cv::Mat>& oni_colors() {
    static std::vector<cv::Mat> v;
    return v;
  }
  static std::vector<cv::Mat>& oni_depths() {
    static std::vector<cv::Mat> v;
    return v;
  }
  // A copy of the recording, to damage.
  static fs::path copyOfRecording(const std::string& name) {
    const fs::path copy = *dir_ / name;
    fs::remove_all(copy);
    fs::copy(recording(), copy, fs::copy_options::recursive);
    return copy;
  }
#ifdef HANDTRACK_LIVE_OPENNI2_EXE
  // The live OpenNI2 tests' device: the recording's depth frames as DIR/name, an .oni file that
  // OpenNI2 opens as a device (depth only: its file device cannot register depth to colour).
  static fs::path liveOni(const std::string& name) {
    const fs::path oni = *dir_ / name;
    test::writeOniRecording(oni.string(), {}, oni_depths(), 2 * std::atan(320 / 575.8),
                            2 * std::atan(240 / 575.8), 30.0);
    return oni;
  }
  // handtrack_live_openni2 on `oni`: depth only, headless, `frames` frames, two threads, small
  // PSO budgets unless `quick` is false; `extra` appended.
  static std::vector<std::string> liveOpenNi2(const fs::path& oni, const std::string& frames,
                                              const std::vector<std::string>& extra,
                                              bool quick = true) {
    std::vector<std::string> a = {HANDTRACK_LIVE_OPENNI2_EXE,
                                  "--device",
                                  oni.string(),
                                  "--depth-only",
                                  "--segmentation",
                                  "depth",
                                  "--headless",
                                  "--frames",
                                  frames,
                                  "--threads",
                                  "2"};
    if (quick) a.insert(a.end(), {"--particles", "16", "--generations", "6"});
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
#endif
  // handtrack_track's command line: small PSO budgets unless `extra` names them.
  static std::vector<std::string> track(const fs::path& input, const fs::path& output,
                                        const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {exe("HANDTRACK_TRACK_EXE"), "--input", input.string(),
                                     "--output", output.string()};
    for (const auto& [option, value] : {std::pair<std::string, std::string>{"--particles", "16"},
                                        {"--generations", "6"},
                                        {"--threads", "2"}}) {
      if (std::find(extra.begin(), extra.end(), option) == extra.end()) {
        args.insert(args.end(), {option, value});
      }
    }
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  static fs::path* dir_;
};
fs::path* ExampleFaults::dir_ = nullptr;

// SIGKILL at seeded moments, from the first record on: every line of track.jsonl and track.csv
// that is left is a whole record, frames 0..n-1, and the CSV holds the same frames as the JSONL
// or one fewer (the kill fell between the two writes).
TEST_F(ExampleFaults, AKilledTrackLeavesOnlyWholeRecords) {
  std::mt19937 rng(15);
  std::uniform_int_distribution<int> delay_ms(0, 600);
  int killed_mid_run = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const int delay = delay_ms(rng);
    SCOPED_TRACE("attempt " + std::to_string(attempt) + ", SIGKILL " + std::to_string(delay) +
                 " ms after the first record");
    const fs::path out = *dir_ / ("killed_" + std::to_string(attempt));
    fs::create_directories(out);
    Child child(track(recording(), out, {"--csv", "--particles", "64", "--generations", "25"}),
                out);
    ASSERT_TRUE(waitForLines(child, out / "track.jsonl", 1)) << child.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    child.kill(SIGKILL);
    const int status = child.wait();
    const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
    const std::size_t rows = wholeCsvRows(out / "track.csv");
    std::printf(
        "attempt %d: SIGKILL %d ms after the first record: %s, %zu JSONL records, %zu CSV "
        "rows, all whole\n",
        attempt, delay, WIFSIGNALED(status) ? "killed" : "had finished", records.size(), rows);
    EXPECT_GE(records.size(), 1U);
    EXPECT_TRUE(rows == records.size() || rows + 1 == records.size())
        << rows << " CSV rows, " << records.size() << " JSONL records";
    EXPECT_LE(records.size(), static_cast<std::size_t>(kFrames));
    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) {
      // Killed: mid-run, or after the last record while the program was ending.
      if (records.size() < static_cast<std::size_t>(kFrames)) ++killed_mid_run;
    } else {  // it finished first: then it wrote every frame
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << child.err();
      EXPECT_EQ(records.size(), static_cast<std::size_t>(kFrames));
    }
  }
  // The run takes seconds (40 frames at 64 x 25), the delays at most 0.6 s: most attempts must
  // have hit it mid-run.
  EXPECT_GE(killed_mid_run, 4);
}

// The demo recording its frames (--save-frames, the image-pair writer) killed at seeded
// moments: frames.txt lists only frames whose images are whole (images first, then the index
// line, one write, flushed per frame), every line of it and of track.jsonl is whole, and the
// recording left behind reads back up to its last listed frame.
TEST_F(ExampleFaults, AKilledRecordingListsOnlyWholeFrames) {
#ifndef HANDTRACK_DEMO_EXE
  GTEST_SKIP() << "handtrack_demo was not built";
#else
  std::mt19937 rng(1515);
  std::uniform_int_distribution<int> delay_ms(0, 400);
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int delay = delay_ms(rng);
    SCOPED_TRACE("attempt " + std::to_string(attempt) + ", SIGKILL " + std::to_string(delay) +
                 " ms after the first record");
    const fs::path out = *dir_ / ("killed_demo_" + std::to_string(attempt));
    fs::remove_all(out);
    fs::create_directories(out);
    Child child({HANDTRACK_DEMO_EXE, "--frames", "200", "--particles", "16", "--generations", "6",
                 "--threads", "2", "--overlay-every", "0", "--output", out.string(),
                 "--save-frames", (out / "frames").string()},
                out);
    ASSERT_TRUE(waitForLines(child, out / "track.jsonl", 1)) << child.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    child.kill(SIGKILL);
    const int status = child.wait();
    EXPECT_TRUE(WIFSIGNALED(status)) << "the demo finished before the kill";
    const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
    const std::string index = readText(out / "frames" / "frames.txt");
    ASSERT_FALSE(index.empty());
    EXPECT_EQ(index.back(), '\n') << "frames.txt ends in a torn line";
    std::istringstream in(index);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "# frame_number timestamp_s");
    std::size_t listed = 0;
    while (std::getline(in, line)) {
      char digits[8];
      std::snprintf(digits, sizeof digits, "%06zu", listed);
      EXPECT_EQ(line.rfind(std::string(digits) + " ", 0), 0U) << "frames.txt: " << line;
      ++listed;
    }
    // The listed frames read back (their images are whole: the reader checks PNG CRCs); the
    // frame in flight may have left images without an index line, which the reader names.
    const fs::path frames = out / "frames";
    for (const char* stem : {"color_", "depth_"}) {
      char name[32];
      std::snprintf(name, sizeof name, "%s%06zu.png", stem, listed);
      fs::remove(frames / name);  // the frame in flight, if its images were written
    }
    auto source = io::openFrameSource(frames.string(), io::FrameFormat::kPairs);
    io::RgbdFrame frame;
    std::size_t read = 0;
    while (source->next(frame)) ++read;
    EXPECT_EQ(read, listed);
    // The demo records a frame before it tracks it: one more frame listed than tracked at most.
    EXPECT_TRUE(listed == records.size() || listed == records.size() + 1)
        << listed << " frames listed, " << records.size() << " records";
    std::printf(
        "attempt %d: SIGKILL %d ms after the first record: %zu records, %zu frames "
        "listed and read back\n",
        attempt, delay, records.size(), listed);
  }
#endif
}

// A frame whose file is cut short (a copy interrupted, a full disk): the run stops at that
// frame with exit code 1 and one line naming the frame and its file, and the frames before it
// are on disk, exactly as an uninterrupted run writes them.
TEST_F(ExampleFaults, TrackStopsAtAFrameCutShortWithTheRecordsBeforeIt) {
  const fs::path input = copyOfRecording("cut_short");
  const fs::path depth = input / "depth_000005.png";
  fs::resize_file(depth, fs::file_size(depth) / 2);
  const fs::path out = *dir_ / "cut_short_out";
  fs::create_directories(out);
  Child child(track(input, out, {"--csv"}), out);
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
  EXPECT_EQ(WEXITSTATUS(status), 1) << child.err();
  const std::string err = child.err();
  // The last line is the error: the frame, the file, how many records were written.
  const std::string last = err.substr(err.rfind('\n', err.size() - 2) + 1);
  EXPECT_NE(last.find("frame 5"), std::string::npos) << last;
  EXPECT_NE(last.find(depth.string()), std::string::npos) << last;
  EXPECT_NE(last.find("stopped after 5 frames"), std::string::npos) << last;
  EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << last;
  const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
  EXPECT_EQ(records.size(), 5U);
  EXPECT_EQ(wholeCsvRows(out / "track.csv"), 5U);

  // The same five frames of the whole recording, byte for byte.
  const fs::path whole = *dir_ / "cut_short_reference";
  fs::create_directories(whole);
  Child reference(track(recording(), whole, {"--frames", "5"}), whole);
  ASSERT_EQ(reference.wait(), 0) << reference.err();
  EXPECT_EQ(readText(out / "track.jsonl"), readText(whole / "track.jsonl"));
}

// A frame that goes away while the run is under way (a recording on a disk that was unplugged,
// a folder being cleaned up): the run stops at that frame, one line, exit code 1, no crash, and
// every frame before it has its record.
TEST_F(ExampleFaults, TrackStopsAtAFrameDeletedMidRun) {
  const fs::path input = copyOfRecording("deleted");
  const fs::path out = *dir_ / "deleted_out";
  fs::create_directories(out);
  constexpr int kGone = 30;
  Child child(track(input, out), out);
  ASSERT_TRUE(waitForLines(child, out / "track.jsonl", 1)) << child.err();
  ASSERT_LT(lineCount(out / "track.jsonl"), static_cast<std::size_t>(kGone));
  fs::remove(input / "color_000030.png");
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
  EXPECT_EQ(WEXITSTATUS(status), 1) << child.err();
  const std::string err = child.err();
  EXPECT_NE(err.find("frame 30: " + (input / "color_000030.png").string() +
                     ": file does not exist (stopped after 30 frames"),
            std::string::npos)
      << err;
  EXPECT_EQ(wholeRecords(out / "track.jsonl").size(), static_cast<std::size_t>(kGone));
}

// An .oni recording cut short (a copy interrupted) or damaged in the middle: OpenNI2's player
// refuses it at open, or the run stops at the first frame it cannot read; either way one line
// naming the file, exit code 1, no crash, and whole records for the frames read.
TEST_F(ExampleFaults, TrackOnAnOniCutShortOrDamagedEndsWithOneLine) {
  if (!io::formatAvailable(io::FrameFormat::kOni)) {
    GTEST_SKIP() << "libhandtrack was built without OpenNI2";
  }
  const fs::path oni = *dir_ / "whole.oni";
  // The synthetic camera (fx = fy = 575.8, 640x480) as fields of view.
  test::writeOniRecording(oni.string(), oni_colors(), oni_depths(), 2 * std::atan(320 / 575.8),
                          2 * std::atan(240 / 575.8), 30.0);
  const auto size = fs::file_size(oni);
  const auto fraction = [&](double f) {
    return static_cast<std::uintmax_t>(static_cast<double>(size) * f);
  };
  struct Damage {
    std::string what;
    std::uintmax_t cut_to;      // 0 = not cut
    std::uintmax_t zeros_from;  // 0 = no zeros
  };
  for (const Damage& d :
       {Damage{"cut to 95 %", fraction(0.95), 0}, Damage{"cut to 60 %", fraction(0.6), 0},
        Damage{"cut to 20 %", fraction(0.2), 0}, Damage{"zeros over 60-70 %", 0, fraction(0.6)},
        Damage{"zeros over 30-40 %", 0, fraction(0.3)}}) {
    SCOPED_TRACE(d.what);
    const fs::path damaged = *dir_ / "damaged.oni";
    fs::copy_file(oni, damaged, fs::copy_options::overwrite_existing);
    if (d.cut_to > 0) fs::resize_file(damaged, d.cut_to);
    if (d.zeros_from > 0) {
      std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(d.zeros_from));
      const std::string zeros(size / 10, '\0');
      f.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
      ASSERT_TRUE(f.good());
    }
    const fs::path out = *dir_ / "oni_out";
    fs::remove_all(out);
    fs::create_directories(out);
    Child child(track(damaged, out), out);
    const int status = child.wait();
    const std::string err = child.err();
    ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << err;
    const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
    const std::string last = err.substr(err.rfind('\n', err.size() - 2) + 1);
    if (WEXITSTATUS(status) == 0) {  // the player ended the stream early without an error
      EXPECT_LT(records.size(), oni_depths().size()) << err;
    } else {
      EXPECT_EQ(WEXITSTATUS(status), 1) << err;
      EXPECT_NE(last.find(damaged.string()), std::string::npos) << err;
      if (!records.empty()) {
        EXPECT_NE(last.find("stopped after " + std::to_string(records.size()) + " frames"),
                  std::string::npos)
            << err;
      }
    }
    std::printf("%s: exit %d, %zu records; %s", d.what.c_str(), WEXITSTATUS(status), records.size(),
                last.c_str());
  }
}

// The live OpenNI2 program's loop when its device goes away: OpenNI2 opens an .oni file as a
// device (played in real time, in a loop), so a damaged one stops delivering frames mid-run as
// an unplugged sensor does. The program must print its summary, then one line naming the last
// frame tracked, exit with 1, and leave a whole record per tracked frame; a whole recording runs
// to --frames and exits with 0.
TEST_F(ExampleFaults, LiveOpenNi2EndsCleanlyWhenItsDeviceStopsSendingFrames) {
#ifndef HANDTRACK_LIVE_OPENNI2_EXE
  GTEST_SKIP() << "handtrack_live_openni2 was not built (OpenNI2 not found)";
#else
  const fs::path oni = liveOni("live.oni");
  const auto size = fs::file_size(oni);
  const auto live = [&](const fs::path& device, const fs::path& out, const char* frames) {
    fs::remove_all(out);
    fs::create_directories(out);
    return liveOpenNi2(device, frames, {"--output", out.string()});
  };
  {  // The whole recording: --frames reached, exit 0.
    const fs::path out = *dir_ / "live_whole";
    Child child(live(oni, out, "4"), out);
    const int status = child.wait();
    ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
    ASSERT_EQ(WEXITSTATUS(status), 0) << child.err();
    EXPECT_NE(child.out().find("tracked 4 frames"), std::string::npos) << child.out();
    EXPECT_EQ(wholeRecords(out / "track.jsonl").size(), 4U);
  }
  // Damaged in the middle: the player stops delivering frames.
  const fs::path damaged = *dir_ / "live_damaged.oni";
  fs::copy_file(oni, damaged, fs::copy_options::overwrite_existing);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size * 6 / 10));
    const std::string zeros(size / 10, '\0');
    f.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
    ASSERT_TRUE(f.good());
  }
  const fs::path out = *dir_ / "live_damaged";
  Child child(live(damaged, out, "1000"), out);
  const int status = child.wait();
  const std::string err = child.err(), summary = child.out();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << err;
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
  ASSERT_GE(records.size(), 1U) << err;
  const std::string n = std::to_string(records.size());
  EXPECT_NE(summary.find("tracked " + n + " frames"), std::string::npos) << summary;
  EXPECT_NE(err.find("no frames from '" + damaged.string() + "' for 2 s after frame " +
                     std::to_string(records.size() - 1) + " (" + n + " frames tracked"),
            std::string::npos)
      << err;
  std::printf("damaged .oni as a live device: exit %d, %s records; %s", WEXITSTATUS(status),
              n.c_str(), err.substr(err.rfind('\n', err.size() - 2) + 1).c_str());
#endif
}

// The live programs track with the user's hand (--hand-model, a HandDescription JSON such as
// handtrack_calibrate writes): every record's keypoints are that hand's. The palm is rigid, so
// the distance from the wrist to the middle finger's MCP keypoint is the model's in any pose: a
// hand 0.8 x the default gives 0.8 x the default's. A file that cannot be read exits 1 naming it,
// before the sensor starts.
TEST_F(ExampleFaults, LiveOpenNi2TracksWithTheUsersHandModel) {
#ifndef HANDTRACK_LIVE_OPENNI2_EXE
  GTEST_SKIP() << "handtrack_live_openni2 was not built (OpenNI2 not found)";
#else
  const fs::path oni = liveOni("live_hand.oni");
  HandDescription small = HandDescription::defaultRight();
  small.scale *= 0.8;
  const fs::path hand = *dir_ / "small_hand.json";
  small.save(hand.string());
  const auto live = [&](const fs::path& model, const fs::path& out) {
    fs::remove_all(out);
    fs::create_directories(out);
    return liveOpenNi2(oni, "3", {"--hand-model", model.string(), "--output", out.string()});
  };
  const auto palm = [](const HandModel& m, const HandPose& pose) {
    std::vector<Eigen::Vector3f> k(HandModel::kNumKeypoints);
    m.computeKeypoints(&pose, 1, k.data());
    return (k[9] - k[0]).norm();  // wrist to middle MCP
  };
  const HandModel small_model(small), default_model;
  const double want = static_cast<double>(palm(small_model, small_model.defaultPose()));
  ASSERT_NEAR(want, 0.8 * static_cast<double>(palm(default_model, default_model.defaultPose())),
              1e-3);

  const fs::path out = *dir_ / "live_hand";
  Child child(live(hand, out), out);
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
  ASSERT_EQ(WEXITSTATUS(status), 0) << child.err();
  EXPECT_NE(child.err().find("hand model " + hand.string()), std::string::npos) << child.err();
  const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
  ASSERT_EQ(records.size(), 3U);
  for (const nlohmann::json& r : records) {
    const auto& k = r["keypoints"];
    ASSERT_EQ(k[0]["name"], "wrist");
    ASSERT_EQ(k[9]["name"], "middle_finger_mcp");
    Eigen::Vector3d d;
    for (int i = 0; i < 3; ++i)
      d[i] = k[9]["xyz_mm"][i].get<double>() - k[0]["xyz_mm"][i].get<double>();
    EXPECT_NEAR(d.norm(), want, 0.01) << "frame " << r["frame"];
  }

  const fs::path missing = *dir_ / "no_such_hand.json";
  Child bad(live(missing, *dir_ / "live_no_hand"), *dir_ / "live_no_hand");
  const int bad_status = bad.wait();
  ASSERT_TRUE(WIFEXITED(bad_status)) << "ended by a signal: " << bad.err();
  EXPECT_EQ(WEXITSTATUS(bad_status), 1) << bad.err();
  EXPECT_NE(bad.err().find(missing.string()), std::string::npos) << bad.err();
#endif
}

// --calibrate N live: the first N frames are tracked with the default hand, the fit runs in the
// background while the default hand tracks on, is written to DIR/hand_calibrated.json, and
// takes over from the last pose tracked before it ended (no re-tracking of the N frames); every
// frame is tracked and the records keep the stream's numbering. Without -o there is nowhere to
// write the fit: a bad command line.
TEST_F(ExampleFaults, LiveOpenNi2CalibratesOnTheFirstFrames) {
#ifndef HANDTRACK_LIVE_OPENNI2_EXE
  GTEST_SKIP() << "handtrack_live_openni2 was not built (OpenNI2 not found)";
#else
  const fs::path oni = liveOni("live_calibrate.oni");
  const fs::path out = *dir_ / "live_calibrate";
  fs::remove_all(out);
  fs::create_directories(out);
  // 240 frames: 8 s of the device's 30 frames/s (the .oni repeats), time for the fit of 5
  // frames (3-6 s on 2 cores while tracking) to end during the run and hand over; a machine too
  // slow for that (the sanitizer builds) ends the run during the fit, which is then waited for.
  Child child(liveOpenNi2(oni, "240", {"--calibrate", "5", "--output", out.string()}, false), out);
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
  ASSERT_EQ(WEXITSTATUS(status), 0) << child.err();
  const std::string& err = child.err();
  const auto started = err.find("fitting the hand on 5 frames in the background");
  const auto calibrated = err.find("calibrated the hand on 5 frames");
  ASSERT_NE(started, std::string::npos) << err;
  ASSERT_NE(calibrated, std::string::npos) << err;
  EXPECT_LT(started, calibrated) << err;
  EXPECT_EQ(err.find("calibration frames again"), std::string::npos) << err;
  EXPECT_EQ(child.out().find("not calibrated"), std::string::npos) << child.out();
  // The fit takes over on a frame after the N-th, from the pose of the frame before or
  // initialising itself (whichever fits it better), or the run ends first.
  std::size_t handed = std::string::npos;
  long long take_over = -1;  // the frame the fit tracks first
  struct Line {
    std::string text;
    int frame_offset;  // from the frame the line names to the take-over's
  };
  for (const Line& line :
       {Line{"the fit goes on from frame ", 1}, Line{"the fit initialises itself on frame ", 0},
        Line{"the fit takes over on frame ", 0}}) {
    const auto at = err.find(line.text);
    if (at == std::string::npos) continue;
    EXPECT_EQ(handed, std::string::npos) << err;  // once
    handed = at;
    take_over = std::stoll(err.substr(at + line.text.size())) + line.frame_offset;
  }
  const auto waited = err.find("the run ended during the fit; waiting for it");
  EXPECT_NE(handed == std::string::npos, waited == std::string::npos) << err;  // one of them
  if (handed != std::string::npos) {
    EXPECT_GT(handed, calibrated) << err;
    EXPECT_GE(take_over, 6) << err;  // after the N-th frame, which started the fit
    EXPECT_LT(take_over, 240) << err;
    std::cout << err.substr(handed, err.find('\n', handed) - handed) << "\n";
  } else {
    std::cout << "the run ended during the fit\n";
  }
  const HandDescription fit = HandDescription::load((out / "hand_calibrated.json").string());
  EXPECT_NO_THROW(HandModel{fit});
  EXPECT_NEAR(fit.scale, 1.0, 0.1);  // the frames show the default hand
  // Every frame is tracked, during the fit too (wholeRecords checks frame == 0, 1, ...).
  const std::vector<nlohmann::json> records = wholeRecords(out / "track.jsonl");
  EXPECT_EQ(records.size(), 240U);

  Child bad({HANDTRACK_LIVE_OPENNI2_EXE, "--device", oni.string(), "--calibrate", "5"}, out);
  const int bad_status = bad.wait();
  ASSERT_TRUE(WIFEXITED(bad_status));
  EXPECT_EQ(WEXITSTATUS(bad_status), 2) << bad.err();
  EXPECT_NE(bad.err().find("needs -o DIR"), std::string::npos) << bad.err();
#endif
}

// --calibrate N live on a device that shows no hand: the background fit fails, which is said
// on stderr and in the summary, nothing is written, and tracking goes on to the end (exit 0).
TEST_F(ExampleFaults, LiveOpenNi2GoesOnWhenTheCalibrationFails) {
#ifndef HANDTRACK_LIVE_OPENNI2_EXE
  GTEST_SKIP() << "handtrack_live_openni2 was not built (OpenNI2 not found)";
#else
  const fs::path oni = *dir_ / "live_no_hand.oni";
  const std::vector<cv::Mat> empty(3, cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)));
  test::writeOniRecording(oni.string(), {}, empty, 2 * std::atan(320 / 575.8),
                          2 * std::atan(240 / 575.8), 30.0);
  const fs::path out = *dir_ / "live_no_hand";
  fs::remove_all(out);
  fs::create_directories(out);
  Child child(liveOpenNi2(oni, "60", {"--calibrate", "5", "--output", out.string()}), out);
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
  ASSERT_EQ(WEXITSTATUS(status), 0) << child.err();
  const auto failed = child.err().find("the calibration failed: ");
  ASSERT_NE(failed, std::string::npos) << child.err();
  EXPECT_NE(child.err().find("no hand in any of the 5 frames", failed), std::string::npos)
      << child.err();
  EXPECT_NE(child.err().find("tracking goes on with the model it has", failed), std::string::npos)
      << child.err();
  EXPECT_NE(child.out().find("--calibrate 5: not calibrated: "), std::string::npos) << child.out();
  EXPECT_FALSE(fs::exists(out / "hand_calibrated.json"));
  EXPECT_EQ(wholeRecords(out / "track.jsonl").size(), 60U);
#endif
}

// The live programs make their folders (-o, --record) before the sensor opens, as they read
// --hand-model and --intrinsics: a folder that cannot be made, or a --record folder that is not
// empty, exits 1 naming it, and the device is never opened (no renderer line, which the tracker
// prints once the sensor runs).
TEST_F(ExampleFaults, LiveOpenNi2MakesItsFoldersBeforeTheSensorStarts) {
#ifndef HANDTRACK_LIVE_OPENNI2_EXE
  GTEST_SKIP() << "handtrack_live_openni2 was not built (OpenNI2 not found)";
#else
  const fs::path oni = liveOni("live_folders.oni");
  const fs::path file = *dir_ / "a_file";
  std::ofstream(file) << "not a folder\n";
  const fs::path full = *dir_ / "full_record";
  fs::create_directories(full);
  std::ofstream(full / "frame_0.txt") << "taken\n";
  const fs::path out = *dir_ / "live_folders";
  fs::remove_all(out);
  struct Case {
    std::vector<std::string> extra;
    std::string message;
  };
  const fs::path under_file = file / "out";
  for (const Case& c : {Case{{"--output", under_file.string()},
                             "-o " + under_file.string() + ": cannot make the folder"},
                        Case{{"--output", out.string(), "--record", full.string()},
                             "--record " + full.string() + ": the folder is not empty"}}) {
    Child child(liveOpenNi2(oni, "2", c.extra), *dir_);
    const int status = child.wait();
    ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal: " << child.err();
    EXPECT_EQ(WEXITSTATUS(status), 1) << child.err();
    EXPECT_NE(child.err().find(c.message), std::string::npos) << child.err();
    EXPECT_EQ(child.err().find("renderer "), std::string::npos) << child.err();
  }
#endif
}

// The determinism matrix of handtrack_track: the same seed gives the same bytes (track.jsonl
// holds no timings) across runs and renderer threads 1 / 2 / 4, within each CPU kernel; another
// seed gives other bytes (so the comparison can fail). Across the kernels (AVX-512 / AVX2 /
// SSE2) the depth term is summed in lanes of 16 / 8 / 4 floats, so its sums differ in the last
// bits (the renderer promises 1e-5 relative, Renderer.SumsEqualTheNaiveReference): energies and
// confidences agree to that bound, everything else (states, poses, keypoints) is identical.
TEST_F(ExampleFaults, TrackIsByteIdenticalAcrossRunsAndThreadsAndBoundedAcrossKernels) {
  const auto jsonlOf = [&](const std::string& name, std::vector<std::string> extra) {
    const fs::path out = *dir_ / ("determinism_" + name);
    fs::create_directories(out);
    extra.insert(extra.end(), {"--frames", "10"});
    Child child(track(recording(), out, extra), out);
    EXPECT_EQ(child.wait(), 0) << name << ": " << child.err();
    return readText(out / "track.jsonl");
  };
  std::vector<std::string> kernels;
  for (const char* isa : {"avx512", "avx2", "sse2"}) {
    RendererOptions ro;
    ro.backend = RendererBackend::kCpu;
    ro.cpu_isa = parseCpuIsa(isa);
    try {
      (void)createRenderer(ro);
      kernels.emplace_back(isa);
    } catch (const RuntimeError& e) {
      std::printf("this CPU lacks %s, not compared: %s\n", isa, e.what());
    }
  }
  ASSERT_FALSE(kernels.empty());
  std::vector<std::string> per_kernel;
  for (const std::string& isa : kernels) {
    SCOPED_TRACE(isa + " kernels");
    const std::string reference = jsonlOf(isa + "_1", {"--cpu-isa", isa, "--threads", "1"});
    ASSERT_EQ(std::count(reference.begin(), reference.end(), '\n'), 10);
    EXPECT_TRUE(jsonlOf(isa + "_again", {"--cpu-isa", isa, "--threads", "1"}) == reference)
        << "a second run differs";
    for (const char* threads : {"2", "4"}) {
      EXPECT_TRUE(jsonlOf(isa + "_" + threads, {"--cpu-isa", isa, "--threads", threads}) ==
                  reference)
          << threads << " renderer threads differ from 1";
    }
    per_kernel.push_back(reference);
  }
  EXPECT_FALSE(jsonlOf("seed_2", {"--cpu-isa", kernels[0], "--threads", "1", "--seed", "2"}) ==
               per_kernel[0])
      << "another seed gives the same bytes";

  // Across kernels: equal but for energy and confidence, and those within 1e-5 relative.
  const auto records = [](const std::string& text) {
    std::vector<nlohmann::json> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
    return out;
  };
  const std::vector<nlohmann::json> base = records(per_kernel[0]);
  for (std::size_t k = 1; k < kernels.size(); ++k) {
    SCOPED_TRACE(kernels[k] + " against " + kernels[0]);
    const std::vector<nlohmann::json> other = records(per_kernel[k]);
    ASSERT_EQ(other.size(), base.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < base.size(); ++i) {
      nlohmann::json a = base[i], b = other[i];
      for (const char* field : {"energy", "confidence"}) {
        const double x = a[field].get<double>(), y = b[field].get<double>();
        const double relative = std::abs(x - y) / std::max(std::abs(x), 1e-12);
        worst = std::max(worst, relative);
        EXPECT_LE(relative, 1e-5) << "frame " << i << " " << field << ": " << x << " vs " << y;
        a.erase(field);
        b.erase(field);
      }
      EXPECT_EQ(a, b) << "frame " << i << " differs beyond energy and confidence";
    }
    std::printf("%s vs %s: largest relative energy / confidence difference %.2e\n",
                kernels[k].c_str(), kernels[0].c_str(), worst);
  }
}

}  // namespace
}  // namespace handtrack
