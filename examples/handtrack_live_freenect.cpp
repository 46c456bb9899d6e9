// handtrack_live_freenect: tracks a hand live from a Kinect v1 through libfreenect.
//
//   handtrack_live_freenect --list
//   handtrack_live_freenect [--device N|SERIAL] [-o out/live [--overlay]] [--record DIR]
//                           [--frames N] [--headless] [--depth-only]
//                           [--segmentation skin|depth|combined] [--particles 64 ...] ...
//
// libfreenect delivers colour and depth in callbacks, from a thread that pumps its USB events;
// the main thread takes the newest colour + depth pair, so that tracking slower than 30 frames/s
// drops frames instead of falling behind. Depth is requested registered to the colour camera,
// in mm (FREENECT_DEPTH_REGISTERED); the colour camera is a Kinect v1's (fx = fy = 525,
// cx = 319.5, cy = 239.5; --intrinsics for a calibrated one). --depth-only starts no video
// stream: frames are tracked on depth alone (the depth is still registered to the colour
// camera, whose intrinsics apply). The window shows the fit when a
// display exists (q or Esc quits), Ctrl-C stops cleanly, files are closed and flushed.
//
// The stream ending (the Kinect unplugged, the end of a fakenect replay) ends the run cleanly:
// the summary line and track.jsonl flushed (a whole record per tracked frame), then exit code 0
// without --frames, or 1 with one line "stopped sending frames after K of N" when --frames N
// were asked for and fewer came; no frames for 5 s mid-run is exit code 1 as well.
//
// Without a Kinect, libfreenect's replay library plays a recording instead:
//   fakenect RECORDING_DIR handtrack_live_freenect --headless -o out/replay
// fakenect 0.5 (Debian 12) replays only raw 11-bit disparity (FREENECT_DEPTH_11BIT): that is
// converted to mm here, see rawDisparityToMm().
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <libfreenect.h>
#include <opencv2/imgproc.hpp>

#include "live_common.hpp"

namespace {

constexpr const char* kProgram = "handtrack_live_freenect";
constexpr int kWidth = 640, kHeight = 480;

// The newest colour and depth frame, written by libfreenect's callbacks.
struct Latest {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::uint8_t> rgb = std::vector<std::uint8_t>(kWidth * kHeight * 3);
  std::vector<std::uint16_t> depth = std::vector<std::uint16_t>(kWidth * kHeight);
  bool new_rgb = false, new_depth = false;
  bool ended = false;  // the event loop stopped (device gone, or the end of a fakenect replay)
};

void onVideo(freenect_device* dev, void* rgb, std::uint32_t /*timestamp*/) {
  auto& latest = *static_cast<Latest*>(freenect_get_user(dev));
  const std::lock_guard<std::mutex> lock(latest.mutex);
  std::memcpy(latest.rgb.data(), rgb, latest.rgb.size());
  latest.new_rgb = true;
  latest.changed.notify_one();
}

void onDepth(freenect_device* dev, void* depth, std::uint32_t /*timestamp*/) {
  auto& latest = *static_cast<Latest*>(freenect_get_user(dev));
  const std::lock_guard<std::mutex> lock(latest.mutex);
  std::memcpy(latest.depth.data(), depth, latest.depth.size() * sizeof(std::uint16_t));
  latest.new_depth = true;
  latest.changed.notify_one();
}

// Raw 11-bit Kinect disparity to mm by the standard formula of the OpenKinect wiki (Nicolas
// Burrus's calibration): z = 1 / (raw · −0.0030711016 + 3.3309495161) m; 2047 = no reading.
// Only fakenect's raw replays need it: libfreenect's own registration tables would need the
// device's calibration, which a fakenect 0.5 recording does not hold. Raw depth from a real
// Kinect is seen by the IR camera, not registered to colour; the recordings the tests write
// are rendered registered.
float rawDisparityToMm(std::uint16_t raw) {
  if (raw >= 2047) return 0.0F;
  const double inverse_m = 3.3309495161 - 0.0030711016 * raw;
  return inverse_m > 0.0 ? static_cast<float>(1000.0 / inverse_m) : 0.0F;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Track a hand live from a Kinect v1 (libfreenect)"};
  live::Options options;
  if (const int rc = live::parseOptions(app, options, argc, argv, kProgram); rc >= 0) return rc;

  freenect_context* context = nullptr;
  if (freenect_init(&context, nullptr) < 0) {
    std::cerr << kProgram << ": cannot initialise libfreenect (no USB access?)\n";
    return 1;
  }
  freenect_select_subdevices(context, FREENECT_DEVICE_CAMERA);
  const int devices = freenect_num_devices(context);
  if (devices <= 0) {
    std::cerr << kProgram << ": no Kinect found (plugged in? udev rules for USB access?)\n";
    freenect_shutdown(context);
    return 1;
  }
  if (options.list) {
    for (int i = 0; i < devices; ++i) std::cout << i << ": Kinect v1 (libfreenect)\n";
    freenect_shutdown(context);
    return 0;
  }

  // --device: an index, or a camera serial number.
  freenect_device* device = nullptr;
  const std::string& id = options.device;
  const bool by_index = id.size() < 6 && id.find_first_not_of("0123456789") == std::string::npos;
  const int index = by_index && !id.empty() ? std::stoi(id) : 0;
  if (by_index && index >= devices) {
    std::cerr << kProgram << ": no device " << index << " (" << devices << " found, see --list)\n";
    freenect_shutdown(context);
    return 1;
  }
  if ((by_index ? freenect_open_device(context, &device, index)
                : freenect_open_device_by_camera_serial(context, &device, id.c_str())) < 0) {
    std::cerr << kProgram << ": cannot open Kinect '" << (id.empty() ? "0" : id) << "'\n";
    freenect_shutdown(context);
    return 1;
  }

  // Registered depth in mm when the library offers it (every real Kinect v1 does); fakenect
  // 0.5 offers raw 11-bit only, and asking it for a mode it lacks aborts, hence the search.
  freenect_frame_mode depth_mode{};
  for (int i = 0; i < freenect_get_depth_mode_count(); ++i) {
    const freenect_frame_mode m = freenect_get_depth_mode(i);
    if (!m.is_valid || m.resolution != FREENECT_RESOLUTION_MEDIUM) continue;
    if (m.depth_format == FREENECT_DEPTH_REGISTERED ||
        (m.depth_format == FREENECT_DEPTH_11BIT && !depth_mode.is_valid)) {
      depth_mode = m;
    }
  }
  const bool registered =
      depth_mode.is_valid && depth_mode.depth_format == FREENECT_DEPTH_REGISTERED;
  Latest latest;
  if (!depth_mode.is_valid || freenect_set_depth_mode(device, depth_mode) < 0 ||
      (!options.depth_only &&
       freenect_set_video_mode(
           device, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB)) < 0)) {
    std::cerr << kProgram << ": the Kinect has no 640x480 "
              << (options.depth_only ? "depth" : "RGB + depth") << " mode\n";
    freenect_close_device(device);
    freenect_shutdown(context);
    return 1;
  }
  freenect_set_user(device, &latest);
  if (!options.depth_only) freenect_set_video_callback(device, onVideo);
  freenect_set_depth_callback(device, onDepth);
  if ((!options.depth_only && freenect_start_video(device) < 0) ||
      freenect_start_depth(device) < 0) {
    std::cerr << kProgram << ": cannot start the Kinect's streams\n";
    freenect_close_device(device);
    freenect_shutdown(context);
    return 1;
  }

  // libfreenect's events are pumped on their own thread so that no USB transfer waits for the
  // tracker.
  live::installStopHandler();
  std::thread events([&] {
    timeval timeout{0, 100000};
    while (!live::stopRequested()) {
      if (freenect_process_events_timeout(context, &timeout) < 0) break;
    }
    const std::lock_guard<std::mutex> lock(latest.mutex);
    latest.ended = true;
    latest.changed.notify_one();
  });

  int rc = 0;
  try {
    live::LiveTracker tracker(options, {525.0, 525.0, 319.5, 239.5, kWidth, kHeight}, kProgram);
    cv::Mat rgb(kHeight, kWidth, CV_8UC3), raw(kHeight, kWidth, CV_16UC1);
    cv::Mat color, depth(kHeight, kWidth, CV_32FC1);
    const auto start = std::chrono::steady_clock::now();
    auto waiting_since = start;
    bool ended = false;
    std::string stream_error;  // no frames for 5 s mid-run
    while (!live::stopRequested() && (options.frames == 0 || tracker.frames() < options.frames)) {
      {
        std::unique_lock<std::mutex> lock(latest.mutex);
        // With --depth-only no colour comes: a new depth frame is a frame.
        const auto complete = [&] {
          return (latest.new_rgb || options.depth_only) && latest.new_depth;
        };
        latest.changed.wait_for(lock, std::chrono::milliseconds(100),
                                [&] { return complete() || latest.ended; });
        if (latest.ended) {
          ended = true;
          break;
        }
        if (!complete()) {  // woken by the timeout: check Ctrl-C
          if (std::chrono::steady_clock::now() - waiting_since > std::chrono::seconds(5)) {
            stream_error = "no frames from the Kinect for 5 s after " +
                           std::to_string(tracker.frames()) + " frames tracked";
            break;
          }
          continue;
        }
        std::memcpy(rgb.data, latest.rgb.data(), latest.rgb.size());
        std::memcpy(raw.data, latest.depth.data(), latest.depth.size() * sizeof(std::uint16_t));
        latest.new_rgb = latest.new_depth = false;
      }
      const double t =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!options.depth_only) cv::cvtColor(rgb, color, cv::COLOR_RGB2BGR);  // else stays empty
      if (registered) {
        raw.convertTo(depth, CV_32F);  // already mm, 0 = no reading
      } else {
        for (int i = 0; i < kWidth * kHeight; ++i) {
          depth.ptr<float>()[i] = rawDisparityToMm(raw.ptr<std::uint16_t>()[i]);
        }
      }
      if (!tracker.process(color, depth, t)) break;
      waiting_since = std::chrono::steady_clock::now();
    }
    tracker.finish();  // the summary line; track.jsonl closed
    if (!stream_error.empty()) {
      std::cerr << kProgram << ": " << stream_error << "\n";
      rc = 1;
    } else if (ended && options.frames > 0 && tracker.frames() < options.frames) {
      std::cerr << kProgram << ": the Kinect stopped sending frames after " << tracker.frames()
                << " of " << options.frames << "\n";
      rc = 1;
    } else if (ended) {
      std::cerr << kProgram << ": the Kinect stopped sending frames\n";
    }
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    rc = 1;
  }

  live::requestStop();  // ends the event thread
  events.join();
  freenect_stop_depth(device);
  if (!options.depth_only) freenect_stop_video(device);
  freenect_close_device(device);
  freenect_shutdown(context);
  return rc;
}
