// Internal: the reader registry, the one table of the recording formats (src/io/readers.cpp):
// per format its name, how a path of it is recognised, and the functions that open a reader
// and a writer of it. Every function of frame_source.hpp that takes a FrameFormat
// (parseFrameFormat, formatName, detectFrameFormat, formatAvailable, openFrameSource,
// openFrameWriter) goes through it; nothing else lists the formats. A new format is a reader in
// its own source file (declared in formats.hpp) and one row of the table (docs/architecture.md).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <handtrack/camera.hpp>
#include <handtrack/io/frame_source.hpp>

namespace handtrack::io::detail {

/// What a format's recordings are on disk.
enum class RecordingKind { kDirectory, kFile };

/// One row of the registry.
struct ReaderEntry {
  FrameFormat format;
  /// The name parseFrameFormat() accepts and formatName() gives (the CLI's --format).
  const char* name;
  /// How detectFrameFormat()'s messages call it: "TUM" (a directory layout) or "an .oni file".
  const char* label;
  RecordingKind kind;
  /// What detection looks for, in its message when nothing matches (directory formats).
  const char* looks_for;
  /// Whether `path` (existing, a directory or a file as `kind`) is of this format. May throw
  /// RuntimeError when the directory cannot be listed, or InvalidArgument for a listing that
  /// cannot be one recording (two files with one number).
  bool (*detect)(const std::string& path);
  /// Opens a reader (path existing and of `kind`, options validated); null when this build
  /// cannot read the format (then `unavailable` says why).
  std::unique_ptr<FrameSource> (*open)(const std::string& path, const FrameSourceOptions& options);
  const char* unavailable;
  /// openFrameSource()'s message for a path of the wrong kind, after "<path>: ".
  const char* wrong_kind;
  /// Opens a writer (directory created and empty, camera and options validated); null when the
  /// format is only read.
  std::unique_ptr<FrameWriter> (*write)(const std::string& directory,
                                        const CameraIntrinsics& camera,
                                        const FrameWriterOptions& options);
};

/// Every format, in FrameFormat's order.
const std::vector<ReaderEntry>& readerRegistry();

/// The row of `format`; InvalidArgument "<function>: unknown FrameFormat value N" for a value
/// that has none.
const ReaderEntry& readerEntry(FrameFormat format, const char* function);

}  // namespace handtrack::io::detail
