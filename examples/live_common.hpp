// live_common.hpp: what handtrack_live_freenect and handtrack_live_openni2 share, so that each
// of them shows only its sensor: the command line, Ctrl-C handling and the work done on every
// registered colour + depth frame (segment, track, record, write, draw, show).
//
// A sensor program opens its device, then for every frame calls LiveTracker::process() with
// the colour image (8UC3 BGR) and the depth registered to it (32FC1, mm, 0 = no reading), and
// stops when process() returns false, stopRequested() is set (Ctrl-C) or --frames is reached.
// With --depth-only it opens no colour stream and passes an empty colour image: segmentation is
// then by depth (--segmentation depth or combined), overlays draw on the depth and --record
// writes a depth-only recording.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#ifdef HANDTRACK_LIVE_HAVE_HIGHGUI
#include <opencv2/highgui.hpp>
#endif

#include <handtrack/handtrack.hpp>

#include "online_calibration.hpp"

namespace live {

struct Options {
  bool list = false;       // --list: print the devices and exit
  std::string device;      // --device: index or URI/serial; "" = the first device
  std::string record;      // --record DIR: save the frames as an image-pair folder
  std::string output;      // --output DIR: track.jsonl (and overlays)
  std::string intrinsics;  // --intrinsics FILE: calibrated colour camera instead of the default
  std::string hand_model;  // --hand-model FILE: a HandDescription JSON (handtrack_calibrate's)
  int calibrate = 0;       // --calibrate N: fit the hand on the first N tracked frames (needs -o)
  bool calibrate_thickness = false;
  bool overlay = false;  // --overlay: DIR/overlay_NNNNNN.png
  int overlay_every = 1;
  long long frames = 0;  // 0 = until Ctrl-C
  int particles = 64, generations = 25, threads = 0;
  std::string backend = "cpu";
  bool headless = false;
  bool depth_only = false;                // --depth-only: no colour stream
  std::string segmentation = "combined";  // --segmentation skin|depth|combined
  handtrack::SegmentationMethod method = handtrack::SegmentationMethod::kCombined;
  // Read by parseOptions, before any device is opened: a bad file then ends the run before the
  // sensor starts (OpenNI2 may crash when a device is closed right after it was opened).
  std::optional<handtrack::HandDescription> hand;     // --hand-model's
  std::optional<handtrack::CameraIntrinsics> camera;  // --intrinsics'
};

// Makes the folder `dir` of `flag` (-o, --record): std::runtime_error naming both when it cannot
// be made, or when `empty` asks for a new or empty folder (a recording's) and it is not.
inline void makeFolder(const std::string& dir, const char* flag, bool empty) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::runtime_error(std::string(flag) + " " + dir + ": cannot make the folder (" +
                             (ec ? ec.message() : std::string("not a folder")) + ")");
  }
  if (empty && !fs::is_empty(dir)) {
    throw std::runtime_error(std::string(flag) + " " + dir +
                             ": the folder is not empty (a recording needs a new or empty one)");
  }
}

// Parses the command line shared by the live programs. Returns the exit code to leave with
// (0 after --help, 2 after a bad command line, 1 when --hand-model or --intrinsics cannot be
// read or a folder cannot be made), or -1 to go on.
inline int parseOptions(CLI::App& app, Options& o, int argc, char** argv, const char* program) {
  app.add_flag("--list", o.list, "List the connected devices and exit (exit code 1 if none)");
  app.add_option("--device", o.device, "Device to open: its index in --list, or its URI/serial");
  app.add_option("--frames", o.frames, "Stop after this many frames (0 = until Ctrl-C)")
      ->check(CLI::Range(0LL, 1000000000LL))
      ->capture_default_str();
  app.add_option("-o,--output", o.output, "Folder for track.jsonl (and the overlays)");
  app.add_flag("--overlay", o.overlay, "Write overlay_NNNNNN.png images of the fit (needs -o)")
      ->needs("--output");
  app.add_option("--overlay-every", o.overlay_every, "With --overlay: every N-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--record", o.record,
                 "Save the frames as an image-pair folder (handtrack_track --input replays it)");
  app.add_option("--intrinsics", o.intrinsics, "Colour camera intrinsics JSON (calibrated)");
  app.add_option("--hand-model", o.hand_model,
                 "The user's hand: a HandDescription JSON (handtrack_calibrate writes one); "
                 "default: the default right hand");
  app.add_option("--calibrate", o.calibrate,
                 "Calibrate the hand's shape on the first N tracked frames (show the hand open, "
                 "then flex each finger), fitted in the background while tracking goes on, then "
                 "track with it (writes DIR/hand_calibrated.json; needs -o); 0 = off")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--calibrate-thickness", o.calibrate_thickness,
               "With --calibrate: also fit the fingers' and palm's thickness");
  app.add_option("--particles", o.particles, "PSO particles")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--generations", o.generations, "PSO generations")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--threads", o.threads, "Renderer threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--backend", o.backend, "Renderer: cpu, gl or auto")
      ->check(CLI::IsMember({"cpu", "gl", "auto"}))
      ->capture_default_str();
  app.add_flag("--headless", o.headless, "No window, even when a display exists");
  app.add_flag("--depth-only", o.depth_only,
               "Open no colour stream: track on depth alone (needs --segmentation depth or "
               "combined)");
  app.add_option("--segmentation", o.segmentation,
                 "How the hand is found: skin (colour), depth, or combined (both; depth alone "
                 "without colour)")
      ->capture_default_str();
  app.footer(
      "Exit status: 0 when the run ended as asked (--frames reached, Ctrl-C, q or Esc, or the "
      "sensor's stream ended without --frames); 1 when the sensor cannot be opened, sends no "
      "frames mid-run (the device went away), ends before --frames were tracked, a file "
      "cannot be written, or --hand-model or --intrinsics cannot be read or the folder of -o or "
      "--record cannot be made (these before the sensor starts); 2 for a bad command line. Once "
      "the sensor runs, every exit prints the "
      "summary line, and track.jsonl holds one whole, flushed line per tracked frame.");
  try {
    app.parse(argc, argv);
    try {
      o.method = handtrack::parseSegmentationMethod(o.segmentation);
    } catch (const handtrack::InvalidArgument& e) {
      throw CLI::ValidationError("--segmentation", e.what());
    }
    if (o.depth_only && o.method == handtrack::SegmentationMethod::kSkin) {
      throw CLI::ValidationError("--segmentation",
                                 "skin needs colour; with --depth-only use depth or combined");
    }
    if (o.calibrate > 0 && o.output.empty())
      throw CLI::ValidationError("--calibrate", "needs -o DIR for hand_calibrated.json");
    if (o.calibrate_thickness && o.calibrate == 0)
      throw CLI::ValidationError("--calibrate-thickness", "needs --calibrate N (N >= 1)");
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << program << ": " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (!o.hand_model.empty()) o.hand = handtrack::HandDescription::load(o.hand_model);
    if (!o.intrinsics.empty()) o.camera = handtrack::io::readIntrinsicsJson(o.intrinsics);
    // The folders too, before the sensor opens: a failure after it would close a device that
    // has just started (OpenNI2 has died of that mid-close).
    if (!o.output.empty()) makeFolder(o.output, "-o", false);
    if (!o.record.empty()) makeFolder(o.record, "--record", true);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
  return -1;
}

// Ctrl-C (SIGINT) and SIGTERM end the loop after the current frame, so that every file is
// flushed and closed. The flag is read by other threads too (a sensor's event thread), hence a
// lock-free atomic, which a signal handler may set.
inline std::atomic<bool> stop_flag{false};
static_assert(std::atomic<bool>::is_always_lock_free);
inline void requestStop() { stop_flag = true; }
inline bool stopRequested() { return stop_flag; }
inline void installStopHandler() {
  std::signal(SIGINT, [](int) { requestStop(); });
  std::signal(SIGTERM, [](int) { requestStop(); });
}

// The per-frame work, from a registered frame to the outputs.
class LiveTracker {
 public:
  // camera: the colour camera (the depth camera with --depth-only, unless the depth is
  // registered to colour); replaced by --intrinsics when given.
  LiveTracker(const Options& o, const handtrack::CameraIntrinsics& camera, std::string program)
      : options_(o),
        program_(std::move(program)),
        camera_(o.camera ? *o.camera : camera),
        model_(o.hand ? *o.hand : handtrack::HandDescription::defaultRight()),
        tracker_(model_, trackerOptions(o)),
        builder_(builderOptions(o, model_)),
        calibration_(o.calibrate, o.calibrate_thickness, /*retrack=*/false, model_.description(),
                     o.threads, o.output, program_),
        progress_(isatty(STDERR_FILENO) != 0) {
    namespace fs = std::filesystem;
    if (!o.output.empty()) {
      fs::create_directories(o.output);
      jsonl_ = std::make_unique<handtrack::io::ResultWriter>(
          (fs::path(o.output) / "track.jsonl").string(), handtrack::io::ResultFormat::kJsonLines);
    }
    if (!o.record.empty()) {
      recorder_ =
          handtrack::io::openFrameWriter(o.record, handtrack::io::FrameFormat::kPairs, camera_);
    }
#ifdef HANDTRACK_LIVE_HAVE_HIGHGUI
    const bool display =
        std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
    window_ = display && !o.headless;
    // OpenCV's Qt backend aborts the process when DISPLAY names a display it cannot open; let
    // it fall back to drawing off screen instead (unless the user chose a Qt platform).
    if (window_) setenv("QT_QPA_PLATFORM", "xcb;wayland;offscreen", 0);
#endif
    std::cerr << program_ << ": renderer " << tracker_.renderer().info() << "\n";
    if (!o.hand_model.empty()) {
      std::cerr << program_ << ": hand model " << o.hand_model << " (hand length "
                << static_cast<int>(std::lround(handtrack::handLengthMm(model_)))
                << " mm; the default hand: 185)\n";
    }
  }

  const handtrack::CameraIntrinsics& camera() const { return camera_; }
  long long frames() const { return frames_; }

  // Tracks one frame (color 8UC3 BGR, or empty with --depth-only; depth 32FC1 mm registered to
  // it; both of camera()'s size) taken at timestamp_s. Returns false when the user closed the
  // window (q or Esc).
  bool process(const cv::Mat& color, const cv::Mat& depth, double timestamp_s) {
    // Files want strictly increasing timestamps; a sensor's clock may repeat one.
    if (last_timestamp_ && timestamp_s <= *last_timestamp_) timestamp_s = *last_timestamp_ + 1e-6;
    last_timestamp_ = timestamp_s;
    if (recorder_) {
      handtrack::io::RgbdFrame frame;
      frame.index = frames_;
      frame.timestamp_s = timestamp_s;
      frame.color = color;
      frame.depth = depth;
      frame.camera = camera_;
      recorder_->write(frame);
    }

    handtrack::TrackResult r;
    // The background fit has ended: this frame is the fit's first (takeOver()).
    if (!(calibration_.finished() && takeOver(color, depth, r))) {
      builder_.build(color, depth, camera_, observation_, tracker_.handPrior());
      tracker_.track(observation_, r);
    }
    r.frame = frames_;  // the tracker made for a --calibrate fit starts its own count
    // The N-th frame is written and drawn with the model that tracked it; then the fit starts.
    const bool calibrate_now = calibration_.add(observation_, r);
    if (r.state == handtrack::TrackerState::kTracking ||
        r.state == handtrack::TrackerState::kInitialising)
      last_pose_ = r.pose;
    else
      last_pose_.reset();  // no hand, or a fit the tracker itself gives up on (kLost)
    if (jsonl_) jsonl_->write(r, timestamp_s);

    bool keep_going = true;
    const bool write_overlay = options_.overlay && frames_ % options_.overlay_every == 0;
    if (write_overlay || window_) {
      char caption[96];
      std::snprintf(caption, sizeof caption, "frame %lld  %s  %.2f", frames_,
                    handtrack::toString(r.state), r.confidence);
      drawer_.draw(tracker_.renderer(), model_, r.pose, camera_, color, depth, caption,
                   picture_);  // one image, reused every frame
      const cv::Mat& picture = picture_;
      if (write_overlay) {
        char name[32];
        std::snprintf(name, sizeof name, "overlay_%06lld.png", frames_);
        const std::string path = (std::filesystem::path(options_.output) / name).string();
        if (!cv::imwrite(path, picture)) throw handtrack::RuntimeError("cannot write " + path);
      }
      if (window_) keep_going = show(picture);
    }
    // The fit runs in the background (seconds); the model the frames were tracked with goes on
    // tracking the sensor's frames meanwhile, and the fit takes over on the first frame after it
    // ends (takeOver()).
    if (calibrate_now) calibration_.start();

    ++frames_;
    if (progress_) {
      const double s = std::chrono::duration<double>(Clock::now() - start_).count();
      char fitting[32] = "";  // the background fit's progress while it runs
      if (calibration_.calibrating()) {
        std::snprintf(fitting, sizeof fitting, "  fitting the hand %d %%",
                      static_cast<int>(std::floor(100.0 * calibration_.progress())));
      }
      std::fprintf(stderr, "\rframe %lld  %.1f frames/s  %-12s confidence %.2f%s   ", frames_,
                   static_cast<double>(frames_) / std::max(s, 1e-9), handtrack::toString(r.state),
                   r.confidence, fitting);
    }
    return keep_going;
  }

  // Flushes and closes the files (throws if that fails) and prints a one-line summary; a fit
  // still running is waited for, so that hand_calibrated.json is written.
  void finish() {
    if (progress_ && frames_ > 0) std::fprintf(stderr, "\n");
    if (calibration_.calibrating()) {
      if (!calibration_.finished())
        std::cerr << program_ << ": the run ended during the fit; waiting for it\n";
      calibration_.wait();
    }
    if (jsonl_) jsonl_->close();
    if (recorder_) recorder_->close();
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    std::printf("tracked %lld frames in %.1f s (%.1f frames/s)%s%s\n", frames_, s,
                static_cast<double>(frames_) / std::max(s, 1e-9),
                jsonl_ ? ("; wrote " + jsonl_->path()).c_str() : "",
                recorder_ ? ("; recorded " + options_.record).c_str() : "");
    std::fputs(calibration_.summary("run").c_str(), stdout);
  }

 private:
  using Clock = std::chrono::steady_clock;

  // The background fit has ended (calibration_.finished()): unless it failed (false; said on
  // stderr, and the model there is goes on), the fit's tracker tracks this frame into `r`, from
  // the last pose the old model tracked (the frame before) and from its own initialisation, and
  // goes on from the better (OnlineShapeCalibration::takeOver). Measured against pausing for
  // the fit and initialising after it (docs/calibration.md, "Live since session 22"): over the
  // 48 cases with a 3 s fit, the frames during it tracked (by the old model) instead of lost,
  // and after it 4.84 mm mean keypoint error against 4.96 (the true model 4.82); from the old
  // pose alone three cases stay lost.
  bool takeOver(const cv::Mat& color, const cv::Mat& depth, handtrack::TrackResult& r) {
    const std::optional<handtrack::HandDescription> fit = calibration_.wait();
    if (!fit) return false;
    model_ = handtrack::HandModel(*fit);
    tracker_ = handtrack::Tracker(model_, trackerOptions(options_));
    builder_ = handtrack::ObservationBuilder(builderOptions(options_, model_));
    const handtrack::FrameTrack t = calibration_.takeOver(
        tracker_, last_pose_,
        [&](const handtrack::Tracker& tracker) -> const handtrack::Observation& {
          builder_.build(color, depth, camera_, observation_, tracker.handPrior());
          return observation_;
        });
    r = t.result;
    const long long before = frames_ - 1;
    if (r.state == handtrack::TrackerState::kNoHand) {
      std::fprintf(stderr, "%s: the fit takes over on frame %lld (no hand in it)\n",
                   program_.c_str(), frames_);
    } else if (!t.reinitialised) {
      std::fprintf(stderr,
                   "%s: the fit goes on from frame %lld's pose (the model before it tracked the "
                   "frames during the fit; confidence %.2f)\n",
                   program_.c_str(), before, r.confidence);
    } else if (last_pose_) {
      std::fprintf(stderr,
                   "%s: the fit initialises itself on frame %lld (a better fit than from frame "
                   "%lld's pose; confidence %.2f)\n",
                   program_.c_str(), frames_, before, r.confidence);
    } else {
      std::fprintf(stderr,
                   "%s: the fit initialises itself on frame %lld (frame %lld had no tracked hand; "
                   "confidence %.2f)\n",
                   program_.c_str(), frames_, before, r.confidence);
    }
    return true;
  }

  // The builder's hand length is the model's, as handtrack_track sets it for --hand-model: it
  // scales the search for a hand in a frame without a prior (docs/observation.md).
  static handtrack::ObservationBuilderOptions builderOptions(const Options& o,
                                                             const handtrack::HandModel& model) {
    handtrack::ObservationBuilderOptions bo;
    bo.method = o.method;
    bo.hand_length_mm = handtrack::handLengthMm(model);
    return bo;
  }

  static handtrack::TrackerOptions trackerOptions(const Options& o) {
    handtrack::TrackerOptions to;
    to.particles = o.particles;
    to.generations = o.generations;
    to.renderer.backend = handtrack::parseRendererBackend(o.backend);
    to.renderer.threads = o.threads;
    return to;
  }

  // Shows the overlay; false when q or Esc was pressed. A display that cannot be opened turns
  // the window off for good (one line on stderr) instead of failing.
  bool show(const cv::Mat& picture) {
#ifdef HANDTRACK_LIVE_HAVE_HIGHGUI
    try {
      cv::imshow(program_, picture);
      const int key = cv::waitKey(1);
      return key != 'q' && key != 27;
    } catch (const cv::Exception& e) {
      std::cerr << program_ << ": no window (" << e.err << "), going on headless\n";
      window_ = false;
    }
#else
    (void)picture;
#endif
    return true;
  }

  Options options_;
  std::string program_;
  handtrack::CameraIntrinsics camera_;
  handtrack::HandModel model_;
  handtrack::Tracker tracker_;
  handtrack::ObservationBuilder builder_;
  handtrack::examples::OnlineCalibration calibration_;  // --calibrate N
  cv::Mat picture_;                  // the overlay, drawn into the same image every frame
  handtrack::OverlayDrawer drawer_;  // and its work images
  handtrack::Observation observation_;
  std::unique_ptr<handtrack::io::ResultWriter> jsonl_;
  std::unique_ptr<handtrack::io::FrameWriter> recorder_;
  std::optional<double> last_timestamp_;
  // The last frame's pose, if it had a hand the tracker kept (kTracking or kInitialising).
  std::optional<handtrack::HandPose> last_pose_;
  bool window_ = false;
  bool progress_ = false;
  long long frames_ = 0;
  Clock::time_point start_ = Clock::now();
};

}  // namespace live
