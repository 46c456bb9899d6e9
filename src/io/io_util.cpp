// Internal helpers of the frame sources and writers: checked file and image reading (with a
// structural PNG check so that truncated or corrupt files give a clear error instead of
// reaching libpng), index-file parsing, number formatting, directory listing, frame validation.
#include "io/io_util.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <handtrack/errors.hpp>

namespace handtrack::io::detail {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void invalid(const std::string& context, const std::string& path,
                          const std::string& problem) {
  throw InvalidArgument(context + ": " + path + ": " + problem);
}

std::vector<unsigned char> readBytes(const std::string& path, const std::string& context) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw RuntimeError(context + ": " + path + ": file does not exist");
  }
  if (!fs::is_regular_file(path, ec)) {
    throw RuntimeError(context + ": " + path + ": is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeError(context + ": " + path + ": cannot be opened for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (!in || size < 0) throw RuntimeError(context + ": " + path + ": cannot determine its size");
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != size) throw RuntimeError(context + ": " + path + ": read error");
  return bytes;
}

// CRC-32 (ISO 3309, the one PNG uses) of `n` bytes, table-driven.
std::uint32_t crc32(const unsigned char* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::uint32_t bigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1A, '\n'};

bool hasPngSignature(const std::vector<unsigned char>& bytes) {
  return bytes.size() >= kPngSignature.size() &&
         std::equal(kPngSignature.begin(), kPngSignature.end(), bytes.begin());
}

// Walks the PNG's chunks: each must fit in the file and match its CRC, the first must be IHDR and
// the walk must reach IEND. Throws InvalidArgument saying where the file breaks.
void checkPngStructure(const std::vector<unsigned char>& bytes, const std::string& path,
                       const std::string& context) {
  std::size_t pos = kPngSignature.size();
  bool first = true;
  while (true) {
    if (bytes.size() - pos < 12) {
      invalid(
          context, path,
          "truncated PNG: " + std::to_string(bytes.size()) + " bytes end before the IEND chunk");
    }
    const std::uint32_t length = bigEndian32(&bytes[pos]);
    const std::string type(reinterpret_cast<const char*>(&bytes[pos + 4]), 4);
    if (length > bytes.size() - pos - 12) {
      invalid(context, path,
              "truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) + " declares " +
                  std::to_string(length) + " bytes but the file ends after " +
                  std::to_string(bytes.size()) + " bytes");
    }
    if (first && type != "IHDR") {
      invalid(context, path, "corrupt PNG: the first chunk is '" + type + "', not 'IHDR'");
    }
    first = false;
    const std::uint32_t stored = bigEndian32(&bytes[pos + 8 + length]);
    if (crc32(&bytes[pos + 4], std::size_t{length} + 4) != stored) {
      invalid(context, path,
              "corrupt PNG: CRC mismatch in chunk '" + type + "' at byte " + std::to_string(pos));
    }
    pos += 12 + length;
    if (type == "IEND") return;
  }
}

}  // namespace

std::string frameContext(const std::string& source, std::int64_t index) {
  return source + ", frame " + std::to_string(index);
}

std::string describeType(const cv::Mat& image) {
  const char* depth = "?";
  switch (image.depth()) {
    case CV_8U:
      depth = "8-bit";
      break;
    case CV_8S:
      depth = "8-bit signed";
      break;
    case CV_16U:
      depth = "16-bit";
      break;
    case CV_16S:
      depth = "16-bit signed";
      break;
    case CV_32S:
      depth = "32-bit integer";
      break;
    case CV_32F:
      depth = "32-bit float";
      break;
    case CV_64F:
      depth = "64-bit float";
      break;
    default:
      break;
  }
  return std::string(depth) + " " + std::to_string(image.channels()) + "-channel";
}

std::string describeCamera(const CameraIntrinsics& camera) {
  std::ostringstream out;
  out << "fx=" << camera.fx << " fy=" << camera.fy << " cx=" << camera.cx << " cy=" << camera.cy
      << " " << camera.width << "x" << camera.height;
  return out.str();
}

bool isFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

cv::Mat readImage(const std::string& path, const std::string& context) {
  const std::vector<unsigned char> bytes = readBytes(path, context);
  if (bytes.empty()) invalid(context, path, "the file is empty (0 bytes)");
  if (hasPngSignature(bytes)) checkPngStructure(bytes, path, context);
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    invalid(context, path, std::string("cannot be decoded: ") + e.what());
  }
  if (image.empty()) {
    invalid(context, path, "cannot be decoded as an image (corrupt, or not a format OpenCV reads)");
  }
  return image;
}

cv::Mat readColorImage(const std::string& path, const std::string& context) {
  cv::Mat image = readImage(path, context);
  if (image.type() != CV_8UC3) {
    invalid(context, path,
            "colour image is " + describeType(image) + ", expected 8-bit 3-channel (BGR)");
  }
  return image;
}

cv::Mat depthFromUnits(const cv::Mat& raw, double mm_per_unit, const std::string& path,
                       const std::string& context) {
  if (raw.type() != CV_16UC1) {
    invalid(context, path, "depth image is " + describeType(raw) + ", expected 16-bit 1-channel");
  }
  cv::Mat depth(raw.size(), CV_32FC1);
  for (int r = 0; r < raw.rows; ++r) {
    const auto* in = raw.ptr<std::uint16_t>(r);
    auto* out = depth.ptr<float>(r);
    for (int c = 0; c < raw.cols; ++c) {
      out[c] = static_cast<float>(static_cast<double>(in[c]) * mm_per_unit);
    }
  }
  return depth;
}

void checkDepthValues(const cv::Mat& depth_mm, const std::string& path,
                      const std::string& context) {
  for (int r = 0; r < depth_mm.rows; ++r) {
    const auto* row = depth_mm.ptr<float>(r);
    for (int c = 0; c < depth_mm.cols; ++c) {
      const float v = row[c];
      if (!std::isfinite(v) || v < 0.0F) {
        std::ostringstream msg;
        msg << "depth must be finite and >= 0, got " << v << " at pixel (" << c << ", " << r << ")";
        invalid(context, path, msg.str());
      }
    }
  }
}

void checkGeometry(const cv::Mat& color, const cv::Mat& depth, const CameraIntrinsics& camera,
                   const std::string& color_path, const std::string& depth_path,
                   const std::string& context) {
  if (color.empty()) {  // a depth-only frame
    if (depth.cols != camera.width || depth.rows != camera.height) {
      std::ostringstream msg;
      msg << context << ": depth " << depth_path << " is " << depth.cols << "x" << depth.rows
          << " but the intrinsics are for " << camera.width << "x" << camera.height;
      throw InvalidArgument(msg.str());
    }
    return;
  }
  if (color.size() != depth.size()) {
    std::ostringstream msg;
    msg << context << ": colour " << color_path << " is " << color.cols << "x" << color.rows
        << " but depth " << depth_path << " is " << depth.cols << "x" << depth.rows;
    throw InvalidArgument(msg.str());
  }
  if (color.cols != camera.width || color.rows != camera.height) {
    std::ostringstream msg;
    msg << context << ": images " << color_path << " and " << depth_path << " are " << color.cols
        << "x" << color.rows << " but the intrinsics are for " << camera.width << "x"
        << camera.height;
    throw InvalidArgument(msg.str());
  }
}

void throwMissingColour(const std::string& source, std::int64_t index,
                        const std::string& depth_path, const std::string& color_path) {
  throw InvalidArgument(frameContext(source, index) + ": depth image " + depth_path +
                        " has no colour image " + color_path +
                        ", but other frames of the recording have colour: a recording is either "
                        "colour + depth in every frame or depth-only (no colour at all)");
}

std::vector<IndexLine> readIndexFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw RuntimeError(path + ": index file does not exist");
  }
  std::ifstream in(path);
  if (!in) throw RuntimeError(path + ": index file cannot be opened for reading");
  std::vector<IndexLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    std::istringstream fields(text);
    IndexLine line;
    line.line_number = number;
    for (std::string field; fields >> field;) line.fields.push_back(field);
    if (line.fields.empty() || line.fields.front().front() == '#') continue;
    lines.push_back(std::move(line));
  }
  if (in.bad()) throw RuntimeError(path + ": read error");
  return lines;
}

double parseNumber(const std::string& text, const std::string& path, int line,
                   const std::string& what) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw InvalidArgument(path + ":" + std::to_string(line) + ": " + what +
                          " must be a finite number, got '" + text + "'");
  }
  return value;
}

std::string formatNumber(double value) {
  std::array<char, 400> buffer{};
  const auto [ptr, ec] =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::fixed);
  if (ec != std::errc()) {
    throw InvalidArgument("formatNumber: cannot format " + std::to_string(value));
  }
  return std::string(buffer.data(), ptr);
}

std::optional<CameraIntrinsics> overrideCamera(const FrameSourceOptions& options) {
  if (options.camera) return options.camera;
  if (!options.intrinsics_path.empty()) return readIntrinsicsFile(options.intrinsics_path).camera;
  return std::nullopt;
}

std::vector<NumberedFile> listNumberedFiles(const std::string& directory, const std::string& prefix,
                                            const std::string& suffix) {
  std::map<std::int64_t, NumberedFile> found;
  std::error_code ec;
  fs::directory_iterator it(directory, ec);
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() ||
        name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    std::int64_t number = 0;
    const auto [ptr, conv] = std::from_chars(digits.data(), digits.data() + digits.size(), number);
    if (conv != std::errc() || ptr != digits.data() + digits.size()) {
      throw InvalidArgument(it->path().string() + ": frame number " + digits + " is out of range");
    }
    auto [pos, inserted] = found.emplace(number, NumberedFile{number, digits, it->path().string()});
    if (!inserted) {
      throw InvalidArgument(directory + ": files " + pos->second.path + " and " +
                            it->path().string() + " carry the same frame number " +
                            std::to_string(number));
    }
  }
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  std::vector<NumberedFile> files;
  files.reserve(found.size());
  for (auto& entry : found) files.push_back(std::move(entry.second));
  return files;
}

}  // namespace handtrack::io::detail
