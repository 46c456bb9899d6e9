// Shared pieces of the fuzz targets (docs/reliability_fuzz.md): the contract every target checks
// (a call either succeeds or throws one of libhandtrack's own errors), invariant checks that stop
// the run with a message, and a per-process temporary folder for parsers that take a path.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>

namespace handtrack::fuzz {

/// Stops the run (libFuzzer then saves the input) with `what` on stderr.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// fail(what) unless `condition`.
inline void check(bool condition, const std::string& what) {
  if (!condition) fail(what);
}

/// Runs `call`: returns true when it returned, false when it threw handtrack::InvalidArgument or
/// handtrack::RuntimeError (the library's way of rejecting bad input); any other exception
/// escaping (nlohmann::json's, cv::Exception, std::bad_alloc, ...) is a bug and stops the run.
/// With HANDTRACK_FUZZ_VERBOSE set in the environment, each rejection's message goes to stderr
/// (to see what a seed or a regression input reaches).
template <typename Call>
bool ownErrorsOnly(Call&& call) {
  static const bool verbose = std::getenv("HANDTRACK_FUZZ_VERBOSE") != nullptr;
  try {
    call();
    if (verbose) std::fprintf(stderr, "  accepted\n");
    return true;
  } catch (const InvalidArgument& e) {
    if (verbose) std::fprintf(stderr, "  InvalidArgument: %s\n", e.what());
    return false;
  } catch (const RuntimeError& e) {
    if (verbose) std::fprintf(stderr, "  RuntimeError: %s\n", e.what());
    return false;
  } catch (const std::exception& e) {
    fail(std::string("an exception other than handtrack's escaped: ") + typeid(e).name() + ": " +
         e.what());
  } catch (...) {
    fail("a non-std exception escaped");
  }
}

/// A folder of this process (created on first use, removed with its contents at exit).
class TempDir {
 public:
  static const std::filesystem::path& path() {
    static const TempDir dir;
    return dir.path_;
  }

  /// path() / name, with its contents replaced by the `size` bytes at `data`.
  static std::string write(const std::string& name, const std::uint8_t* data, std::size_t size) {
    const std::filesystem::path file = path() / name;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) fail("cannot write " + file.string());
    return file.string();
  }
  static std::string write(const std::string& name, const std::string& text) {
    return write(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }

  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

 private:
  TempDir() {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    if (ec) fail("no temporary directory: " + ec.message());
    path_ = base / ("handtrack-fuzz-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_, ec);
    if (!std::filesystem::create_directories(path_, ec)) {
      fail("cannot create " + path_.string() + ": " + ec.message());
    }
  }
  std::filesystem::path path_;
};

/// A sub-folder `name` of TempDir::path(), emptied (created when missing).
inline std::string freshFolder(const std::string& name) {
  const std::filesystem::path dir = TempDir::path() / name;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  if (ec) fail("cannot create " + dir.string() + ": " + ec.message());
  return dir.string();
}

/// The invariant of every decoded depth map: CV_32FC1 millimetres, finite and >= 0, of the
/// stated size.
inline void checkDepthMap(const cv::Mat& depth, int width, int height, const std::string& what) {
  check(depth.type() == CV_32FC1, what + ": depth is not CV_32FC1");
  check(depth.cols == width && depth.rows == height,
        what + ": depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
            ", expected " + std::to_string(width) + "x" + std::to_string(height));
  for (int r = 0; r < depth.rows; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      check(std::isfinite(row[c]) && row[c] >= 0.0F, what + ": depth at (" + std::to_string(c) +
                                                         ", " + std::to_string(r) +
                                                         ") is not finite and >= 0");
    }
  }
}

/// Width and height from the header of a PNG (IHDR) or a TIFF (first IFD's ImageWidth and
/// ImageLength), so that a target can give the readers intrinsics of the image's own size;
/// false when the bytes do not start like either.
inline bool imageSize(const std::uint8_t* data, std::size_t size, int& width, int& height) {
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t{data[at]} << 24) | (std::uint32_t{data[at + 1]} << 16) |
           (std::uint32_t{data[at + 2]} << 8) | std::uint32_t{data[at + 3]};
  };
  if (size >= 24 && data[0] == 0x89 && data[1] == 'P' && data[2] == 'N' && data[3] == 'G') {
    const std::uint32_t w = be32(16);
    const std::uint32_t h = be32(20);
    if (w == 0 || h == 0 || w > 100000 || h > 100000) return false;
    width = static_cast<int>(w);
    height = static_cast<int>(h);
    return true;
  }
  if (size < 8 || !((data[0] == 'I' && data[1] == 'I') || (data[0] == 'M' && data[1] == 'M'))) {
    return false;
  }
  const bool little = data[0] == 'I';
  const auto u16 = [&](std::size_t at) -> std::uint32_t {
    return little ? (data[at] | (data[at + 1] << 8)) : ((data[at] << 8) | data[at + 1]);
  };
  const auto u32 = [&](std::size_t at) -> std::uint32_t {
    return little ? (u16(at) | (u16(at + 2) << 16)) : ((u16(at) << 16) | u16(at + 2));
  };
  if (u16(2) != 42) return false;
  const std::size_t ifd = u32(4);
  if (ifd > size || size - ifd < 2) return false;
  const std::size_t entries = u16(ifd);
  std::uint32_t w = 0, h = 0;
  for (std::size_t i = 0; i < entries; ++i) {
    const std::size_t at = ifd + 2 + 12 * i;
    if (at > size || size - at < 12) break;
    const std::uint32_t tag = u16(at);
    const std::uint32_t type = u16(at + 2);
    const std::uint32_t value = type == 3 ? u16(at + 8) : u32(at + 8);
    if (tag == 256) w = value;
    if (tag == 257) h = value;
  }
  if (w == 0 || h == 0 || w > 100000 || h > 100000) return false;
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return true;
}

}  // namespace handtrack::fuzz
