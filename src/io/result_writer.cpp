// ResultWriter: tracking results as JSON Lines or CSV (include/handtrack/io/result_writer.hpp,
// docs/output.md).
#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/io/result_writer.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

namespace handtrack::io {

namespace {

using OrderedJson = nlohmann::ordered_json;

// Shortest text that reads back as the same double.
std::string number(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s.precision(17);
  s << v;
  // Prefer the short form when it round-trips.
  for (int digits = 6; digits < 17; ++digits) {
    std::ostringstream t;
    t.precision(digits);
    t << v;
    if (std::stod(t.str()) == v) return t.str();
  }
  return s.str();
}

}  // namespace

ResultFormat parseResultFormat(const std::string& name) {
  if (name == "jsonl") return ResultFormat::kJsonLines;
  if (name == "csv") return ResultFormat::kCsv;
  throw InvalidArgument("unknown result format '" + name + "' (jsonl or csv)");
}

std::string ResultWriter::jsonLine(const TrackResult& r, double timestamp_s,
                                   const std::map<std::string, double>& extra) {
  OrderedJson j;
  j["frame"] = r.frame;
  j["timestamp_s"] = timestamp_s;
  j["state"] = toString(r.state);
  j["confidence"] = r.confidence;
  j["energy"] = r.energy;
  OrderedJson pose = OrderedJson::object();
  for (int i = 0; i < HandPose::kNumParameters; ++i) pose[HandPose::parameterName(i)] = r.pose[i];
  j["pose"] = pose;
  OrderedJson kp = OrderedJson::array();
  for (std::size_t i = 0; i < r.keypoints.size(); ++i) {
    const Eigen::Vector3f& k = r.keypoints[i];
    kp.push_back({{"name", HandModel::keypointName(static_cast<int>(i))},
                  {"xyz_mm", {k.x(), k.y(), k.z()}}});
  }
  j["keypoints"] = kp;
  for (const auto& [key, value] : extra) j[key] = value;
  j["units"] = {
      {"length", "mm"}, {"angle", "rad"}, {"frame", "camera (x right, y down, z forward)"}};
  return j.dump();
}

std::string ResultWriter::csvHeader() {
  std::string h = "frame,timestamp_s,state,confidence,energy";
  for (int i = 0; i < HandPose::kNumParameters; ++i) h += "," + HandPose::parameterName(i);
  for (int i = 0; i < HandModel::kNumKeypoints; ++i) {
    const std::string& k = HandModel::keypointName(i);
    h += "," + k + "_x_mm," + k + "_y_mm," + k + "_z_mm";
  }
  return h;
}

std::string ResultWriter::csvRow(const TrackResult& r, double timestamp_s) {
  std::string row = std::to_string(r.frame) + "," + number(timestamp_s) + "," + toString(r.state) +
                    "," + number(r.confidence) + "," + number(r.energy);
  for (int i = 0; i < HandPose::kNumParameters; ++i) row += "," + number(r.pose[i]);
  for (int i = 0; i < HandModel::kNumKeypoints; ++i) {
    const bool have = static_cast<std::size_t>(i) < r.keypoints.size();
    for (int c = 0; c < 3; ++c) {
      row += ",";
      if (have) row += number(static_cast<double>(r.keypoints[static_cast<std::size_t>(i)][c]));
    }
  }
  return row;
}

struct ResultWriter::Impl {
  Impl(const std::string& p, ResultFormat f) : path(p), format(f), out(p, std::ios::trunc) {}

  // The line and its newline are handed to the file in one piece and flushed at once: the
  // stream is flushed after every line, so its buffer is empty here and the whole line leaves
  // in one write (libstdc++ writes a chunk of 1 KiB or more straight through, a shorter one from
  // the buffer on flush). A process killed at any moment leaves only whole lines on disk.
  void writeLine(std::string line) {
    line += '\n';
    out.write(line.data(), static_cast<std::streamsize>(line.size()));
    out.flush();
  }

  std::string path;
  ResultFormat format;
  std::ofstream out;
  std::int64_t records = 0;
  bool closed = false;
};

ResultWriter::ResultWriter(const std::string& path, ResultFormat format)
    : impl_(std::make_unique<Impl>(path, format)) {
  if (!impl_->out) {
    throw RuntimeError("ResultWriter: cannot write '" + path + "': " + std::strerror(errno));
  }
  if (format == ResultFormat::kCsv) {
    impl_->writeLine(csvHeader());
    if (!impl_->out) throw RuntimeError("ResultWriter: writing '" + path + "' failed");
  }
}

ResultWriter::ResultWriter(ResultWriter&&) noexcept = default;

ResultWriter& ResultWriter::operator=(ResultWriter&& other) noexcept {
  if (this != &other) {
    try {
      if (impl_) close();
    } catch (...) {  // NOLINT(bugprone-empty-catch): as the destructor; close() can report
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

ResultWriter::~ResultWriter() {
  if (!impl_) return;
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor cannot report; close() can
  }
}

const std::string& ResultWriter::path() const {
  static const std::string kNone;
  return impl_ ? impl_->path : kNone;
}

std::int64_t ResultWriter::records() const { return impl_ ? impl_->records : 0; }

void ResultWriter::write(const TrackResult& result, double timestamp_s,
                         const std::map<std::string, double>& extra) {
  if (!impl_) throw InvalidArgument("ResultWriter::write: the writer was moved from");
  Impl& w = *impl_;
  if (w.closed) throw RuntimeError("ResultWriter: '" + w.path + "' is already closed");
  w.writeLine(w.format == ResultFormat::kCsv ? csvRow(result, timestamp_s)
                                             : jsonLine(result, timestamp_s, extra));
  if (!w.out) throw RuntimeError("ResultWriter: writing '" + w.path + "' failed");
  ++w.records;
}

void ResultWriter::close() {
  if (!impl_) throw InvalidArgument("ResultWriter::close: the writer was moved from");
  Impl& w = *impl_;
  if (w.closed) return;
  w.closed = true;
  w.out.close();
  if (w.out.fail()) throw RuntimeError("ResultWriter: closing '" + w.path + "' failed");
}

}  // namespace handtrack::io
