// Internal: the OpenNI2 set-up shared by the .oni reader (oni_source.cpp) and the live device
// (openni2_device.cpp, include/handtrack/io/openni2_device.hpp): the runtime's initialise /
// shutdown, OpenNI2's last error, waiting for a stream's frame, a camera from a stream's fields of
// view and the frame conversions. Each caller words its own messages (they are documented in
// docs/errors.md and checked by the tests). Built only with OpenNI2 (HANDTRACK_HAVE_OPENNI2).
#pragma once

#include <cctype>
#include <cmath>
#include <cstddef>
#include <string>

#include <OpenNI.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <handtrack/camera.hpp>

namespace handtrack::io::detail {

/// OpenNI::initialize() for the lifetime of the object and shutdown() after it when it
/// succeeded (OpenNI2 counts them, so sources and devices may overlap).
class OpenNi2Runtime {
 public:
  OpenNi2Runtime() : ok_(openni::OpenNI::initialize() == openni::STATUS_OK) {}
  ~OpenNi2Runtime() {
    if (ok_) openni::OpenNI::shutdown();
  }
  OpenNi2Runtime(const OpenNi2Runtime&) = delete;
  OpenNi2Runtime& operator=(const OpenNi2Runtime&) = delete;

  bool ok() const { return ok_; }

 private:
  bool ok_;
};

/// OpenNI2's last error with the white space around it trimmed ("no details" when empty).
inline std::string openNi2Error() {
  std::string text = openni::OpenNI::getExtendedError();
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  const auto start = text.find_first_not_of(" \t\n");
  return start == std::string::npos ? "no details" : text.substr(start);
}

/// OpenNI2's last error as one line: tabs and newlines become spaces, spaces around it trimmed
/// ("no details" when empty).
inline std::string openNi2ErrorLine() {
  std::string e = openni::OpenNI::getExtendedError();
  for (char& c : e) {
    if (c == '\n' || c == '\t') c = ' ';
  }
  const auto first = e.find_first_not_of(' '), last = e.find_last_not_of(' ');
  return first == std::string::npos ? "no details" : e.substr(first, last - first + 1);
}

/// Waits up to timeout_ms for `stream`'s next frame (VideoStream::readFrame() alone waits without
/// end for a frame that never comes).
inline openni::Status waitForFrame(openni::VideoStream& stream, int timeout_ms) {
  openni::VideoStream* streams[] = {&stream};
  int ready = -1;
  return openni::OpenNI::waitForAnyStream(streams, 1, &ready, timeout_ms);
}

/// The pinhole camera of a stream's video mode and fields of view (radians), principal point at
/// the centre: fx = width / (2 tan(hfov / 2)). Not validated (a recording's fields of view may
/// be 0: the caller checks).
inline CameraIntrinsics fieldOfViewCamera(const openni::VideoStream& stream) {
  const openni::VideoMode mode = stream.getVideoMode();
  const int w = mode.getResolutionX(), h = mode.getResolutionY();
  const double hfov = static_cast<double>(stream.getHorizontalFieldOfView()),
               vfov = static_cast<double>(stream.getVerticalFieldOfView());
  CameraIntrinsics camera;
  camera.width = w;
  camera.height = h;
  camera.fx = w / (2.0 * std::tan(hfov / 2.0));
  camera.fy = h / (2.0 * std::tan(vfov / 2.0));
  camera.cx = (w - 1) / 2.0;
  camera.cy = (h - 1) / 2.0;
  return camera;
}

/// A frame's pixels as an image of `type` over the frame's data (rows may be padded: the
/// frame's stride), not copied. The caller has checked the frame's size against its data.
inline cv::Mat frameImage(const openni::VideoFrameRef& frame, int type) {
  return cv::Mat(frame.getHeight(), frame.getWidth(), type, const_cast<void*>(frame.getData()),
                 static_cast<std::size_t>(frame.getStrideInBytes()));
}

/// An RGB888 frame as 8UC3 BGR (a new image).
inline cv::Mat bgrOfRgbFrame(const openni::VideoFrameRef& frame) {
  cv::Mat bgr;
  cv::cvtColor(frameImage(frame, CV_8UC3), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace handtrack::io::detail
