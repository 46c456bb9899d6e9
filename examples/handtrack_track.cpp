// handtrack_track: tracks the hand in a recording and writes what it found.
//
//   handtrack_track --input DIR [--format auto|tum|pairs|nyu|oni] [--output out/track]
//                   [--segmentation skin|depth|combined] [--intrinsics FILE]
//                   [--overlay] [--video] [--csv] [--particles 64 --generations 25] ...
//
// Every frame goes frame source → ObservationBuilder (depth surfaces with skin evidence and a
// wrist cut by default, told the tracker's prior) → Tracker (which initialises by itself on the
// first frame with a hand and after a loss; --init POSE.json starts from a pose instead;
// --init every estimates every frame from that frame alone, for recordings whose frames are not
// consecutive, e.g. every 20th frame of a video or a set of stills) → DIR/track.jsonl (and
// track.csv with --csv; schema in docs/output.md), overlay PNGs with --overlay, DIR/overlay.avi
// (MJPEG) with --video. A progress line goes to stderr when it is a terminal. Errors: one line on
// stderr and exit code 1 (bad input data) or 2 (bad command line). A recording that fails
// mid-run (a frame's file missing or cut short, an .oni that ends early) stops the run at that
// frame with exit code 1 and one line naming the frame and how many records were written: each
// record is one whole line, written and flushed per frame, so every frame before it is on disk
// (and a run killed by SIGKILL loses at most the frame in flight).
//
// Determinism: the same input, options and --seed give byte-identical track.jsonl / track.csv
// (no timings are written), whatever --threads and --cpu-isa (tests/determinism/).
//
// --segmentation picks the builder's method (skin, depth or combined, the default), which is
// told the tracker's prior (Tracker::handPrior()). Depth-only recordings (no colour) are tracked
// with depth or combined, their overlays drawn on the depth; skin on them is an error (exit 1).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <handtrack/handtrack.hpp>

#include "online_calibration.hpp"
#include "pose_file.hpp"

namespace {

namespace ht = handtrack;

// Below this median confidence over the tracked frames the summary suggests calibrating: on
// the synthetic sequence the default hand tracking hands 0.8-1.2 x its size scores 0.51-0.68,
// the right hand 0.75-0.79 (docs/calibration.md, "Confidence against the mismatch"). Finger
// proportions alone (each finger x 0.85-1.15) do not show; noise lowers it too.
constexpr double kCalibrateHintConfidence = 0.7;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Track the hand in an RGB-D recording (TUM, image pairs, NYU, OpenNI2 .oni) and "
      "write its pose and keypoints per frame"};
  std::string input, format = "auto", intrinsics, output = "out/track", backend = "cpu";
  std::string hand = "right", init = "auto", skin_model, hand_model, segmentation = "combined";
  std::string cpu_isa = "auto";
  int threads = 0, particles = 64, generations = 25, overlay_every = 1;
  std::uint64_t seed = ht::TrackerOptions().seed;
  long long max_frames = 0;
  bool overlay = false, video = false, csv = false;
  double depth_scale = 5000.0;
  app.add_option("-i,--input", input, "Recording: a folder, or an .oni file")->required();
  app.add_option("-f,--format", format, "auto (detect), tum, pairs, nyu or oni")
      ->capture_default_str();
  app.add_option("--intrinsics", intrinsics,
                 "Camera intrinsics JSON (own format or Open3D's) overriding the recording's; "
                 "for image-pair folders its depth_unit_mm too");
  app.add_option("--segmentation", segmentation,
                 "How the hand is found: skin (colour), depth, or combined (both; depth alone "
                 "without colour)")
      ->capture_default_str();
  app.add_option("--tum-depth-scale", depth_scale, "TUM depth PNG units per metre")
      ->capture_default_str();
  app.add_option("-o,--output", output, "Folder for the results")->capture_default_str();
  app.add_option("--backend", backend, "Renderer: cpu, gl or auto")
      ->check(CLI::IsMember({"cpu", "gl", "auto"}))
      ->capture_default_str();
  app.add_option("--threads", threads, "Renderer threads (0 = all cores)")->capture_default_str();
  app.add_option("--cpu-isa", cpu_isa,
                 "CPU renderer's kernels: auto (the widest this CPU runs), avx512, avx2, sse2 "
                 "or portable (the results are the same)")
      ->check(CLI::IsMember({"auto", "avx512", "avx2", "sse2", "portable"}))
      ->capture_default_str();
  app.add_option("--seed", seed, "Seed of the tracker's random draws (same seed, same results)")
      ->capture_default_str();
  app.add_option("--particles", particles, "PSO particles")->capture_default_str();
  app.add_option("--generations", generations, "PSO generations")->capture_default_str();
  app.add_option("--hand", hand, "Which hand: right or left")
      ->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  app.add_option("--hand-model", hand_model, "A HandDescription JSON (your hand's dimensions)");
  app.add_option("--init", init,
                 "auto (estimate from the first frame), every (estimate every frame from itself "
                 "alone: frames that are not consecutive) or a pose JSON file to start from")
      ->capture_default_str();
  app.add_option("--skin-model", skin_model, "A skin model JSON (SkinDetector::save)");
  app.add_option("--frames", max_frames, "Stop after this many frames (0 = all)")
      ->capture_default_str();
  int calibrate = 0;
  app.add_option("--calibrate", calibrate,
                 "Calibrate the hand's shape on the first N tracked frames, then track the rest "
                 "with it, after tracking those N again with it (writes DIR/hand_calibrated.json); "
                 "0 = off")
      ->capture_default_str();
  bool calibrate_thickness = false;
  app.add_flag("--calibrate-thickness", calibrate_thickness,
               "With --calibrate: also fit the fingers' and palm's thickness");
  app.add_flag("--csv", csv, "Also write track.csv");
  app.add_flag("--overlay", overlay, "Write overlay_NNNNNN.png images of the fit");
  app.add_option("--overlay-every", overlay_every, "With --overlay: every N-th frame")
      ->capture_default_str();
  app.add_flag("--video", video, "Write overlay.avi (MJPEG) of the overlays");
  ht::SegmentationMethod method = ht::SegmentationMethod::kCombined;
  try {
    app.parse(argc, argv);
    try {
      method = ht::parseSegmentationMethod(segmentation);
    } catch (const ht::InvalidArgument& e) {
      throw CLI::ValidationError("--segmentation", e.what());
    }
    if (calibrate < 0) throw CLI::ValidationError("--calibrate must be >= 0");
    if (calibrate_thickness && calibrate == 0)
      throw CLI::ValidationError("--calibrate-thickness needs --calibrate N (N >= 1)");
    if (particles < 1 || generations < 1 || threads < 0 || overlay_every < 1 || max_frames < 0) {
      throw CLI::ValidationError(
          "--particles, --generations, --overlay-every must be >= 1, "
          "--threads and --frames >= 0");
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "handtrack_track: " << e.what() << " (see --help)\n";
    return 2;
  }

  // What a failure mid-run reports: how far the run got and where its records are.
  long long frames = 0;
  std::string written_to;
  try {
    namespace fs = std::filesystem;
    // The recording.
    ht::io::FrameSourceOptions so;
    so.intrinsics_path = intrinsics;
    so.tum.depth_per_metre = depth_scale;
    const ht::io::FrameFormat fmt =
        format == "auto" ? ht::io::detectFrameFormat(input) : ht::io::parseFrameFormat(format);
    std::unique_ptr<ht::io::FrameSource> source = ht::io::openFrameSource(input, fmt, so);

    // The hand, the segmentation and the tracker.
    ht::HandModel model(!hand_model.empty() ? ht::HandDescription::load(hand_model)
                        : hand == "left"    ? ht::HandDescription::defaultLeft()
                                            : ht::HandDescription::defaultRight());
    ht::ObservationBuilderOptions bo;
    bo.method = method;
    bo.hand_length_mm = ht::handLengthMm(model);  // --hand-model's own length
    ht::ObservationBuilder builder(
        bo, skin_model.empty() ? ht::SkinDetector() : ht::SkinDetector::load(skin_model));
    ht::TrackerOptions to;
    to.particles = particles;
    to.generations = generations;
    to.renderer.backend = ht::parseRendererBackend(backend);
    to.renderer.threads = threads;
    to.renderer.cpu_isa = ht::parseCpuIsa(cpu_isa);
    to.seed = seed;
    ht::Tracker tracker(model, to);
    const bool init_every = init == "every";
    // --init POSE: where tracking starts (and, after --calibrate N, where the fit's re-tracking
    // of the calibration frames starts).
    std::optional<ht::HandPose> start_pose;
    if (init != "auto" && !init_every) {
      start_pose = ht::examples::readPoseFile(init);
      tracker.reset(*start_pose);
    }

    fs::create_directories(output);
    ht::io::ResultWriter jsonl((fs::path(output) / "track.jsonl").string(),
                               ht::io::ResultFormat::kJsonLines);
    std::unique_ptr<ht::io::ResultWriter> table;
    if (csv) {
      table = std::make_unique<ht::io::ResultWriter>((fs::path(output) / "track.csv").string(),
                                                     ht::io::ResultFormat::kCsv);
    }
    written_to = jsonl.path() + (table ? " and " + table->path() : std::string());
    cv::VideoWriter movie;
    cv::Mat picture;           // the overlay, drawn into the same image every frame
    ht::OverlayDrawer drawer;  // its work images are reused every frame

    const bool progress = isatty(STDERR_FILENO) != 0;
    ht::io::RgbdFrame frame;
    ht::Observation observation;
    // --calibrate N: once, on the first N frames (online_calibration.hpp).
    ht::examples::OnlineCalibration calibration(calibrate, calibrate_thickness, !init_every,
                                                model.description(), threads, output,
                                                "handtrack_track");
    std::vector<double> tracked_confidences;
    const auto t0 = std::chrono::steady_clock::now();
    while ((max_frames == 0 || frames < max_frames) && source->next(frame)) {
      if (frame.color.empty() && method == ht::SegmentationMethod::kSkin) {
        throw ht::InvalidArgument(source->description() + ", frame " + std::to_string(frame.index) +
                                  ": has no colour (a depth-only recording), which "
                                  "--segmentation skin needs; use depth or combined");
      }
      if (frames == 0) {  // after the first frame's checks, so that an error stays one line
        std::cerr << "handtrack_track: " << source->description() << "; renderer "
                  << tracker.renderer().info() << "\n";
      }
      calibration.handOver(tracker, start_pose);  // the first frame after the calibration
      if (init_every) tracker.reset();            // no prior, and the frame initialises
      builder.build(frame.color, frame.depth, frame.camera, observation, tracker.handPrior());
      ht::TrackResult r = tracker.track(observation);
      // The recording's count: reset() (--init every, and after --calibrate N) restarts the
      // tracker's own.
      r.frame = frames;
      if (r.state == ht::TrackerState::kTracking) tracked_confidences.push_back(r.confidence);
      // The N-th frame is written and drawn with the model that tracked it; then the fit.
      const bool calibrate_now = calibration.add(observation, r);
      jsonl.write(r, frame.timestamp_s, {{"source_index", static_cast<double>(frame.index)}});
      if (table) table->write(r, frame.timestamp_s);
      if ((overlay && frames % overlay_every == 0) || video) {
        char caption[96];
        std::snprintf(caption, sizeof caption, "frame %lld  %s  confidence %.2f", frames,
                      ht::toString(r.state), r.confidence);
        drawer.draw(tracker.renderer(), model, r.pose, frame.camera, frame.color, frame.depth,
                    caption, picture);  // one image, reused every frame
        if (overlay && frames % overlay_every == 0) {
          char name[32];
          std::snprintf(name, sizeof name, "overlay_%06lld.png", frames);
          const std::string path = (fs::path(output) / name).string();
          if (!cv::imwrite(path, picture)) throw ht::RuntimeError("cannot write " + path);
        }
        if (video) {
          if (!movie.isOpened()) {
            const std::string path = (fs::path(output) / "overlay.avi").string();
            if (!movie.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                            picture.size())) {
              throw ht::RuntimeError("cannot write " + path +
                                     " (OpenCV's video writer has no MJPEG/AVI support here)");
            }
          }
          movie.write(picture);
        }
      }
      ++frames;  // frame N's record is written: a failed calibration reports it
      if (calibrate_now) {
        if (progress) std::fprintf(stderr, "\n");  // the frame's progress line ends
        model = ht::HandModel(calibration.calibrate(progress));
        tracker = ht::Tracker(model, to);
        bo.hand_length_mm = ht::handLengthMm(model);  // the rest is segmented for the fit
        builder = ht::ObservationBuilder(bo, builder.detector());
      }
      if (progress) {
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr, "\rframe %lld  %.1f frames/s  %-12s confidence %.2f  energy %.3f   ",
                     frames, static_cast<double>(frames) / s, ht::toString(r.state), r.confidence,
                     r.energy);
      }
    }
    if (progress) std::fprintf(stderr, "\n");
    jsonl.close();
    if (table) table->close();
    movie.release();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("tracked %lld frames in %.2f s (%.1f frames/s); wrote %s\n", frames, s,
                static_cast<double>(frames) / std::max(s, 1e-9), jsonl.path().c_str());
    std::fputs(calibration.summary("recording").c_str(), stdout);
    if (!tracked_confidences.empty()) {
      std::sort(tracked_confidences.begin(), tracked_confidences.end());
      const double median = tracked_confidences[tracked_confidences.size() / 2];
      if (median < kCalibrateHintConfidence && calibrate == 0 && hand_model.empty()) {
        std::printf(
            "hint: the fit stayed poor (median confidence %.2f < %.2f over the tracked frames); "
            "the default hand may not match this one (try --calibrate %lld, or "
            "handtrack_calibrate and --hand-model), or the frames are not consecutive (try "
            "--init every)\n",
            median, kCalibrateHintConfidence, std::min(120LL, std::max(1LL, frames)));
      }
    }
  } catch (const std::exception& e) {
    // Mid-run, the writers' destructors have closed their files: the records of the frames
    // before this one are whole lines on disk.
    std::cerr << "handtrack_track: " << e.what();
    if (frames > 0) {
      std::cerr << " (stopped after " << frames << " frames; their records are in " << written_to
                << ")";
    }
    std::cerr << "\n";
    return 1;
  }
  return 0;
}
