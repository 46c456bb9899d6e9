// Writes the seed corpora of the fuzz targets that are not hand-written text (docs/
// reliability_fuzz.md): the default hand descriptions, pose files, a skin model, 16-bit PNG, float
// TIFF and NYU depth images, tiny .oni recordings and ObservationBuilder inputs. Deterministic
// (no randomness): rerunning it rewrites the same files.
//   cmake --build build --target fuzz_make_seeds && build/tests/fuzz/fuzz_make_seeds
//   tests/fuzz/corpus
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <handtrack/hand_description.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/skin_detector.hpp>

#include "make_oni_recording.hpp"

namespace fs = std::filesystem;
using namespace handtrack;

namespace {

void writeBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void writeText(const fs::path& path, const std::string& text) {
  writeBytes(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}

void writeImage(const fs::path& path, const cv::Mat& image, const std::string& ext,
                const std::vector<int>& params = {}) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(ext, image, bytes, params)) throw std::runtime_error("cannot encode " + ext);
  writeBytes(path, bytes);
}

// A hand-like blob: depth `near` mm inside an ellipse with a "forearm" strip, `far` elsewhere.
cv::Mat blobDepth(int width, int height, float near_mm, float far_mm) {
  cv::Mat depth(height, width, CV_32FC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double dx = (x - width * 0.5) / (width * 0.22);
      const double dy = (y - height * 0.4) / (height * 0.3);
      const bool hand = dx * dx + dy * dy <= 1.0;
      const bool arm = std::abs(x - width * 0.5) < width * 0.08 && y > height * 0.4;
      depth.at<float>(y, x) = hand || arm ? near_mm + static_cast<float>(x % 3) : far_mm;
    }
  }
  return depth;
}

cv::Mat skinColour(const cv::Mat& depth, float near_limit) {
  cv::Mat bgr(depth.size(), CV_8UC3);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      bgr.at<cv::Vec3b>(y, x) =
          depth.at<float>(y, x) < near_limit ? cv::Vec3b(120, 150, 210) : cv::Vec3b(90, 60, 40);
    }
  }
  return bgr;
}

cv::Mat toMm16(const cv::Mat& depth) {
  cv::Mat out;
  depth.convertTo(out, CV_16UC1);
  return out;
}

void putInt16(std::vector<std::uint8_t>& b, int v) {
  const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  b.push_back(static_cast<std::uint8_t>(u & 0xFF));
  b.push_back(static_cast<std::uint8_t>(u >> 8));
}

// An input of fuzz_observation_builder (its header is documented there).
std::vector<std::uint8_t> builderInput(std::uint8_t flags, int width, int height, int focal_byte,
                                       const cv::Mat& depth, const cv::Mat& color_or_mask) {
  std::vector<std::uint8_t> b = {flags, static_cast<std::uint8_t>(width - 1),
                                 static_cast<std::uint8_t>(height - 1),
                                 static_cast<std::uint8_t>(focal_byte)};
  for (int v : {0, 0, 500, 0, 60, 0}) putInt16(b, v);  // prior (0, 0, 500), wrist 60 mm below
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const float v = depth.at<float>(y, x);
      if ((flags & 8) != 0) {
        std::uint8_t raw[4];
        std::memcpy(raw, &v, 4);
        b.insert(b.end(), raw, raw + 4);
      } else {
        putInt16(b, static_cast<int>(v));
      }
    }
  }
  if (!color_or_mask.empty()) {
    for (int y = 0; y < color_or_mask.rows; ++y) {
      const auto* row = color_or_mask.ptr<std::uint8_t>(y);
      b.insert(b.end(), row, row + color_or_mask.cols * color_or_mask.channels());
    }
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (tests/fuzz/corpus)\n", argv[0]);
    return 2;
  }
  try {
    const fs::path root = argv[1];
    for (const char* name : {"hand_description_json", "pose_json", "skin_model_json", "nyu_depth",
                             "depth_png", "depth_tiff", "oni", "observation_builder"}) {
      fs::create_directories(root / name);
    }

    writeText(root / "hand_description_json/default_right.json",
              HandDescription::defaultRight().toJson() + "\n");
    HandDescription left = HandDescription::defaultLeft();
    left.scale = 0.9;
    left.fingers[2].lengths[0] = 48.5;
    writeText(root / "hand_description_json/left_scaled.json", left.toJson() + "\n");

    // Pose files: the 27 named parameters, and a track.jsonl record holding them as "pose".
    nlohmann::ordered_json pose;
    const HandPose::Vector p = HandPose::Vector::Zero();
    for (int i = 0; i < HandPose::kNumParameters; ++i) {
      pose[HandPose::parameterName(i)] = i == HandPose::kPositionZ     ? 500.0
                                         : i == HandPose::kQuaternionW ? 1.0
                                                                       : p[i] + 0.01 * i;
    }
    writeText(root / "pose_json/pose.json", pose.dump(1) + "\n");
    nlohmann::ordered_json record;
    record["frame"] = 12;
    record["timestamp_s"] = 0.4;
    record["state"] = "tracking";
    record["confidence"] = 0.84;
    record["pose"] = pose;
    writeText(root / "pose_json/track_record.jsonl", record.dump() + "\n");

    // A skin model with short numbers (a few KB): the default table rounded to 0, 0.5 or 1.
    std::vector<float> table = SkinDetector().table();
    for (float& v : table) v = std::round(v * 2.0F) / 2.0F;
    const std::string model = (root / "skin_model_json/rounded_default.json").string();
    SkinDetector(table).save(model);

    // Depth images 32 x 24.
    const cv::Mat depth = blobDepth(32, 24, 500.0F, 1200.0F);
    writeImage(root / "depth_png/blob_32x24.png", toMm16(depth), ".png");
    cv::Mat ramp(12, 16, CV_16UC1);
    for (int y = 0; y < ramp.rows; ++y) {
      for (int x = 0; x < ramp.cols; ++x) {
        ramp.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(x * 4000 + y * 17);
      }
    }
    writeImage(root / "depth_png/ramp_16x12.png", ramp, ".png");
    writeImage(root / "depth_tiff/blob_32x24.tiff", depth, ".tiff");
    cv::Mat small_float;
    ramp.convertTo(small_float, CV_32FC1, 0.125);
    writeImage(root / "depth_tiff/ramp_16x12.tiff", small_float, ".tiff",
               {cv::IMWRITE_TIFF_COMPRESSION, 1});
    cv::Mat packed(24, 32, CV_8UC3);
    const cv::Mat mm16 = toMm16(depth);
    for (int y = 0; y < packed.rows; ++y) {
      for (int x = 0; x < packed.cols; ++x) {
        const std::uint16_t v = mm16.at<std::uint16_t>(y, x);
        packed.at<cv::Vec3b>(y, x) =
            cv::Vec3b(static_cast<std::uint8_t>(v & 0xFF), static_cast<std::uint8_t>(v >> 8), 0);
      }
    }
    writeImage(root / "nyu_depth/depth_1_0000001.png", packed, ".png");

    // .oni: 8 x 6, two frames with colour; one depth-only frame.
    const cv::Mat oni_depth = toMm16(blobDepth(8, 6, 600.0F, 900.0F));
    const cv::Mat oni_color = skinColour(blobDepth(8, 6, 600.0F, 900.0F), 700.0F);
    test::writeOniRecording((root / "oni/colour_8x6.oni").string(), {oni_color, oni_color},
                            {oni_depth, oni_depth}, 1.0, 0.79, 30.0);
    test::writeOniRecording((root / "oni/depth_only_8x6.oni").string(), {}, {oni_depth}, 1.0, 0.79,
                            30.0);

    // ObservationBuilder: 48 x 36, fx 50 (byte 20): the blob at 500 mm is ~hand-sized.
    const cv::Mat frame = blobDepth(48, 36, 500.0F, 1500.0F);
    const cv::Mat colour = skinColour(frame, 1000.0F);
    cv::Mat mask(frame.size(), CV_8UC1);
    for (int y = 0; y < frame.rows; ++y) {
      for (int x = 0; x < frame.cols; ++x)
        mask.at<std::uint8_t>(y, x) = frame.at<float>(y, x) < 1000;
    }
    writeBytes(root / "observation_builder/skin_colour_16u.bin",
               builderInput(0 | 4, 48, 36, 20, frame, colour));
    writeBytes(root / "observation_builder/depth_float_prior.bin",
               builderInput(1 | 8 | 16 | 32, 48, 36, 20, frame, {}));
    writeBytes(root / "observation_builder/combined_colour_twice.bin",
               builderInput(2 | 4 | 64, 48, 36, 20, frame, colour));
    writeBytes(root / "observation_builder/mask_16u_prior.bin",
               builderInput(3 | 16, 48, 36, 20, frame, mask));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
