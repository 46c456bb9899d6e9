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
// camera's intrinsics from its fields of view (--intrinsics for a calibrated one). Each frame
// is tracked as it comes; the window shows the fit when a display exists (q or Esc quits),
// Ctrl-C stops cleanly, files are closed and flushed. --depth-only opens the depth stream alone
// (no registration) and takes the depth camera's intrinsics from its fields of view.
//
// A device that goes away (no frame for 2 s) ends the run: the summary line, then one line
// naming the last frame tracked, exit code 1; track.jsonl holds a whole record for every frame
// tracked (each is written and flushed per frame). --device also takes an .oni file (OpenNI2
// plays it as a device, in a loop), which is how the tests exercise that path.
#include <cmath>
#include <iostream>
#include <string>

#include <OpenNI.h>
#include <opencv2/imgproc.hpp>

#include "live_common.hpp"

namespace {

constexpr const char* kProgram = "handtrack_live_openni2";

// OpenNI2 is initialised once per process and must be shut down after every device closed.
struct OpenNiRuntime {
  OpenNiRuntime() { ok = openni::OpenNI::initialize() == openni::STATUS_OK; }
  ~OpenNiRuntime() { openni::OpenNI::shutdown(); }
  bool ok = false;
};

// Sets the stream's mode to `format` at 640×480, 30 frames/s, when the sensor lists it. A stream
// already in that mode is kept as it is (an .oni file opened as the device lists no modes).
bool selectMode(openni::VideoStream& stream, openni::PixelFormat format) {
  const openni::VideoMode current = stream.getVideoMode();
  if (current.getPixelFormat() == format && current.getResolutionX() == 640 &&
      current.getResolutionY() == 480 && current.getFps() == 30) {
    return true;
  }
  const auto& modes = stream.getSensorInfo().getSupportedVideoModes();
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& m = modes[i];
    if (m.getPixelFormat() == format && m.getResolutionX() == 640 && m.getResolutionY() == 480 &&
        m.getFps() == 30) {
      return stream.setVideoMode(m) == openni::STATUS_OK;
    }
  }
  return false;
}

// Waits up to 2 s for the stream's next frame.
bool readFrame(openni::VideoStream& stream, openni::VideoFrameRef& frame) {
  openni::VideoStream* streams[] = {&stream};
  int ready = -1;
  return openni::OpenNI::waitForAnyStream(streams, 1, &ready, 2000) == openni::STATUS_OK &&
         stream.readFrame(&frame) == openni::STATUS_OK && frame.isValid();
}

// A pinhole camera from the stream's fields of view (radians), principal point at the centre.
handtrack::CameraIntrinsics cameraOf(const openni::VideoStream& stream) {
  const openni::VideoMode mode = stream.getVideoMode();
  const int w = mode.getResolutionX(), h = mode.getResolutionY();
  const double hfov = static_cast<double>(stream.getHorizontalFieldOfView()),
               vfov = static_cast<double>(stream.getVerticalFieldOfView());
  return {w / (2.0 * std::tan(hfov / 2.0)),
          h / (2.0 * std::tan(vfov / 2.0)),
          (w - 1) / 2.0,
          (h - 1) / 2.0,
          w,
          h};
}

// OpenNI2's last error as one line (it comes with tabs and newlines).
std::string lastError() {
  std::string e = openni::OpenNI::getExtendedError();
  for (char& c : e) {
    if (c == '\n' || c == '\t') c = ' ';
  }
  const auto first = e.find_first_not_of(' '), last = e.find_last_not_of(' ');
  return first == std::string::npos ? "no details" : e.substr(first, last - first + 1);
}

int fail(const std::string& why) {
  std::cerr << kProgram << ": " << why << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Track a hand live from an OpenNI2 sensor (Kinect v1, Xtion, Carmine)"};
  live::Options options;
  if (const int rc = live::parseOptions(app, options, argc, argv, kProgram); rc >= 0) return rc;

  const OpenNiRuntime runtime;
  if (!runtime.ok) {
    return fail("cannot initialise OpenNI2: " + lastError());
  }
  openni::Array<openni::DeviceInfo> devices;
  openni::OpenNI::enumerateDevices(&devices);
  const std::string& id = options.device;
  const bool by_index = id.size() < 6 && id.find_first_not_of("0123456789") == std::string::npos;
  if (devices.getSize() == 0 && by_index) {
    return fail("no OpenNI2 device found (plugged in? USB access? its driver installed?)");
  }
  if (options.list) {
    for (int i = 0; i < devices.getSize(); ++i) {
      std::cout << i << ": " << devices[i].getVendor() << " " << devices[i].getName() << "  "
                << devices[i].getUri() << "\n";
    }
    return 0;
  }

  // --device: an index into the list, or a URI (as --list prints it).
  std::string uri = id;
  if (by_index) {
    const int index = id.empty() ? 0 : std::stoi(id);
    if (index >= devices.getSize()) {
      return fail("no device " + std::to_string(index) + " (" + std::to_string(devices.getSize()) +
                  " found, see --list)");
    }
    uri = devices[index].getUri();
  }
  openni::Device device;
  if (device.open(uri.c_str()) != openni::STATUS_OK) {
    return fail("cannot open '" + uri + "': " + lastError());
  }
  // --depth-only: the depth stream alone, no colour stream, no registration.
  const bool with_color = !options.depth_only;
  openni::VideoStream depth_stream, color_stream;
  if (depth_stream.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
      (with_color && color_stream.create(device, openni::SENSOR_COLOR) != openni::STATUS_OK)) {
    return fail("'" + uri + "' has no depth" + (with_color ? " and colour sensors" : " sensor"));
  }
  if (!selectMode(depth_stream, openni::PIXEL_FORMAT_DEPTH_1_MM) ||
      (with_color && !selectMode(color_stream, openni::PIXEL_FORMAT_RGB888))) {
    return fail("'" + uri + "' has no 640x480 30 frames/s mode of 1 mm depth" +
                (with_color ? " and RGB888 colour" : ""));
  }
  if (with_color) {
    if (!device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) ||
        device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) !=
            openni::STATUS_OK) {
      return fail("'" + uri + "' cannot register depth to colour");
    }
    device.setDepthColorSyncEnabled(true);  // best effort: not every driver synchronises
  }
  if (depth_stream.start() != openni::STATUS_OK ||
      (with_color && color_stream.start() != openni::STATUS_OK)) {
    return fail("cannot start the streams: " + lastError());
  }

  live::installStopHandler();
  int rc = 0;
  try {
    live::LiveTracker tracker(options, cameraOf(with_color ? color_stream : depth_stream),
                              kProgram);
    const handtrack::CameraIntrinsics& camera = tracker.camera();
    openni::VideoFrameRef depth_frame, color_frame;
    cv::Mat color, depth;
    std::string stream_error;  // the device went away or its stream stopped mid-run
    while (!live::stopRequested() && (options.frames == 0 || tracker.frames() < options.frames)) {
      if (!readFrame(depth_stream, depth_frame) ||
          (with_color && !readFrame(color_stream, color_frame))) {
        if (live::stopRequested()) break;
        const long long n = tracker.frames();
        stream_error =
            "no frames from '" + uri + "' for 2 s " +
            (n > 0 ? "after frame " + std::to_string(n - 1) : "before the first frame") + " (" +
            std::to_string(n) +
            " frames tracked; the device went away or its stream stopped): " + lastError();
        break;
      }
      if (depth_frame.getWidth() != camera.width || depth_frame.getHeight() != camera.height ||
          (with_color &&
           (color_frame.getWidth() != camera.width || color_frame.getHeight() != camera.height))) {
        throw handtrack::RuntimeError("frames of an unexpected size from '" + uri + "'");
      }
      // The frames' rows may be padded: wrap them with their strides, then convert.
      const cv::Mat mm(camera.height, camera.width, CV_16UC1,
                       const_cast<void*>(depth_frame.getData()),
                       static_cast<std::size_t>(depth_frame.getStrideInBytes()));
      if (with_color) {
        const cv::Mat rgb(camera.height, camera.width, CV_8UC3,
                          const_cast<void*>(color_frame.getData()),
                          static_cast<std::size_t>(color_frame.getStrideInBytes()));
        cv::cvtColor(rgb, color, cv::COLOR_RGB2BGR);
      }                             // else color stays empty: a depth-only frame
      mm.convertTo(depth, CV_32F);  // mm, 0 = no reading
      const double t = static_cast<double>(depth_frame.getTimestamp()) * 1e-6;  // µs → s
      if (!tracker.process(color, depth, t)) break;
    }
    tracker.finish();  // the summary line; track.jsonl closed
    if (!stream_error.empty()) rc = fail(stream_error);
  } catch (const std::exception& e) {
    rc = fail(e.what());
  }
  depth_stream.stop();
  depth_stream.destroy();
  if (with_color) {
    color_stream.stop();
    color_stream.destroy();
  }
  device.close();
  return rc;
}
