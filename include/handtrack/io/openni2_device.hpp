// OpenNI2Device (EXPERIMENTAL: its shape may change before 1.0): a live OpenNI2 sensor (Kinect v1
// through OpenNI2's libfreenect driver, Asus Xtion, PrimeSense Carmine), or an .oni file that
// OpenNI2 plays as a device, in real time and in a loop. handtrack_live_openni2 is built on it;
// the .oni reader (FrameFormat::kOni) shares its OpenNI2 set-up.
//
// open() starts 640 × 480 streams at 30 frames/s: depth in 1 mm units and, unless depth-only,
// RGB888 colour with the depth registered to it (IMAGE_REGISTRATION_DEPTH_TO_COLOR) and the two
// synchronised where the driver can. camera() is the colour camera's pinhole model from its
// fields of view (the depth camera's when depth-only): fx = width / (2 tan(hfov / 2)), principal
// point at the centre.
//
// Frames (read()): colour 8UC3 BGR (empty when depth-only), depth 32FC1 millimetres (0 = no
// reading), the timestamp from the depth stream's clock in seconds.
//
// Errors: RuntimeError with what was tried, the URI and OpenNI2's own message: OpenNI2 cannot be
// initialised ("cannot initialise OpenNI2: ..."), the device cannot be opened ("cannot open
// '<uri>': ..."), lacks a sensor ("'<uri>' has no depth and colour sensors") or a mode ("'<uri>'
// has no 640x480 30 frames/s mode of 1 mm depth and RGB888 colour"), cannot register ("'<uri>'
// cannot register depth to colour"), its streams cannot start ("cannot start the streams: ...").
// A build without OpenNI2 (formatAvailable(FrameFormat::kOni) is false) throws RuntimeError from
// the constructor. docs/errors.md lists them.
//
// Threads: one thread at a time per device; OpenNI2's runtime is process-wide (initialised and
// shut down by count, shared with .oni sources).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>

namespace handtrack::io {

/// One device as OpenNI2 lists it.
struct OpenNI2DeviceInfo {
  std::string vendor;
  std::string name;
  std::string uri;  ///< what open() takes
};

class HANDTRACK_EXPORT OpenNI2Device {
 public:
  /// Initialises OpenNI2 (RuntimeError as in the file comment); no device is open yet.
  OpenNI2Device();
  /// Stops the streams, closes the device and shuts OpenNI2 down (by count).
  ~OpenNI2Device();
  OpenNI2Device(const OpenNI2Device&) = delete;
  OpenNI2Device& operator=(const OpenNI2Device&) = delete;

  /// The devices OpenNI2 finds (plugged in, with a driver).
  std::vector<OpenNI2DeviceInfo> devices() const;

  /// Opens the device at `uri` (a listed URI, or an .oni file) and starts its streams (file
  /// comment); depth_only opens the depth stream alone, without registration. RuntimeError as in
  /// the file comment; InvalidArgument when a device is already open.
  void open(const std::string& uri, bool depth_only = false);

  /// The URI opened ("" before open()) and whether colour is streamed.
  const std::string& uri() const;
  bool withColor() const;
  /// The streamed camera (file comment); InvalidArgument before open().
  CameraIntrinsics camera() const;

  /// Waits up to timeout_ms for the next depth frame (and colour frame) and converts them
  /// (file comment). False when a stream delivered none in time or its frame could not be read
  /// (the device went away or its stream stopped; lastError() says what OpenNI2 knows).
  /// RuntimeError "frames of an unexpected size from '<uri>'" for frames of another size than
  /// camera(); InvalidArgument before open().
  bool read(cv::Mat& color, cv::Mat& depth, double& timestamp_s, int timeout_ms = 2000);

  /// OpenNI2's last error as one line ("no details" when it has none).
  static std::string lastError();

 private:
  struct Impl;  // OpenNI2's runtime, device and streams (src/io/openni2_device.cpp)
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack::io
