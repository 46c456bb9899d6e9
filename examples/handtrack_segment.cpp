// handtrack_segment: shows what the ObservationBuilder makes of a recording, frame by frame:
// what a user runs when tracking misbehaves on their camera.
//
//   handtrack_segment --input DIR [--format auto|tum|pairs|nyu|oni] --output out/segment
//
// Writes per frame N: skin_N.png (the skin detector's mask, 255 = skin), blob_N.png (the kept
// blob dilated), depth_N.png (the kept depth, 16-bit mm), stages_N.png (colour with the skin
// in green, the kept region in red, the ROI box in yellow) and one line of segment.jsonl:
// {"frame", "timestamp_s", "hand_found", "roi": {x, y, width, height}, "skin_pixels",
// "blob_pixels", "blobs", "depth_pixels", "reference_depth_mm", "centroid_mm"}.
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

int main(int argc, char** argv) {
  CLI::App app{
      "Segment an RGB-D recording as the tracker would: skin mask, kept blob, kept "
      "depth and ROI per frame"};
  std::string input, format = "auto", intrinsics, output = "out/segment", skin_model;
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
  app.add_option("--depth-window", window, "Kept depth: ± this around the hand, mm")
      ->capture_default_str();
  app.add_option("--dilation", radius, "Dilation radius of the blob, pixels")
      ->capture_default_str();
  app.add_option("--frames", max_frames, "Stop after this many frames (0 = all)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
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
    bo.depth_window_mm = window;
    bo.dilation_radius_px = radius;
    ht::ObservationBuilder builder(
        bo, skin_model.empty() ? ht::SkinDetector() : ht::SkinDetector::load(skin_model));
    fs::create_directories(output);
    const std::string jsonl_path = (fs::path(output) / "segment.jsonl").string();
    std::ofstream jsonl(jsonl_path);
    if (!jsonl) throw ht::RuntimeError("cannot write " + jsonl_path);
    std::cerr << "handtrack_segment: " << source->description() << "\n";

    ht::io::RgbdFrame frame;
    ht::Observation obs;
    std::optional<Eigen::Vector3d> previous;
    long long n = 0;
    while ((max_frames == 0 || n < max_frames) && source->next(frame)) {
      ht::BuildReport report;
      builder.build(frame.color, frame.depth, frame.camera, obs, previous, &report);
      previous =
          report.hand_found ? std::optional<Eigen::Vector3d>(report.centroid_mm) : std::nullopt;
      const int w = frame.camera.width, h = frame.camera.height;
      const cv::Mat kept(h, w, CV_32FC1, obs.depth.data());
      const cv::Mat skin_kept(h, w, CV_8UC1, obs.skin.data());
      cv::Mat depth16, stages = frame.color.clone();
      kept.convertTo(depth16, CV_16UC1);
      stages.setTo(cv::Scalar(0, 200, 0), builder.lastSkinMask());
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
      save("skin", builder.lastSkinMask() * 255);
      save("blob", builder.lastDilatedBlob() * 255);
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
      jsonl << j.dump() << "\n" << std::flush;
      if (!jsonl) throw ht::RuntimeError("writing " + jsonl_path + " failed");
      ++n;
    }
    std::printf("segmented %lld frames; wrote %s and the images beside it\n", n,
                jsonl_path.c_str());
  } catch (const std::exception& e) {
    std::cerr << "handtrack_segment: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
