// handtrack_live_openni2: tracks a hand live from an OpenNI2 sensor (Kinect v1 through
// OpenNI2's libfreenect driver, Asus Xtion, PrimeSense Carmine).
//
//   handtrack_live_openni2 --list
//   handtrack_live_openni2 [--device N|URI] [-o out/live [--overlay]] [--record DIR]
//                          [--frames N] [--headless] [--depth-only]
//                          [--segmentation skin|depth|combined] [--particles 64 ...] ...
//
// Opens 640×480 RGB888 colour and 1 mm depth at 30 frames/s, has the device register depth
// to colour (IMAGE_REGISTRATION_DEPTH_TO_COLOR) and synchronise the two, and takes the colour
// camera's intrinsics from its fields of view (--intrinsics for a calibrated one), all through
// the library's handtrack::io::OpenNI2Device (experimental API). Each frame
// is tracked as it comes; the window shows the fit when a display exists (q or Esc quits),
// Ctrl-C stops cleanly, files are closed and flushed. --depth-only opens the depth stream alone
// (no registration) and takes the depth camera's intrinsics from its fields of view.
//
// A device that goes away (no frame for 2 s) ends the run: the summary line, then one line
// naming the last frame tracked, exit code 1; track.jsonl holds a whole record for every frame
// tracked (each is written and flushed per frame). --device also takes an .oni file (OpenNI2
// plays it as a device, in a loop), which is how the tests exercise that path.
#include <iostream>
#include <string>
#include <vector>

#include <handtrack/io/openni2_device.hpp>

#include "live_common.hpp"

namespace {

constexpr const char* kProgram = "handtrack_live_openni2";

int fail(const std::string& why) {
  std::cerr << kProgram << ": " << why << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Track a hand live from an OpenNI2 sensor (Kinect v1, Xtion, Carmine)"};
  live::Options options;
  if (const int rc = live::parseOptions(app, options, argc, argv, kProgram); rc >= 0) return rc;

  // The OpenNI2 set-up (initialise, open, modes, registration, streams, frame conversion) is the
  // library's, shared with its .oni reader: handtrack::io::OpenNI2Device.
  std::unique_ptr<handtrack::io::OpenNI2Device> device;
  try {
    device = std::make_unique<handtrack::io::OpenNI2Device>();
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  const std::vector<handtrack::io::OpenNI2DeviceInfo> devices = device->devices();
  const int found = static_cast<int>(devices.size());
  const std::string& id = options.device;
  const bool by_index = id.size() < 6 && id.find_first_not_of("0123456789") == std::string::npos;
  if (found == 0 && by_index) {
    return fail("no OpenNI2 device found (plugged in? USB access? its driver installed?)");
  }
  if (options.list) {
    for (int i = 0; i < found; ++i) {
      const auto& d = devices[static_cast<std::size_t>(i)];
      std::cout << i << ": " << d.vendor << " " << d.name << "  " << d.uri << "\n";
    }
    return 0;
  }

  // --device: an index into the list, or a URI (as --list prints it).
  std::string uri = id;
  if (by_index) {
    const int index = id.empty() ? 0 : std::stoi(id);
    if (index >= found) {
      return fail("no device " + std::to_string(index) + " (" + std::to_string(found) +
                  " found, see --list)");
    }
    uri = devices[static_cast<std::size_t>(index)].uri;
  }
  // --depth-only: the depth stream alone, no colour stream, no registration.
  try {
    device->open(uri, options.depth_only);
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  live::installStopHandler();
  int rc = 0;
  try {
    live::LiveTracker tracker(options, device->camera(), kProgram);
    const handtrack::CameraIntrinsics& camera = tracker.camera();
    cv::Mat color, depth;  // color stays empty for depth-only frames
    double t = 0.0;
    std::string stream_error;  // the device went away or its stream stopped mid-run
    while (!live::stopRequested() && (options.frames == 0 || tracker.frames() < options.frames)) {
      if (!device->read(color, depth, t)) {
        if (live::stopRequested()) break;
        const long long n = tracker.frames();
        stream_error = "no frames from '" + uri + "' for 2 s " +
                       (n > 0 ? "after frame " + std::to_string(n - 1) : "before the first frame") +
                       " (" + std::to_string(n) +
                       " frames tracked; the device went away or its stream stopped): " +
                       handtrack::io::OpenNI2Device::lastError();
        break;
      }
      // --intrinsics may name another size than the stream's.
      if (depth.cols != camera.width || depth.rows != camera.height) {
        throw handtrack::RuntimeError("frames of an unexpected size from '" + uri + "'");
      }
      if (!tracker.process(color, depth, t)) break;
    }
    tracker.finish();  // the summary line; track.jsonl closed
    if (!stream_error.empty()) rc = fail(stream_error);
  } catch (const std::exception& e) {
    rc = fail(e.what());
  }
  device.reset();  // streams stopped, device closed, OpenNI2 shut down
  return rc;
}
