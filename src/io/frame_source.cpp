// Format names and detection, option validation, and the factories that open a frame source or
// writer of a given format: all through the reader registry (readers.hpp), none lists a format.
#include <cmath>
#include <filesystem>
#include <sstream>
#include <system_error>
#include <vector>

#include <handtrack/errors.hpp>
#include <handtrack/io/frame_source.hpp>

#include "core/option_error.hpp"

#include "io/formats.hpp"
#include "io/readers.hpp"

namespace handtrack::io {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void badOption(const char* options, const char* field, double value,
                            const char* requirement) {
  handtrack::detail::failOption(options, field, requirement, value);
}

bool positive(double value) { return std::isfinite(value) && value > 0.0; }

// "a, b or c" of the rows that pass `keep`, by `field`.
template <typename Keep, typename Field>
std::string listOf(Keep keep, Field field, const char* last_separator) {
  std::vector<std::string> items;
  for (const detail::ReaderEntry& entry : detail::readerRegistry()) {
    if (keep(entry)) items.emplace_back(field(entry));
  }
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) text += i + 1 == items.size() ? last_separator : ", ";
    text += items[i];
  }
  return text;
}

}  // namespace

namespace detail {

bool hasFileStartingWith(const std::string& directory, const std::string& prefix,
                         const std::string& suffix) {
  std::error_code ec;
  fs::directory_iterator it(directory, ec);
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() >= prefix.size() + suffix.size() &&
        name.compare(0, prefix.size(), prefix) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return true;
    }
  }
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  return false;
}

}  // namespace detail

FrameSource::~FrameSource() = default;
FrameWriter::~FrameWriter() = default;

std::vector<FrameFormat> registeredFrameFormats() {
  std::vector<FrameFormat> formats;
  for (const detail::ReaderEntry& entry : detail::readerRegistry()) formats.push_back(entry.format);
  return formats;
}

FrameFormat parseFrameFormat(const std::string& name) {
  for (const detail::ReaderEntry& entry : detail::readerRegistry()) {
    if (name == entry.name) return entry.format;
  }
  throw InvalidArgument("frame format must be one of " +
                        listOf([](const detail::ReaderEntry&) { return true; },
                               [](const detail::ReaderEntry& e) { return e.name; }, ", ") +
                        "; got '" + name + "'");
}

std::string formatName(FrameFormat format) {
  return detail::readerEntry(format, "formatName").name;
}

FrameFormat detectFrameFormat(const std::string& path) {
  using detail::ReaderEntry;
  using detail::RecordingKind;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw RuntimeError(path + ": does not exist");
  const auto directories = [](const ReaderEntry& e) { return e.kind == RecordingKind::kDirectory; };
  const auto files = [](const ReaderEntry& e) { return e.kind == RecordingKind::kFile; };
  const auto label = [](const ReaderEntry& e) { return e.label; };
  if (!fs::is_directory(path, ec)) {
    for (const ReaderEntry& entry : detail::readerRegistry()) {
      if (entry.kind == RecordingKind::kFile && entry.detect(path)) return entry.format;
    }
    throw InvalidArgument(path + ": cannot detect the frame format: expected a directory (" +
                          listOf(directories, label, " or ") + " layout) or " +
                          listOf(files, label, " or "));
  }
  std::vector<FrameFormat> matches;
  for (const ReaderEntry& entry : detail::readerRegistry()) {
    if (entry.kind == RecordingKind::kDirectory && entry.detect(path)) {
      matches.push_back(entry.format);
    }
  }
  if (matches.size() == 1) return matches.front();
  if (matches.empty()) {
    throw InvalidArgument(path + ": cannot detect the frame format: looked for " +
                          listOf(
                              directories, [](const ReaderEntry& e) { return e.looks_for; }, ", ") +
                          "; found none");
  }
  std::string names;
  for (const FrameFormat f : matches) names += (names.empty() ? "" : ", ") + formatName(f);
  throw InvalidArgument(path + ": cannot detect the frame format: the directory matches several (" +
                        names + "); name the format explicitly");
}

bool formatAvailable(FrameFormat format) {
  return detail::readerEntry(format, "formatAvailable").open != nullptr;
}

void TumOptions::validate() const {
  if (!positive(depth_per_metre)) {
    badOption("TumOptions", "depth_per_metre", depth_per_metre, "finite and > 0");
  }
  if (!positive(max_time_difference_s)) {
    badOption("TumOptions", "max_time_difference_s", max_time_difference_s, "finite and > 0");
  }
}

void PairsOptions::validate() const {
  if (!positive(fps)) badOption("PairsOptions", "fps", fps, "finite and > 0");
}

void NyuOptions::validate() const {
  if (kinect < 1 || kinect > 3) badOption("NyuOptions", "kinect", kinect, "1, 2 or 3");
  if (!positive(fps)) badOption("NyuOptions", "fps", fps, "finite and > 0");
}

void OniOptions::validate() const {
  if (frame_timeout_ms < 1 || frame_timeout_ms > 600000) {
    badOption("OniOptions", "frame_timeout_ms", frame_timeout_ms, "in [1, 600000]");
  }
}

void FrameSourceOptions::validate() const {
  if (camera) camera->validate();
  if (camera && !intrinsics_path.empty()) {
    throw InvalidArgument(
        "FrameSourceOptions::camera and intrinsics_path: set at most one, got both (" +
        intrinsics_path + ")");
  }
  tum.validate();
  pairs.validate();
  nyu.validate();
  oni.validate();
}

void FrameWriterOptions::validate() const {
  if (!std::isfinite(depth_unit_mm) || depth_unit_mm <= 0.0) {
    handtrack::detail::failOption("FrameWriterOptions", "depth_unit_mm", "finite and > 0",
                                  depth_unit_mm);
  }
}

std::unique_ptr<FrameSource> openFrameSource(const std::string& path, FrameFormat format,
                                             const FrameSourceOptions& options) {
  options.validate();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw RuntimeError(path + ": does not exist");
  const detail::ReaderEntry& entry = detail::readerEntry(format, "openFrameSource");
  if (entry.open == nullptr) {
    throw RuntimeError(path + ": cannot read format '" + entry.name + "': " + entry.unavailable);
  }
  const bool right_kind = entry.kind == detail::RecordingKind::kDirectory
                              ? fs::is_directory(path, ec)
                              : fs::is_regular_file(path, ec);
  if (!right_kind) throw InvalidArgument(path + ": " + entry.wrong_kind);
  return entry.open(path, options);
}

std::unique_ptr<FrameWriter> openFrameWriter(const std::string& directory, FrameFormat format,
                                             const CameraIntrinsics& camera,
                                             const FrameWriterOptions& options) {
  camera.validate();
  options.validate();
  const detail::ReaderEntry& entry = detail::readerEntry(format, "openFrameWriter");
  if (entry.write == nullptr) {
    throw InvalidArgument("openFrameWriter: format must be " +
                          listOf([](const detail::ReaderEntry& e) { return e.write != nullptr; },
                                 [](const detail::ReaderEntry& e) { return e.name; }, " or ") +
                          ", got " + entry.name);
  }
  std::error_code ec;
  if (fs::exists(directory, ec)) {
    if (!fs::is_directory(directory, ec)) {
      throw InvalidArgument(directory + ": exists and is not a directory");
    }
    if (!fs::is_empty(directory, ec)) {
      throw InvalidArgument(directory +
                            ": directory is not empty; frames are only written to a new or empty "
                            "directory so that no stale frame is replayed");
    }
  } else if (!fs::create_directories(directory, ec)) {
    throw RuntimeError(directory + ": cannot create the directory: " + ec.message());
  }
  return entry.write(directory, camera, options);
}

}  // namespace handtrack::io
