// A writer of small OpenNI2 .oni recordings (one depth and one colour stream, or depth alone;
// uncompressed), for tests of the .oni reader on real frames without a camera.
//
// The layout is the one OpenNI2's own recorder writes and its OniFile driver plays back, as read
// from the OpenNI2 sources (github.com/OpenNI/OpenNI2):
//   Source/Core/OniRecorder.cpp         which records are written, in which order, and the
//                                       properties each stream gets when it is attached
//   Source/Core/OniDataRecords.h/.cpp   the file header and the record header and fields
//   Source/Drivers/OniFile/DataRecords.h/.cpp, PlayerNode.cpp
//                                       how the player parses and checks them (version 1.0.1.0 =
//                                       64-bit positions; a node is usable once its STATE_READY
//                                       record is read; playback starts at the first DATA_BEGIN;
//                                       frame timestamps must not exceed the header's maximum)
//   Source/Drivers/OniFile/PlayerDevice.cpp, PlayerSource.cpp, PlayerStream.cpp
//                                       how the OpenNI 1.x property names map to OpenNI2 stream
//                                       properties (video mode, pixel format, field of view,
//                                       cropping, which a frame cannot be delivered without)
//   Source/Drivers/OniFile/XnPropNames.h, XnPlayerTypes.h, Formats/XnCodecIDs.h
//                                       property names, the structures they carry, codec ids
//
// All numbers are little-endian and structures are packed. A file is:
//
//   file header (24 bytes)   "NI10", version {major 1, minor 0, maintenance 1 (u16), build 0
//   (u32)},
//                            u64 largest timestamp, u32 largest node id
//   records, each with a 28-byte header: u32 magic "NIR\0", u32 record type, u32 node id,
//                            u32 fields size (header included), u32 payload size,
//                            u64 position of the record it undoes (0 = none)
//
// and this writer emits, with node 1 the depth stream and node 2 the colour stream:
//
//   for each node:  NODE_ADDED (0x0D)  string name, u32 node type (2 depth, 3 image),
//                                      u32 codec ('NONE'), u32 frame count, u64 min timestamp,
//                                      u64 max timestamp, u64 position of its SEEK_TABLE
//                   property records   INT (0x03: string name, u32 size 8, u64 value) and
//                                      GENERAL (0x06: string name, u32 size, bytes):
//                                      xnMapOutputMode {u32 width, height, fps},
//                                      xnPixelFormat (1 RGB24 / 4 16-bit), oniPixelFormat
//                                      (ONI_PIXEL_FORMAT_*), oniRequiredFrameSize, xnIsGenerating,
//                                      xnDeviceMaxDepth (depth only), xnFOV {double h, v radians},
//                                      xnCropping {u32 enabled, u16 x, y, width, height}, xnMirror
//                   NODE_STATE_READY (0x09)
//   for each node:  NODE_DATA_BEGIN (0x08)  u32 frame count, u64 max timestamp
//   for each frame: NEW_DATA (0x0A) depth, then colour: u64 timestamp (µs), u32 frame number
//                   (from 1); payload the raw image (u16 mm / RGB888); the undo position is
//                   the node's previous NEW_DATA
//   for each node:  NODE_REMOVED (0x07, undoing its NODE_ADDED), SEEK_TABLE (0x0E): payload
//                   (frames + 1) entries {u64 timestamp, u32 configuration id, u64 position of the
//                   NEW_DATA}, the first all zero
//   END (0x0B)
//
// (Strings are u32 length including the terminating NUL, then the characters and the NUL.)
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handtrack::test {

namespace oni_detail {

// Record types and constants of OniDataRecords.h / DataRecords.h.
enum : std::uint32_t {
  kRecordIntProperty = 0x03,
  kRecordGeneralProperty = 0x06,
  kRecordNodeRemoved = 0x07,
  kRecordNodeDataBegin = 0x08,
  kRecordNodeStateReady = 0x09,
  kRecordNewData = 0x0A,
  kRecordEnd = 0x0B,
  kRecordNodeAdded = 0x0D,
  kRecordSeekTable = 0x0E,
};
constexpr std::uint32_t kRecordMagic = 0x0052494E;  // "NIR\0"
constexpr std::size_t kRecordHeaderSize = 28;
constexpr std::uint32_t kNodeTypeDepth = 2;
constexpr std::uint32_t kNodeTypeImage = 3;
constexpr std::uint32_t kCodecUncompressed = 'N' | ('O' << 8) | ('N' << 16) | ('E' << 24);
constexpr std::uint64_t kXnPixelFormatRgb24 = 1;
constexpr std::uint64_t kXnPixelFormatGray16 = 4;
constexpr std::uint64_t kOniPixelFormatDepth1Mm = 100;  // ONI_PIXEL_FORMAT_DEPTH_1_MM
constexpr std::uint64_t kOniPixelFormatRgb888 = 200;    // ONI_PIXEL_FORMAT_RGB888

class Buffer {
 public:
  std::size_t size() const { return bytes_.size(); }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) { little(v, 2); }
  void u32(std::uint32_t v) { little(v, 4); }
  void u64(std::uint64_t v) { little(v, 8); }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    u8(0);
  }
  void raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }
  void patch32(std::size_t at, std::uint32_t v) { patch(at, v, 4); }
  void patch64(std::size_t at, std::uint64_t v) { patch(at, v, 8); }

 private:
  void little(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void patch(std::size_t at, std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::vector<std::uint8_t> bytes_;
};

// Writes a record: header, then fields() appends the fields, then the payload (may be empty).
// Returns the record's position.
template <typename Fields>
std::size_t record(Buffer& out, std::uint32_t type, std::uint32_t node, std::uint64_t undo,
                   Fields&& fields, const void* payload = nullptr, std::size_t payload_size = 0) {
  const std::size_t start = out.size();
  out.u32(kRecordMagic);
  out.u32(type);
  out.u32(node);
  out.u32(0);  // fields size, patched below
  out.u32(static_cast<std::uint32_t>(payload_size));
  out.u64(undo);
  if (out.size() - start != kRecordHeaderSize) throw std::logic_error("oni writer: header size");
  fields();
  out.patch32(start + 12, static_cast<std::uint32_t>(out.size() - start));
  if (payload_size > 0) out.raw(payload, payload_size);
  return start;
}

inline void intProperty(Buffer& out, std::uint32_t node, const std::string& name,
                        std::uint64_t value) {
  record(out, kRecordIntProperty, node, 0, [&] {
    out.str(name);
    out.u32(8);
    out.u64(value);
  });
}

template <typename Body>
void generalProperty(Buffer& out, std::uint32_t node, const std::string& name, std::uint32_t size,
                     Body&& body) {
  record(out, kRecordGeneralProperty, node, 0, [&] {
    out.str(name);
    out.u32(size);
    const std::size_t before = out.size();
    body();
    if (out.size() - before != size) throw std::logic_error("oni writer: property size");
  });
}

struct Stream {
  std::uint32_t node = 0;
  std::uint32_t type = 0;
  std::string name;
  std::uint64_t xn_pixel_format = 0;
  std::uint64_t oni_pixel_format = 0;
  std::uint32_t bytes_per_pixel = 0;
  std::vector<std::vector<std::uint8_t>> frames;  // raw payloads
  std::size_t node_added_pos = 0;
  std::size_t last_data_pos = 0;
  std::vector<std::size_t> data_pos;
};

}  // namespace oni_detail

/// Writes `path` as an OpenNI2 recording of colors_bgr.size() frames: a depth stream (16-bit mm,
/// ONI_PIXEL_FORMAT_DEPTH_1_MM) of depths_mm16 (CV_16UC1) and a colour stream (RGB888) of
/// colors_bgr (CV_8UC3, BGR), all of one size, both with the fields of view given (radians) and
/// frame i at timestamp round(i * 1e6 / fps) µs. An empty colors_bgr writes a depth-only
/// recording (node 1 alone, no colour stream). std::invalid_argument on bad inputs,
/// std::runtime_error when the file cannot be written.
inline void writeOniRecording(const std::string& path, const std::vector<cv::Mat>& colors_bgr,
                              const std::vector<cv::Mat>& depths_mm16, double hfov_rad,
                              double vfov_rad, double fps) {
  using namespace oni_detail;
  const bool with_color = !colors_bgr.empty();
  if (depths_mm16.empty() || (with_color && colors_bgr.size() != depths_mm16.size())) {
    throw std::invalid_argument(
        "writeOniRecording: need >= 1 depth image and as many colour images (or none)");
  }
  if (!(fps > 0.0)) throw std::invalid_argument("writeOniRecording: fps must be > 0");
  const int width = depths_mm16[0].cols;
  const int height = depths_mm16[0].rows;
  const auto n = static_cast<std::uint32_t>(depths_mm16.size());

  Stream depth;
  depth.node = 1;
  depth.type = kNodeTypeDepth;
  depth.name = "Depth";
  depth.xn_pixel_format = kXnPixelFormatGray16;
  depth.oni_pixel_format = kOniPixelFormatDepth1Mm;
  depth.bytes_per_pixel = 2;
  Stream color;
  color.node = 2;
  color.type = kNodeTypeImage;
  color.name = "Image";
  color.xn_pixel_format = kXnPixelFormatRgb24;
  color.oni_pixel_format = kOniPixelFormatRgb888;
  color.bytes_per_pixel = 3;
  const cv::Mat no_color(height, width, CV_8UC3, cv::Scalar::all(0));  // not written
  for (std::size_t i = 0; i < depths_mm16.size(); ++i) {
    const cv::Mat& c = with_color ? colors_bgr[i] : no_color;
    const cv::Mat& d = depths_mm16[i];
    if (c.type() != CV_8UC3 || d.type() != CV_16UC1 || c.cols != width || c.rows != height ||
        d.cols != width || d.rows != height) {
      throw std::invalid_argument("writeOniRecording: frame " + std::to_string(i) +
                                  " is not CV_8UC3 + CV_16UC1 of the first frame's size");
    }
    std::vector<std::uint8_t> rgb_bytes;
    rgb_bytes.reserve(c.total() * 3);
    std::vector<std::uint8_t> depth_bytes;
    depth_bytes.reserve(d.total() * 2);
    for (int r = 0; r < height; ++r) {
      const auto* crow = c.ptr<cv::Vec3b>(r);
      const auto* drow = d.ptr<std::uint16_t>(r);
      for (int x = 0; x < width; ++x) {
        rgb_bytes.insert(rgb_bytes.end(), {crow[x][2], crow[x][1], crow[x][0]});
        depth_bytes.push_back(static_cast<std::uint8_t>(drow[x] & 0xFF));
        depth_bytes.push_back(static_cast<std::uint8_t>(drow[x] >> 8));
      }
    }
    if (with_color) color.frames.push_back(std::move(rgb_bytes));
    depth.frames.push_back(std::move(depth_bytes));
  }
  std::vector<Stream*> streams{&depth};
  if (with_color) streams.push_back(&color);
  std::vector<std::uint64_t> timestamps(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    timestamps[i] = static_cast<std::uint64_t>(std::llround(i * 1e6 / fps));
  }
  const std::uint64_t max_timestamp = timestamps.back();
  const auto fps_int = static_cast<std::uint32_t>(std::lround(fps));

  Buffer out;
  // File header.
  out.raw("NI10", 4);
  out.u8(1);
  out.u8(0);
  out.u16(1);
  out.u32(0);
  out.u64(max_timestamp);
  out.u32(static_cast<std::uint32_t>(streams.size()));  // largest node id

  std::vector<std::size_t> seek_field_pos;  // where each NODE_ADDED's seek table position is
  for (Stream* s : streams) {
    s->node_added_pos = record(out, kRecordNodeAdded, s->node, 0, [&] {
      out.str(s->name);
      out.u32(s->type);
      out.u32(kCodecUncompressed);
      out.u32(n);
      out.u64(0);
      out.u64(max_timestamp);
      seek_field_pos.push_back(out.size());
      out.u64(0);  // patched once the seek table is written
    });
    generalProperty(out, s->node, "xnMapOutputMode", 12, [&] {
      out.u32(static_cast<std::uint32_t>(width));
      out.u32(static_cast<std::uint32_t>(height));
      out.u32(fps_int);
    });
    intProperty(out, s->node, "xnPixelFormat", s->xn_pixel_format);
    intProperty(out, s->node, "oniPixelFormat", s->oni_pixel_format);
    intProperty(out, s->node, "oniRequiredFrameSize",
                static_cast<std::uint64_t>(width) * height * s->bytes_per_pixel);
    intProperty(out, s->node, "xnIsGenerating", 1);
    if (s->type == kNodeTypeDepth) intProperty(out, s->node, "xnDeviceMaxDepth", 10000);
    generalProperty(out, s->node, "xnFOV", 16, [&] {
      out.f64(hfov_rad);
      out.f64(vfov_rad);
    });
    generalProperty(out, s->node, "xnCropping", 12, [&] {
      out.u32(0);  // disabled
      out.u16(0);
      out.u16(0);
      out.u16(0);
      out.u16(0);
    });
    intProperty(out, s->node, "xnMirror", 0);
    record(out, kRecordNodeStateReady, s->node, 0, [] {});
  }
  for (Stream* s : streams) {
    record(out, kRecordNodeDataBegin, s->node, 0, [&] {
      out.u32(n);
      out.u64(max_timestamp);
    });
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    for (Stream* s : streams) {
      const std::size_t pos = record(
          out, kRecordNewData, s->node, s->last_data_pos,
          [&] {
            out.u64(timestamps[i]);
            out.u32(i + 1);
          },
          s->frames[i].data(), s->frames[i].size());
      s->last_data_pos = pos;
      s->data_pos.push_back(pos);
    }
  }
  std::size_t which = 0;
  for (Stream* s : streams) {
    record(out, kRecordNodeRemoved, s->node, s->node_added_pos, [] {});
    Buffer table;
    for (int k = 0; k < 20; ++k) table.u8(0);  // entry 0: frames are numbered from 1
    for (std::uint32_t i = 0; i < n; ++i) {
      table.u64(timestamps[i]);
      table.u32(0);
      table.u64(s->data_pos[i]);
    }
    const std::size_t table_pos = record(
        out, kRecordSeekTable, s->node, 0, [] {}, table.bytes().data(), table.size());
    out.patch64(seek_field_pos[which++], table_pos);
  }
  record(out, kRecordEnd, 0, 0, [] {});

  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(reinterpret_cast<const char*>(out.bytes().data()),
             static_cast<std::streamsize>(out.size()));
  file.close();
  if (!file) throw std::runtime_error("writeOniRecording: cannot write " + path);
}

}  // namespace handtrack::test
