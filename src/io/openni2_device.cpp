// OpenNI2Device (include/handtrack/io/openni2_device.hpp): a live OpenNI2 sensor through the
// OpenNI2 set-up it shares with the .oni reader (openni2_support.hpp). In a build without OpenNI2
// the constructor throws.
#include <handtrack/errors.hpp>
#include <handtrack/io/openni2_device.hpp>

#ifdef HANDTRACK_HAVE_OPENNI2
#include "io/openni2_support.hpp"
#endif

namespace handtrack::io {

#ifdef HANDTRACK_HAVE_OPENNI2

namespace {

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

// Waits up to timeout_ms for the stream's next frame.
bool readFrame(openni::VideoStream& stream, openni::VideoFrameRef& frame, int timeout_ms) {
  return detail::waitForFrame(stream, timeout_ms) == openni::STATUS_OK &&
         stream.readFrame(&frame) == openni::STATUS_OK && frame.isValid();
}

}  // namespace

struct OpenNI2Device::Impl {
  detail::OpenNi2Runtime runtime;  // declared first: shut down after the device and streams
  openni::Device device;
  openni::VideoStream depth_stream, color_stream;
  openni::VideoFrameRef depth_frame, color_frame;
  std::string uri;
  bool open = false;
  bool started = false;
  bool with_color = false;
  CameraIntrinsics camera;

  ~Impl() {
    if (started) {
      depth_stream.stop();
      if (with_color) color_stream.stop();
    }
    depth_stream.destroy();
    color_stream.destroy();
    if (open) device.close();
  }
};

OpenNI2Device::OpenNI2Device() : impl_(std::make_unique<Impl>()) {
  if (!impl_->runtime.ok()) {
    throw RuntimeError("cannot initialise OpenNI2: " + detail::openNi2ErrorLine());
  }
}

OpenNI2Device::~OpenNI2Device() = default;

std::vector<OpenNI2DeviceInfo> OpenNI2Device::devices() const {
  openni::Array<openni::DeviceInfo> list;
  openni::OpenNI::enumerateDevices(&list);
  std::vector<OpenNI2DeviceInfo> out;
  out.reserve(static_cast<std::size_t>(list.getSize()));
  for (int i = 0; i < list.getSize(); ++i) {
    out.push_back({list[i].getVendor(), list[i].getName(), list[i].getUri()});
  }
  return out;
}

void OpenNI2Device::open(const std::string& uri, bool depth_only) {
  Impl& d = *impl_;
  if (d.open) {
    throw InvalidArgument("OpenNI2Device::open: '" + d.uri + "' is already open (asked for '" +
                          uri + "')");
  }
  if (d.device.open(uri.c_str()) != openni::STATUS_OK) {
    throw RuntimeError("cannot open '" + uri + "': " + detail::openNi2ErrorLine());
  }
  d.open = true;
  d.uri = uri;
  // Depth only: the depth stream alone, no colour stream, no registration.
  d.with_color = !depth_only;
  if (d.depth_stream.create(d.device, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
      (d.with_color &&
       d.color_stream.create(d.device, openni::SENSOR_COLOR) != openni::STATUS_OK)) {
    throw RuntimeError("'" + uri + "' has no depth" +
                       (d.with_color ? " and colour sensors" : " sensor"));
  }
  if (!selectMode(d.depth_stream, openni::PIXEL_FORMAT_DEPTH_1_MM) ||
      (d.with_color && !selectMode(d.color_stream, openni::PIXEL_FORMAT_RGB888))) {
    throw RuntimeError("'" + uri + "' has no 640x480 30 frames/s mode of 1 mm depth" +
                       (d.with_color ? " and RGB888 colour" : ""));
  }
  if (d.with_color) {
    if (!d.device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) ||
        d.device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) !=
            openni::STATUS_OK) {
      throw RuntimeError("'" + uri + "' cannot register depth to colour");
    }
    d.device.setDepthColorSyncEnabled(true);  // best effort: not every driver synchronises
  }
  d.started = true;  // stop() on a stream that did not start is harmless
  if (d.depth_stream.start() != openni::STATUS_OK ||
      (d.with_color && d.color_stream.start() != openni::STATUS_OK)) {
    throw RuntimeError("cannot start the streams: " + detail::openNi2ErrorLine());
  }
  d.camera = detail::fieldOfViewCamera(d.with_color ? d.color_stream : d.depth_stream);
}

const std::string& OpenNI2Device::uri() const { return impl_->uri; }

bool OpenNI2Device::withColor() const { return impl_->with_color; }

CameraIntrinsics OpenNI2Device::camera() const {
  if (!impl_->open) throw InvalidArgument("OpenNI2Device::camera: no device is open");
  return impl_->camera;
}

bool OpenNI2Device::read(cv::Mat& color, cv::Mat& depth, double& timestamp_s, int timeout_ms) {
  Impl& d = *impl_;
  if (!d.open) throw InvalidArgument("OpenNI2Device::read: no device is open");
  if (!readFrame(d.depth_stream, d.depth_frame, timeout_ms) ||
      (d.with_color && !readFrame(d.color_stream, d.color_frame, timeout_ms))) {
    return false;
  }
  const CameraIntrinsics& camera = d.camera;
  if (d.depth_frame.getWidth() != camera.width || d.depth_frame.getHeight() != camera.height ||
      (d.with_color &&
       (d.color_frame.getWidth() != camera.width || d.color_frame.getHeight() != camera.height))) {
    throw RuntimeError("frames of an unexpected size from '" + d.uri + "'");
  }
  // The frames' rows may be padded: wrap them with their strides, then convert.
  if (d.with_color) {
    color = detail::bgrOfRgbFrame(d.color_frame);
  } else {
    color.release();  // a depth-only frame
  }
  detail::frameImage(d.depth_frame, CV_16UC1).convertTo(depth, CV_32F);    // mm, 0 = no reading
  timestamp_s = static_cast<double>(d.depth_frame.getTimestamp()) * 1e-6;  // µs → s
  return true;
}

std::string OpenNI2Device::lastError() { return detail::openNi2ErrorLine(); }

#else  // a build without OpenNI2

struct OpenNI2Device::Impl {};

OpenNI2Device::OpenNI2Device() {
  throw RuntimeError(
      "cannot use OpenNI2: libhandtrack was built without OpenNI2 (install libopenni2-dev and "
      "rebuild with HANDTRACK_WITH_OPENNI2=ON)");
}

OpenNI2Device::~OpenNI2Device() = default;
std::vector<OpenNI2DeviceInfo> OpenNI2Device::devices() const { return {}; }
void OpenNI2Device::open(const std::string& /*uri*/, bool /*depth_only*/) {}
const std::string& OpenNI2Device::uri() const {
  static const std::string kNone;
  return kNone;
}
bool OpenNI2Device::withColor() const { return false; }
CameraIntrinsics OpenNI2Device::camera() const { return {}; }
bool OpenNI2Device::read(cv::Mat& /*color*/, cv::Mat& /*depth*/, double& /*timestamp_s*/,
                         int /*timeout_ms*/) {
  return false;
}
std::string OpenNI2Device::lastError() { return "libhandtrack was built without OpenNI2"; }

#endif

}  // namespace handtrack::io
