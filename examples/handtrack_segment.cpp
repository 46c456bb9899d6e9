// handtrack_segment: shows what the ObservationBuilder makes of a recording, frame by frame:
// what a user runs when tracking misbehaves on their camera.
//
//   handtrack_segment --input DIR [--format auto|tum|pairs|nyu|oni] --output out/segment
//                     [--segmentation skin|depth|combined] [--intrinsics FILE]
//
// Writes per frame N: skin_N.png (the skin detector's mask, 255 = skin; all 0 when the method
// marks no skin, e.g. depth), blob_N.png (the kept region dilated), depth_N.png (the kept depth,
// 16-bit mm), stages_N.png (colour, or a grey-scale view of the depth for a depth-only
// recording, with the skin in green, the kept region in red, the ROI box in yellow) and one line
// of segment.jsonl:
// {"frame", "timestamp_s", "hand_found", "roi": {x, y, width, height}, "skin_pixels",
// "blob_pixels", "blobs", "depth_pixels", "reference_depth_mm", "centroid_mm"}.
//
// There is no tracker here: each frame's prior (HandPrior) is the previous frame's kept
// centroid, a position without a wrist plane. --segmentation skin on a depth-only recording is
// an error (one line, exit code 1).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <handtrack/handtrack.hpp>

namespace ht = handtrack;

namespace {

// A depth-only frame's picture: nearest reading white, farthest dark grey, no reading black.
cv::Mat greyDepth(const cv::Mat& depth_mm) {
  double lo = 0.0, hi = 0.0;
  const cv::Mat valid = depth_mm > 0.0;
  cv::minMaxLoc(depth_mm, &lo, &hi, nullptr, nullptr, valid);
  cv::Mat grey;
  const double range = std::max(hi - lo, 1.0);
  depth_mm.convertTo(grey, CV_8UC1, -(255.0 - 48.0) / range, 255.0 + (255.0 - 48.0) * lo / range);
  grey.setTo(cv::Scalar(0), ~valid);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Segment an RGB-D recording as the tracker would: skin mask, kept blob, kept "
      "depth and ROI per frame"};
  std::string input, format = "auto", intrinsics, output = "out/segment", skin_model;
  std::string segmentation = "combined";
  long long max_frames = 0;
  double window = 250.0;
  int radius = 5;
  app.add_option("-i,--input", input, "Recording: a folder, or an .oni file")->required();
  app.add_option("-f,--format", format, "auto (detect), tum, pairs, nyu or oni")
      ->capture_default_str();
  app.add_option("--intrinsics", intrinsics, "Camera intrinsics JSON overriding the recording's");
  app.add_option("-o,--output", output, "Folder for the images and segment.jsonl")
      ->capture_default_str();
  app.add_option("--skin-model", skin_model, "A skin model JSON (SkinDetector::save)");
  app.add_option("--segmentation", segmentation,
                 "How the hand is found: skin (colour), depth, or combined (both; depth alone "
                 "without colour)")
      ->capture_default_str();
  app.add_option("--depth-window", window, "Kept depth: ± this around the hand, mm")
      ->capture_default_str();
  app.add_option("--dilation", radius, "Dilation radius of the blob, pixels")
      ->capture_default_str();
  app.add_option("--frames", max_frames, "Stop after this many frames (0 = all)")
      ->capture_default_str();
  ht::SegmentationMethod method = ht::SegmentationMethod::kCombined;
  try {
    app.parse(argc, argv);
    try {
      method = ht::parseSegmentationMethod(segmentation);
    } catch (const ht::InvalidArgument& e) {
      throw CLI::ValidationError("--segmentation", e.what());
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "handtrack_segment: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    namespace fs = std::filesystem;
    ht::io::FrameSourceOptions so;
    so.intrinsics_path = intrinsics;
    const ht::io::FrameFormat fmt =
        format == "auto" ? ht::io::detectFrameFormat(input) : ht::io::parseFrameFormat(format);
    auto source = ht::io::openFrameSource(input, fmt, so);
    ht::ObservationBuilderOptions bo;
    bo.method = method;
    bo.depth_window_mm = window;
    bo.dilation_radius_px = radius;
    ht::ObservationBuilder builder(
        bo, skin_model.empty() ? ht::SkinDetector() : ht::SkinDetector::load(skin_model));
    fs::create_directories(output);
    const std::string jsonl_path = (fs::path(output) / "segment.jsonl").string();
    std::ofstream jsonl(jsonl_path);
    if (!jsonl) throw ht::RuntimeError("cannot write " + jsonl_path);

    ht::io::RgbdFrame frame;
    ht::Observation obs;
    std::optional<ht::HandPrior> previous;
    long long n = 0;
    while ((max_frames == 0 || n < max_frames) && source->next(frame)) {
      if (frame.color.empty() && method == ht::SegmentationMethod::kSkin) {
        throw ht::InvalidArgument(source->description() + ", frame " + std::to_string(frame.index) +
                                  ": has no colour (a depth-only recording), which "
                                  "--segmentation skin needs; use depth or combined");
      }
      if (n == 0) {  // after the first frame's checks, so that an error stays one line
        std::cerr << "handtrack_segment: " << source->description() << "\n";
      }
      ht::BuildReport report;
      builder.build(frame.color, frame.depth, frame.camera, obs, previous, &report);
      previous = report.hand_found ? std::optional<ht::HandPrior>(ht::HandPrior(report.centroid_mm))
                                   : std::nullopt;
      const int w = frame.camera.width, h = frame.camera.height;
      const cv::Mat kept(h, w, CV_32FC1, obs.depth.data());
      const cv::Mat skin_kept(h, w, CV_8UC1, obs.skin.data());
      // The builder's stage images, all 0 where a method leaves one empty (no skin detection).
      const auto stage = [&](const cv::Mat& image) {
        return image.empty() ? cv::Mat(h, w, CV_8UC1, cv::Scalar(0)) : image;
      };
      const cv::Mat skin = stage(builder.lastSkinMask());
      const cv::Mat dilated = stage(builder.lastDilatedBlob());
      cv::Mat depth16, stages = frame.color.empty() ? greyDepth(frame.depth) : frame.color.clone();
      kept.convertTo(depth16, CV_16UC1);
      stages.setTo(cv::Scalar(0, 200, 0), skin);
      stages.setTo(cv::Scalar(0, 0, 230), skin_kept);
      if (report.hand_found) {
        cv::rectangle(stages, cv::Rect(obs.roi.x, obs.roi.y, obs.roi.width, obs.roi.height),
                      cv::Scalar(0, 230, 230), 2);
      }
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "_%06lld.png", n);
      const auto save = [&](const char* stem, const cv::Mat& image) {
        const std::string path = (fs::path(output) / (std::string(stem) + suffix)).string();
        if (!cv::imwrite(path, image)) throw ht::RuntimeError("cannot write " + path);
      };
      save("skin", skin * 255);
      save("blob", dilated * 255);
      save("depth", depth16);
      save("stages", stages);
      nlohmann::ordered_json j;
      j["frame"] = n;
      j["timestamp_s"] = frame.timestamp_s;
      j["hand_found"] = report.hand_found;
      j["roi"] = {
          {"x", obs.roi.x}, {"y", obs.roi.y}, {"width", obs.roi.width}, {"height", obs.roi.height}};
      j["skin_pixels"] = report.skin_pixels;
      j["blob_pixels"] = report.blob_pixels;
      j["blobs"] = report.blobs;
      j["depth_pixels"] = report.depth_pixels;
      j["reference_depth_mm"] = report.reference_depth_mm;
      j["centroid_mm"] = {report.centroid_mm.x(), report.centroid_mm.y(), report.centroid_mm.z()};
      const std::string line = j.dump() + "\n";  // one write of a whole line, flushed
      jsonl.write(line.data(), static_cast<std::streamsize>(line.size()));
      jsonl.flush();
      if (!jsonl) throw ht::RuntimeError("writing " + jsonl_path + " failed");
      ++n;
    }
    jsonl.close();
    if (!jsonl) throw ht::RuntimeError("closing " + jsonl_path + " failed");
    std::printf("segmented %lld frames; wrote %s and the images beside it\n", n,
                jsonl_path.c_str());
  } catch (const std::exception& e) {
    std::cerr << "handtrack_segment: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
