// Reader of OpenNI2 .oni recordings (Kinect v1, Xtion, PrimeSense), frame by frame through
// OpenNI2's playback control in manual mode, with depth registered to colour; a recording without
// a colour stream is depth-only. Built only with OpenNI2 (HANDTRACK_HAVE_OPENNI2).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <OpenNI.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <handtrack/errors.hpp>

#include "io/file_reading.hpp"
#include "io/formats.hpp"
#include "io/frame_checks.hpp"
#include "io/intrinsics_file.hpp"
#include "io/openni2_support.hpp"

namespace handtrack::io::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

class OniSource final : public FrameSource {
 public:
  OniSource(const std::string& path, const FrameSourceOptions& options)
      : path_(path), frame_timeout_ms_(options.oni.frame_timeout_ms) {
    if (!runtime_.ok()) {
      throw RuntimeError(path + ": cannot initialise OpenNI2: " + openNi2Error() +
                         " (OpenNI2 loads its drivers, libOniFile.so among them, from the "
                         "Drivers directory named in its OpenNI.ini; on Debian "
                         "/usr/lib/x86_64-linux-gnu/OpenNI2/Drivers)");
    }
    if (device_.open(path.c_str()) != openni::STATUS_OK) {
      throw RuntimeError(path + ": OpenNI2 cannot open the recording (" + openNi2Error() +
                         "); is it a whole .oni file?");
    }
    if (!device_.hasSensor(openni::SENSOR_DEPTH)) {
      throw InvalidArgument(path + ": the recording has no depth stream");
    }
    // Without a colour stream the recording is depth-only: frames have an empty colour image.
    has_color_ = device_.hasSensor(openni::SENSOR_COLOR);
    if (depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
        (has_color_ && color_.create(device_, openni::SENSOR_COLOR) != openni::STATUS_OK)) {
      throw RuntimeError(path +
                         ": OpenNI2 cannot create the recording's streams: " + openNi2Error());
    }
    if (has_color_) setUpRegistration();

    playback_ = device_.getPlaybackControl();
    if (playback_ == nullptr) throw RuntimeError(path + ": OpenNI2 gives no playback control");
    // Manual speed: every readFrame() returns the next recorded frame, none is dropped.
    if (playback_->setRepeatEnabled(false) != openni::STATUS_OK ||
        playback_->setSpeed(-1.0F) != openni::STATUS_OK) {
      throw RuntimeError(path +
                         ": OpenNI2 cannot set up frame-by-frame playback: " + openNi2Error());
    }
    const int depth_frames = playback_->getNumberOfFrames(depth_);
    const int color_frames = has_color_ ? playback_->getNumberOfFrames(color_) : 0;
    frames_ = has_color_ ? std::min(depth_frames, color_frames) : depth_frames;
    if (frames_ <= 0) {
      throw InvalidArgument(path + ": the recording holds no frames (" +
                            std::to_string(depth_frames) + " depth, " +
                            (has_color_ ? std::to_string(color_frames) : "no") + " colour)");
    }

    const std::optional<CameraIntrinsics> given = overrideCamera(options);
    camera_ = given ? *given : cameraFromFieldOfView(has_color_ ? color_ : depth_);
    if (depth_.start() != openni::STATUS_OK ||
        (has_color_ && color_.start() != openni::STATUS_OK)) {
      throw RuntimeError(path + ": OpenNI2 cannot start the streams: " + openNi2Error());
    }
    std::ostringstream details;
    if (has_color_) {
      details << depth_frames << " depth and " << color_frames << " colour frames; depth "
              << (registered_ ? "registered to colour"
                              : "registration as recorded (OpenNI2's file player cannot tell)");
    } else {
      details << depth_frames << " depth frames, depth only (no colour stream)";
    }
    details << "; intrinsics " << describeCamera(camera_) << " from "
            << (given        ? "the options"
                : has_color_ ? "the colour stream's fields of view"
                             : "the depth stream's fields of view");
    details_ = details.str();
  }

  ~OniSource() override {
    depth_.stop();
    if (has_color_) color_.stop();
  }

  bool next(RgbdFrame& frame) override {
    if (next_ >= frames_) return false;
    const std::int64_t index = next_++;
    const std::string context = frameContext("OpenNI2 recording " + path_, index);
    openni::VideoFrameRef depth_frame;
    openni::VideoFrameRef color_frame;
    readFrame(depth_, depth_frame, "depth", frame_timeout_ms_, context);
    if (has_color_) readFrame(color_, color_frame, "colour", frame_timeout_ms_, context);
    cv::Mat depth = convertDepth(depth_frame, context);
    cv::Mat color;  // stays empty for a depth-only recording
    if (has_color_) color = convertColor(color_frame, context);
    checkGeometry(color, depth, camera_, "(colour stream)", "(depth stream)", context);
    frame.index = index;
    frame.timestamp_s = static_cast<double>(depth_frame.getTimestamp()) * 1e-6;
    frame.color = std::move(color);
    frame.depth = std::move(depth);
    frame.camera = camera_;
    frame.color_path.clear();
    frame.depth_path.clear();
    return true;
  }

  std::string description() const override {
    return "OpenNI2 recording " + path_ + " (" + std::to_string(frames_) + " frames; " + details_ +
           ")";
  }

  std::optional<std::int64_t> size() const override { return frames_; }

  FrameFormat format() const override { return FrameFormat::kOni; }

 private:
  // A recording holds depth frames as the device delivered them: registered to colour when
  // registration was on while recording (handtrack_live_openni2 records that way). OpenNI2's
  // file player (OniFile's PlayerDevice) stores no device properties and supports only
  // IMAGE_REGISTRATION_OFF, so it cannot say which; the frames are then read as recorded and
  // description() says so. A player that can register is asked to.
  void setUpRegistration() {
    constexpr auto kMode = openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR;
    if (device_.getImageRegistrationMode() == kMode) {
      registered_ = true;
    } else if (device_.isImageRegistrationModeSupported(kMode)) {
      if (device_.setImageRegistrationMode(kMode) != openni::STATUS_OK) {
        throw RuntimeError(path_ + ": OpenNI2 cannot register depth to colour: " + openNi2Error());
      }
      registered_ = true;
    }
  }

  // VideoStream::readFrame() waits without end for a frame that OpenNI2's file player never
  // delivers (a recording whose frame records are cut short or corrupt), so wait for it at most
  // timeout_ms (OniOptions::frame_timeout_ms) first; readFrame() then returns the frame at once.
  static void readFrame(openni::VideoStream& stream, openni::VideoFrameRef& frame,
                        const char* which, int timeout_ms, const std::string& context) {
    const openni::Status waited = waitForFrame(stream, timeout_ms);
    if (waited == openni::STATUS_TIME_OUT) {
      std::ostringstream msg;
      msg << context << ": OpenNI2 delivered no " << which << " frame within "
          << timeout_ms / 1000.0 << " s; is the recording cut short or corrupt?";
      throw RuntimeError(msg.str());
    }
    if (waited != openni::STATUS_OK || stream.readFrame(&frame) != openni::STATUS_OK) {
      throw RuntimeError(context + ": OpenNI2 cannot read the frame: " + openNi2Error());
    }
  }

  // From the colour stream, or from the depth stream for a depth-only recording.
  CameraIntrinsics cameraFromFieldOfView(openni::VideoStream& stream) const {
    const char* which = &stream == &color_ ? "colour" : "depth";
    const double hfov = static_cast<double>(stream.getHorizontalFieldOfView());
    const double vfov = static_cast<double>(stream.getVerticalFieldOfView());
    if (!(hfov > 0.0 && hfov < kPi) || !(vfov > 0.0 && vfov < kPi)) {
      std::ostringstream msg;
      msg << path_ << ": the " << which << " stream's fields of view (" << hfov << ", " << vfov
          << " rad) give no intrinsics; pass them in FrameSourceOptions (camera or "
             "intrinsics_path)";
      throw InvalidArgument(msg.str());
    }
    CameraIntrinsics camera = fieldOfViewCamera(stream);
    try {
      camera.validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(path_ + ": intrinsics from the " + which + " stream: " + e.what());
    }
    return camera;
  }

  // A frame's size and stride come from the recording's video mode, its data from the frame
  // record: they must agree before the data is viewed as an image (a mode of 100663304 x 7680
  // pixels over 144 bytes of data, found by fuzz_oni: regressions/oni/mode_larger_than_frame.oni).
  static void checkFrameData(const openni::VideoFrameRef& frame, std::size_t bytes_per_pixel,
                             const char* which, const std::string& context) {
    const auto width = static_cast<std::int64_t>(frame.getWidth());
    const auto height = static_cast<std::int64_t>(frame.getHeight());
    const auto stride = static_cast<std::int64_t>(frame.getStrideInBytes());
    const auto bpp = static_cast<std::int64_t>(bytes_per_pixel);
    const auto size = static_cast<std::int64_t>(frame.getDataSize());
    if (width < 1 || height < 1 || width > 16384 || height > 16384 || stride < width * bpp ||
        frame.getData() == nullptr || size < stride * (height - 1) + width * bpp) {
      throw InvalidArgument(
          context + ": the " + std::string(which) + " frame is " + std::to_string(width) + " x " +
          std::to_string(height) + " pixels with a stride of " + std::to_string(stride) +
          " bytes, but holds " + std::to_string(size) + " bytes: the recording is corrupt");
    }
  }

  // The pixel format as the number the recording holds. VideoMode::getPixelFormat() loads it as
  // the enum OniPixelFormat, which is undefined behaviour for a value no enumerator has (356 in
  // a corrupt recording, found by fuzz_oni under UBSan: regressions/oni/pixel_format_356.oni);
  // the format's bytes are copied out of the frame's C struct (OniVideoMode) instead.
  static int pixelFormat(const openni::VideoFrameRef& frame) {
    // _getFrame() is not const, but only reads the frame's pointer.
    const OniFrame* raw = const_cast<openni::VideoFrameRef&>(frame)._getFrame();
    if (raw == nullptr) return -1;  // no frame: matches no format
    static_assert(sizeof(OniPixelFormat) == sizeof(int), "OniPixelFormat is int-sized");
    int format = 0;
    std::memcpy(&format, &raw->videoMode.pixelFormat, sizeof(format));
    return format;
  }

  static cv::Mat convertDepth(const openni::VideoFrameRef& frame, const std::string& context) {
    double mm_per_unit = 0.0;
    switch (pixelFormat(frame)) {
      case openni::PIXEL_FORMAT_DEPTH_1_MM:
        mm_per_unit = 1.0;
        break;
      case openni::PIXEL_FORMAT_DEPTH_100_UM:
        mm_per_unit = 0.1;
        break;
      default:
        throw InvalidArgument(context + ": depth pixel format " +
                              std::to_string(pixelFormat(frame)) +
                              " is not DEPTH_1_MM or DEPTH_100_UM");
    }
    checkFrameData(frame, 2, "depth", context);
    return depthFromUnits(frameImage(frame, CV_16UC1), mm_per_unit, "(depth stream)", context);
  }

  static cv::Mat convertColor(const openni::VideoFrameRef& frame, const std::string& context) {
    if (pixelFormat(frame) != openni::PIXEL_FORMAT_RGB888) {
      throw InvalidArgument(context + ": colour pixel format " +
                            std::to_string(pixelFormat(frame)) + " is not RGB888");
    }
    checkFrameData(frame, 3, "colour", context);
    return bgrOfRgbFrame(frame);
  }

  std::string path_;
  int frame_timeout_ms_;
  OpenNi2Runtime runtime_;  // declared before the device and streams: destroyed after them
  openni::Device device_;
  openni::VideoStream depth_;
  openni::VideoStream color_;
  openni::PlaybackControl* playback_ = nullptr;
  bool has_color_ = false;  // false: a depth-only recording
  bool registered_ = false;
  int frames_ = 0;
  std::int64_t next_ = 0;
  CameraIntrinsics camera_;
  std::string details_;
};

// OpenNI2's file player (libOniFile) crashes on a property record whose name holds a byte >= 0x80
// (found by tests/fuzz/fuzz_oni; property names are ASCII, XnPropNames.h), so the property
// records are checked before it sees the file: InvalidArgument naming the record. The walk follows
// the layout tests/make_oni_recording.hpp documents (a 24-byte file header, then records of a
// 28-byte header "NIR\0", type, node id, fields size with the header, payload size, undo
// position, the fields, the payload). A record out of step (no magic where one must start) or a
// stream declaring more frames than the file can hold is rejected too (both crash the player); a
// file without the "NI10" header is left to OpenNI2, which rejects it.
void checkOniRecords(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeError(path + ": cannot be opened for reading");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  const auto u32 = [&](std::size_t at) {
    return std::uint32_t{bytes[at]} | (std::uint32_t{bytes[at + 1]} << 8) |
           (std::uint32_t{bytes[at + 2]} << 16) | (std::uint32_t{bytes[at + 3]} << 24);
  };
  constexpr std::size_t kFileHeader = 24, kRecordHeader = 28;
  std::size_t pos = kFileHeader;
  if (bytes.size() < kFileHeader || std::memcmp(bytes.data(), "NI10", 4) != 0) return;
  const auto corrupt = [&](std::size_t at, const std::string& what) {
    return InvalidArgument(path + ": the record at byte " + std::to_string(at) + " " + what +
                           ": the recording is corrupt");
  };
  // The header's largest node id sizes the player's node table (u32 at byte 20; 0x0100000c made
  // libOniFile ask for 38 GB, found by fuzz_oni: regressions/oni/node_id_huge.oni); every node
  // needs a NODE_ADDED record of at least a header.
  if (u32(20) > bytes.size() / kRecordHeader) {
    throw InvalidArgument(path + ": the file header declares node ids up to " +
                          std::to_string(u32(20)) + ", but the file has room for at most " +
                          std::to_string(bytes.size() / kRecordHeader) +
                          " records: the recording is corrupt");
  }
  // Records follow each other up to END (0x0B) or the end of the file; a recording cut short
  // inside a frame is left to OpenNI2, which plays the frames before the cut.
  while (bytes.size() >= pos + kRecordHeader) {
    if (std::memcmp(&bytes[pos], "NIR", 4) != 0) {
      // OpenNI2's player goes on regardless, reading sizes from whatever is there (an allocation
      // of 3 TB in libOniFile, found by fuzz_oni: regressions/oni/record_out_of_step.oni).
      throw corrupt(pos, "does not start with the record magic 'NIR'");
    }
    const std::uint32_t type = u32(pos + 4);
    const std::size_t fields = u32(pos + 12);
    const std::size_t payload = u32(pos + 16);
    if (fields < kRecordHeader) {
      throw corrupt(pos, "declares " + std::to_string(fields) + " bytes of fields, less than its " +
                             std::to_string(kRecordHeader) + "-byte header");
    }
    // A recording cut short ends inside a frame (NEW_DATA, 0x0A: most of the file); any other
    // record reaching past the end declares sizes the player would read past it (a SEGV in
    // libOniFile for a property record with a payload of 4 GB, found by fuzz_oni:
    // regressions/oni/payload_past_the_end.oni).
    if (fields > bytes.size() - pos || payload > bytes.size() - pos - fields) {
      if (type == 0x0A) return;
      throw corrupt(pos, "(type " + std::to_string(type) + ") declares " + std::to_string(fields) +
                             " bytes of fields and " + std::to_string(payload) +
                             " of payload, past the end of the file (" +
                             std::to_string(bytes.size()) + " bytes)");
    }
    if (type == 0x0B) return;  // END
    // NODE_ADDED: string name, u32 node type, u32 codec, u32 frame count, ...; every frame needs
    // a NEW_DATA record of at least a header, and the player sizes its seek table by the count.
    if (type == 0x0D && fields >= kRecordHeader + 4) {
      const std::size_t name = u32(pos + kRecordHeader);
      const std::size_t at = pos + kRecordHeader + 4 + name + 8;
      if (name <= fields && at + 4 <= pos + fields) {
        const std::size_t frames = u32(at);
        if (frames > bytes.size() / kRecordHeader) {
          throw corrupt(pos, "(a stream) declares " + std::to_string(frames) +
                                 " frames, but the file has room for at most " +
                                 std::to_string(bytes.size() / kRecordHeader));
        }
      }
    }
    // INT, REAL, STRING and GENERAL property records start with the name: u32 length with the
    // NUL, then the characters.
    if (type >= 0x03 && type <= 0x06 && fields >= kRecordHeader + 4) {
      const std::size_t length = u32(pos + kRecordHeader);
      const std::size_t room = fields - kRecordHeader - 4;
      if (length > room) {
        throw InvalidArgument(path + ": the property record at byte " + std::to_string(pos) +
                              " declares a name of " + std::to_string(length) +
                              " bytes but has room for " + std::to_string(room) +
                              ": the recording is corrupt");
      }
      // A byte >= 0x80 before the name's NUL crashes the player.
      const auto begin = bytes.begin() + static_cast<std::ptrdiff_t>(pos + kRecordHeader + 4);
      const auto end = std::find(begin, begin + static_cast<std::ptrdiff_t>(length), 0);
      if (std::any_of(begin, end, [](unsigned char c) { return c >= 0x80; })) {
        std::string name;
        for (auto it = begin; it != end; ++it) {
          if (*it >= 0x20 && *it < 0x7F) {
            name += static_cast<char>(*it);
          } else {
            constexpr char kHex[] = "0123456789abcdef";
            name += std::string("\\x") + kHex[*it >> 4] + kHex[*it & 0xF];
          }
        }
        throw InvalidArgument(path + ": the property record at byte " + std::to_string(pos) +
                              " is named '" + name +
                              "', which is not ASCII: the recording is corrupt");
      }
      // After the name: the value's size (u32), then the value, inside the record's fields.
      // libOniFile copies that many bytes into the property's buffer: an INT property
      // declaring 117440520 bytes for its 8-byte value crashed it (SEGV, found by fuzz_oni in a
      // CI run: regressions/oni/property_value_size.oni). INT and REAL values are 8 bytes.
      const std::size_t after_name = room - length;
      const std::size_t value_size = after_name >= 4 ? u32(pos + kRecordHeader + 4 + length) : 0;
      if (after_name < 4 || value_size > after_name - 4 ||
          ((type == 0x03 || type == 0x04) && value_size != 8)) {
        throw InvalidArgument(
            path + ": the property record at byte " + std::to_string(pos) +
            (after_name < 4 ? std::string(" has no room for its value's size")
                            : " declares a value of " + std::to_string(value_size) + " bytes" +
                                  (type == 0x03 || type == 0x04
                                       ? std::string(" (an integer or real property holds 8)")
                                       : " but has room for " + std::to_string(after_name - 4))) +
            ": the recording is corrupt");
      }
      // The player allocates each frame's buffer by oniRequiredFrameSize (INT: u32 size 8, then
      // the value): -94 reached posix_memalign as 2^64 - 94 (found by fuzz_oni:
      // regressions/oni/frame_size_negative.oni). At most 64 MiB (a 4K RGB frame is 25 MB).
      static constexpr char kFrameSize[] = "oniRequiredFrameSize";
      const std::size_t value_at = pos + kRecordHeader + 4 + length + 4;
      if (type == 0x03 && length == sizeof(kFrameSize) &&
          std::equal(begin, begin + static_cast<std::ptrdiff_t>(length),
                     reinterpret_cast<const unsigned char*>(kFrameSize)) &&
          value_at + 8 <= pos + fields) {
        std::uint64_t value = 0;
        std::memcpy(&value, &bytes[value_at], sizeof(value));  // little-endian, as the file
        constexpr std::uint64_t kMostBytes = 64U << 20U;
        if (value == 0 || value > kMostBytes) {
          throw InvalidArgument(path + ": the property record at byte " + std::to_string(pos) +
                                " declares a frame of " + std::to_string(value) +
                                " bytes (oniRequiredFrameSize; at most " +
                                std::to_string(kMostBytes) + "): the recording is corrupt");
        }
      }
    }
    pos += fields + payload;
  }
}

}  // namespace

std::unique_ptr<FrameSource> openOniSource(const std::string& file,
                                           const FrameSourceOptions& options) {
  checkOniRecords(file);
  return std::make_unique<OniSource>(file, options);
}

}  // namespace handtrack::io::detail
