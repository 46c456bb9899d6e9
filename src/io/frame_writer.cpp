// Writers of the TUM RGB-D layout and of the image-pair folder, so that any frame source can be
// recorded and replayed: images first, then the index line (one write, flushed per frame), so an
// interrupted recording's index only lists frames whose images are whole, and a killed one
// loses at most the frame in flight.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <handtrack/errors.hpp>

#include "io/formats.hpp"
#include "io/frame_checks.hpp"
#include "io/index_files.hpp"

namespace handtrack::io::detail {

namespace fs = std::filesystem;

namespace {

void writeImage(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw RuntimeError(path + ": cannot write the image: " + e.what());
  }
  if (!ok) throw RuntimeError(path + ": cannot write the image");
}

// Appends `line` (with its newline) to an index file in one write and flushes it, so that a
// recording killed at any moment leaves only whole index lines, each naming images that were
// written before it (the stream's buffer is empty between lines: see ResultWriter::writeLine).
void appendLine(std::ofstream& out, std::string line) {
  line += '\n';
  out.write(line.data(), static_cast<std::streamsize>(line.size()));
  out.flush();
}

std::ofstream openIndex(const std::string& path, const std::string& header) {
  std::ofstream out(path);
  if (!out) throw RuntimeError(path + ": cannot be opened for writing");
  out << header;
  out.flush();
  if (!out) throw RuntimeError(path + ": write error");
  return out;
}

// The checks and depth conversion common to both formats.
class FileWriter : public FrameWriter {
 public:
  FileWriter(std::string name, const CameraIntrinsics& camera, double units_per_mm)
      : name_(std::move(name)), camera_(camera), units_per_mm_(units_per_mm) {}

  void write(const RgbdFrame& frame) final {
    if (closed_) throw InvalidArgument(name_ + ": write() after close()");
    const std::string context = frameContext(name_, frame.index);
    check(frame, context);
    const cv::Mat depth_units = toUnits(frame.depth, context);
    writeFrame(frame, depth_units);
    depth_only_ = frame.color.empty();
    previous_timestamp_ = frame.timestamp_s;
    ++written_;
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    closeIndexes();
  }

 protected:
  /// Writes the images and index lines of one checked frame (depth in format units, 16-bit).
  virtual void writeFrame(const RgbdFrame& frame, const cv::Mat& depth_units) = 0;
  /// Flushes and closes the index files (RuntimeError on failure).
  virtual void closeIndexes() = 0;

  static void closeIndex(std::ofstream& out, const std::string& path) {
    out.close();
    if (!out) throw RuntimeError(path + ": write error while closing");
  }

  std::int64_t written() const { return written_; }

  /// close() for the derived destructors (a base destructor cannot reach their index files);
  /// a failure there cannot be reported, as FrameWriter::close() documents.
  void closeFromDestructor() noexcept {
    try {
      close();
    } catch (const RuntimeError&) {
      // Destructors must not throw; callers who need to know call close() themselves.
    }
  }

 private:
  void check(const RgbdFrame& frame, const std::string& context) const {
    const auto checkImage = [&](const cv::Mat& image, int type, const char* what,
                                const char* expected) {
      if (image.empty() || image.type() != type) {
        throw InvalidArgument(context + ": " + what + " image is " +
                              (image.empty() ? std::string("empty") : describeType(image)) +
                              ", expected " + expected);
      }
      if (image.cols != camera_.width || image.rows != camera_.height) {
        std::ostringstream msg;
        msg << context << ": " << what << " image is " << image.cols << "x" << image.rows
            << " but the writer's camera is " << camera_.width << "x" << camera_.height;
        throw InvalidArgument(msg.str());
      }
    };
    // A recording is colour + depth in every frame or depth-only in every frame (the first frame
    // decides): readers take a folder with colour for some frames only for an error.
    const bool depth_only = frame.color.empty();
    if (written_ > 0 && depth_only != depth_only_) {
      throw InvalidArgument(
          context + ": " +
          (depth_only
               ? "has no colour image, but the recording's first frame had one"
               : "has a colour image, but the recording's first frame had none (depth-only)") +
          ": a recording is colour + depth in every frame or depth-only in every frame");
    }
    if (!depth_only) checkImage(frame.color, CV_8UC3, "colour", "8-bit 3-channel (BGR)");
    checkImage(frame.depth, CV_32FC1, "depth", "32-bit float 1-channel (mm)");
    if (!std::isfinite(frame.timestamp_s) ||
        (written_ > 0 && frame.timestamp_s <= previous_timestamp_)) {
      std::ostringstream msg;
      msg.precision(17);
      msg << context << ": timestamp " << frame.timestamp_s
          << " must be finite and greater than the previous frame's";
      if (written_ > 0) msg << " (" << previous_timestamp_ << ")";
      throw InvalidArgument(msg.str());
    }
  }

  cv::Mat toUnits(const cv::Mat& depth_mm, const std::string& context) const {
    checkDepthValues(depth_mm, "depth image", context);
    cv::Mat units(depth_mm.size(), CV_16UC1);
    for (int r = 0; r < depth_mm.rows; ++r) {
      const auto* in = depth_mm.ptr<float>(r);
      auto* out = units.ptr<std::uint16_t>(r);
      for (int c = 0; c < depth_mm.cols; ++c) {
        const double value = std::round(static_cast<double>(in[c]) * units_per_mm_);
        if (value > 65535.0) {
          std::ostringstream msg;
          msg << context << ": depth " << in[c] << " mm at pixel (" << c << ", " << r
              << ") exceeds the format's 16-bit range (" << 65535.0 / units_per_mm_ << " mm)";
          throw InvalidArgument(msg.str());
        }
        out[c] = static_cast<std::uint16_t>(value);
      }
    }
    return units;
  }

  std::string name_;
  CameraIntrinsics camera_;
  double units_per_mm_;
  double previous_timestamp_ = 0.0;
  bool depth_only_ = false;  // the frames written have no colour (decided by the first)
  std::int64_t written_ = 0;
  bool closed_ = false;
};

// TUM: rgb/<t>.png, depth/<t>.png (5000 per metre), rgb.txt, depth.txt, intrinsics.json; a
// depth-only recording without rgb/ and rgb.txt.
class TumWriter final : public FileWriter {
 public:
  TumWriter(const std::string& directory, const CameraIntrinsics& camera)
      : FileWriter("TUM writer " + directory, camera, kUnitsPerMm), dir_(directory) {
    createDirectory("depth");
    writeIntrinsicsJson((dir_ / "intrinsics.json").string(), camera, 1.0 / kUnitsPerMm);
    depth_ = openIndex(indexPath("depth.txt"),
                       "# depth maps\n# written by libhandtrack\n# timestamp filename\n");
  }

  ~TumWriter() override { closeFromDestructor(); }

 protected:
  void writeFrame(const RgbdFrame& frame, const cv::Mat& depth_units) override {
    const std::string stamp = formatNumber(frame.timestamp_s);
    const std::string color_name = "rgb/" + stamp + ".png";
    const std::string depth_name = "depth/" + stamp + ".png";
    // rgb/ and rgb.txt come with the first colour frame: a depth-only recording has neither,
    // which is what makes the reader take it for depth-only.
    if (!frame.color.empty() && !rgb_.is_open()) {
      createDirectory("rgb");
      rgb_ = openIndex(indexPath("rgb.txt"),
                       "# color images\n# written by libhandtrack\n# timestamp filename\n");
    }
    if (!frame.color.empty()) writeImage((dir_ / color_name).string(), frame.color);
    writeImage((dir_ / depth_name).string(), depth_units);
    if (!frame.color.empty()) appendLine(rgb_, stamp + " " + color_name);
    appendLine(depth_, stamp + " " + depth_name);
    if ((rgb_.is_open() && !rgb_) || !depth_) {
      throw RuntimeError(dir_.string() + ": write error in rgb.txt/depth.txt");
    }
  }

  void closeIndexes() override {
    // A recording closed before any frame keeps today's layout: an (empty) rgb.txt too.
    if (!rgb_.is_open() && written() == 0) {
      rgb_ = openIndex(indexPath("rgb.txt"),
                       "# color images\n# written by libhandtrack\n# timestamp filename\n");
    }
    if (rgb_.is_open()) closeIndex(rgb_, indexPath("rgb.txt"));
    closeIndex(depth_, indexPath("depth.txt"));
  }

 private:
  static constexpr double kUnitsPerMm = 5.0;  // TUM's 5000 per metre

  std::string indexPath(const char* name) const { return (dir_ / name).string(); }

  void createDirectory(const char* sub) const {
    std::error_code ec;
    if (!fs::create_directory(dir_ / sub, ec)) {
      throw RuntimeError((dir_ / sub).string() + ": cannot create the directory: " + ec.message());
    }
  }

  fs::path dir_;
  std::ofstream rgb_;
  std::ofstream depth_;
};

// Pairs: intrinsics.json, color_NNNNNN.png (not for depth-only frames), depth_NNNNNN.png,
// frames.txt.
class PairsWriter final : public FileWriter {
 public:
  PairsWriter(const std::string& directory, const CameraIntrinsics& camera,
              const FrameWriterOptions& options)
      : FileWriter("image-pair writer " + directory, camera, 1.0 / options.depth_unit_mm),
        dir_(directory) {
    writeIntrinsicsJson((dir_ / "intrinsics.json").string(), camera, options.depth_unit_mm);
    frames_ = openIndex(framesPath(), "# frame_number timestamp_s\n");
  }

  ~PairsWriter() override { closeFromDestructor(); }

 protected:
  void writeFrame(const RgbdFrame& frame, const cv::Mat& depth_units) override {
    char digits[32];
    std::snprintf(digits, sizeof digits, "%06lld", static_cast<long long>(written()));
    if (!frame.color.empty()) {  // depth-only frames: depth_N.png alone
      writeImage((dir_ / ("color_" + std::string(digits) + ".png")).string(), frame.color);
    }
    writeImage((dir_ / ("depth_" + std::string(digits) + ".png")).string(), depth_units);
    appendLine(frames_, std::string(digits) + " " + formatNumber(frame.timestamp_s));
    if (!frames_) throw RuntimeError(framesPath() + ": write error");
  }

  void closeIndexes() override { closeIndex(frames_, framesPath()); }

 private:
  std::string framesPath() const { return (dir_ / "frames.txt").string(); }

  fs::path dir_;
  std::ofstream frames_;
};

}  // namespace

std::unique_ptr<FrameWriter> openTumWriter(const std::string& directory,
                                           const CameraIntrinsics& camera) {
  return std::make_unique<TumWriter>(directory, camera);
}

std::unique_ptr<FrameWriter> openPairsWriter(const std::string& directory,
                                             const CameraIntrinsics& camera,
                                             const FrameWriterOptions& options) {
  return std::make_unique<PairsWriter>(directory, camera, options);
}

}  // namespace handtrack::io::detail
