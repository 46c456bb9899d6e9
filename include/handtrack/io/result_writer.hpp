// ResultWriter: tracking results to files people can use, one record per frame, in JSON Lines
// or CSV (the schema with a reader snippet: docs/output.md).
//
// JSON Lines: one object per line,
//   {"frame": 12, "timestamp_s": 0.4, "state": "tracking", "confidence": 0.83, "energy": 5.1,
//    "pose": {"position_x": ..., ..., "pinky_distal_flexion": ...},
//    "keypoints": [{"name": "wrist", "xyz_mm": [x, y, z]}, ... 21 in MediaPipe order],
//    "units": {"length": "mm", "angle": "rad", "frame": "camera (x right, y down, z forward)"}}
// plus any extra fields the caller adds (e.g. "delta_mm" in the demo).
// CSV: a header row, then one row per frame: frame, timestamp_s, state, confidence, energy, the
// 27 parameters by name, then <keypoint>_x_mm, <keypoint>_y_mm, <keypoint>_z_mm for the 21
// keypoints.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include <handtrack/export.hpp>
#include <handtrack/track_result.hpp>

namespace handtrack::io {

enum class ResultFormat { kJsonLines, kCsv };

/// "jsonl" / "csv" ↔ ResultFormat; InvalidArgument naming the valid names otherwise.
HANDTRACK_EXPORT ResultFormat parseResultFormat(const std::string& name);

/// Threads: one thread at a time per writer; distinct writers (to distinct files) may be used
/// concurrently; the static jsonLine()/csvHeader()/csvRow() are pure and may be called from any
/// thread.
class HANDTRACK_EXPORT ResultWriter {
 public:
  /// Opens (truncates) `path`; RuntimeError when it cannot be written.
  ResultWriter(const std::string& path, ResultFormat format);
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;
  /// Moves the open file; the moved-from writer holds none (write() and close() on it throw
  /// InvalidArgument, its destructor does nothing).
  ResultWriter(ResultWriter&&) noexcept;
  ResultWriter& operator=(ResultWriter&&) noexcept;

  /// Appends one frame's record as one complete line, in one write, and flushes it: a process
  /// killed (even by SIGKILL) leaves whole lines only and loses at most the frame in flight;
  /// the tests kill handtrack_track and parse what is left (docs/reliability.md). `extra` adds
  /// numeric fields (JSON Lines only; CSV rows keep the fixed columns). RuntimeError on a write
  /// failure.
  void write(const TrackResult& result, double timestamp_s,
             const std::map<std::string, double>& extra = {});
  /// Closes the file; RuntimeError if anything failed. Called by the destructor (which cannot
  /// report).
  void close();

  /// The file written ("" for a moved-from writer) and the records written to it so far.
  const std::string& path() const;
  std::int64_t records() const;

  /// The JSON object of one result, as written (one line, no newline).
  static std::string jsonLine(const TrackResult& result, double timestamp_s,
                              const std::map<std::string, double>& extra = {});
  /// The CSV header row and one result's row (no newline).
  static std::string csvHeader();
  static std::string csvRow(const TrackResult& result, double timestamp_s);

 private:
  struct Impl;  // the file stream and counters (src/io/result_writer.cpp)
  std::unique_ptr<Impl> impl_;
};

}  // namespace handtrack::io
