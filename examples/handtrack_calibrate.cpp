// handtrack_calibrate: fits the hand model's shape to the hand in a recording and writes it as a
// HandDescription JSON that handtrack_track --hand-model (and HandDescription::load) reads.
//
//   handtrack_calibrate --input RECORDING --output hand.json [--frames 30] [--hand right|left]
//                       [--format auto|tum|pairs|nyu|oni] [--hand-model BASE.json] ...
//
// The first --frames frames go frame source → ObservationBuilder → Tracker with the base model
// (the default hand, or --hand-model), as handtrack_track would track them; then
// ShapeCalibrator (docs/calibration.md) fits the shape on those frames, starting from the
// tracked poses. Show the hand open to the camera and flex the fingers during those frames.
// Prints the calibration's report; --report FILE also writes it as JSON. While the fit runs, a
// progress line goes to stderr when it is a terminal. Errors: one line on
// stderr and exit code 1 (bad input data, e.g. no hand in any frame or too few frames) or 2
// (bad command line).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <handtrack/handtrack.hpp>

#include "calibration_hint.hpp"
#include "calibration_progress.hpp"

namespace ht = handtrack;

int main(int argc, char** argv) {
  CLI::App app{
      "Calibrate the hand model's shape (scale, palm, finger lengths) to the hand in an RGB-D "
      "recording; writes a HandDescription JSON for handtrack_track --hand-model"};
  std::string input, format = "auto", intrinsics, output, hand = "right", hand_model, skin_model,
                     report;
  int frames = 30, threads = 0;
  long long seed = 1;
  double depth_scale = 5000.0;
  bool thickness = false;
  app.add_option("-i,--input", input, "Recording: a folder, or an .oni file")->required();
  app.add_option("-o,--output", output, "The HandDescription JSON to write")->required();
  app.add_option("-f,--format", format, "auto (detect), tum, pairs, nyu or oni")
      ->capture_default_str();
  app.add_option("--intrinsics", intrinsics, "Camera intrinsics JSON overriding the recording's");
  app.add_option("--tum-depth-scale", depth_scale, "TUM depth PNG units per metre")
      ->capture_default_str();
  app.add_option("-n,--frames", frames, "Calibrate on the first N frames of the recording")
      ->capture_default_str();
  app.add_option("--hand", hand, "Which hand: right or left")
      ->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  app.add_option("--hand-model", hand_model,
                 "A HandDescription JSON to start from (default: the default hand)");
  app.add_option("--skin-model", skin_model, "A skin model JSON (SkinDetector::save)");
  app.add_flag("--thickness", thickness, "Also fit the fingers' and palm's thickness");
  app.add_option("--threads", threads, "Renderer threads (0 = all cores)")->capture_default_str();
  app.add_option("--seed", seed, "Seed of the calibration and the tracking")->capture_default_str();
  app.add_option("--report", report, "Also write the calibration's report as JSON here");
  try {
    app.parse(argc, argv);
    if (frames < 1 || threads < 0 || seed < 0) {
      throw CLI::ValidationError("--frames must be >= 1, --threads and --seed >= 0");
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "handtrack_calibrate: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    ht::io::FrameSourceOptions so;
    so.intrinsics_path = intrinsics;
    so.tum.depth_per_metre = depth_scale;
    const ht::io::FrameFormat fmt =
        format == "auto" ? ht::io::detectFrameFormat(input) : ht::io::parseFrameFormat(format);
    std::unique_ptr<ht::io::FrameSource> source = ht::io::openFrameSource(input, fmt, so);
    const ht::HandDescription base = !hand_model.empty() ? ht::HandDescription::load(hand_model)
                                     : hand == "left"    ? ht::HandDescription::defaultLeft()
                                                         : ht::HandDescription::defaultRight();
    const ht::HandModel model(base);
    ht::ObservationBuilderOptions bo;
    bo.hand_length_mm = ht::handLengthMm(model);  // the base hand's own length
    ht::ObservationBuilder builder(
        bo, skin_model.empty() ? ht::SkinDetector() : ht::SkinDetector::load(skin_model));
    ht::TrackerOptions to;
    to.renderer.threads = threads;
    to.seed = static_cast<std::uint64_t>(seed);
    ht::Tracker tracker(model, to);

    // The frames, segmented and tracked as handtrack_track does, but with the previous frame's
    // hand position alone as the prior (not Tracker::handPrior()'s wrist plane).
    std::vector<ht::Observation> observations;
    std::vector<ht::HandPose> poses;
    std::vector<double> confidences;
    ht::io::RgbdFrame frame;
    std::optional<Eigen::Vector3d> previous_hand;
    std::vector<int> reinitialised;  // the frames whose own initialisation fitted better
    while (static_cast<int>(observations.size()) < frames && source->next(frame)) {
      ht::Observation obs;
      builder.build(frame.color, frame.depth, frame.camera, obs, previous_hand);
      // A frame the tracker followed from the last one but fits poorly (below its own
      // lost_confidence) is tracked again from its own initialisation, segmented without a prior
      // as the first frame was, and the better fit kept (ht::trackCalibrationFrame, as the
      // library's calibration does): the calibration fits the shape to these poses, and a
      // recording's frames may lie far apart (every 20th of the SR305 recording of
      // docs/calibration.md) or the hand may move faster than the tracker follows.
      ht::Observation fresh;
      ht::FrameTrack t = ht::trackCalibrationFrame(tracker, obs, [&]() -> const ht::Observation& {
        builder.build(frame.color, frame.depth, frame.camera, fresh, std::nullopt);
        return fresh;
      });
      if (t.reinitialised) {
        obs = std::move(fresh);
        reinitialised.push_back(static_cast<int>(observations.size()));
      }
      const ht::TrackResult& r = t.result;
      previous_hand = r.state == ht::TrackerState::kNoHand
                          ? std::nullopt
                          : std::optional<Eigen::Vector3d>(r.pose.position());
      observations.push_back(std::move(obs));
      poses.push_back(r.pose);
      confidences.push_back(r.state == ht::TrackerState::kNoHand ? -1.0 : r.confidence);
    }
    if (observations.empty()) {
      throw ht::RuntimeError("'" + input + "' holds no frames");
    }
    if (!reinitialised.empty()) {
      std::cerr << "handtrack_calibrate: " << reinitialised.size() << " of the "
                << observations.size()
                << " frames fitted better from their own initialisation than followed from the "
                   "frame before (a fit below "
                << to.lost_confidence << "); those poses start the calibration\n";
    }
    if (static_cast<int>(observations.size()) < frames) {
      std::cerr << "handtrack_calibrate: the recording ends after " << observations.size()
                << " of the " << frames << " frames asked for; calibrating on those\n";
    }

    ht::ShapeCalibratorOptions co;
    co.base = base;
    co.fit_thickness = thickness;
    co.renderer.threads = threads;
    co.seed = static_cast<std::uint64_t>(seed);
    ht::ShapeCalibrator calibrator(co);
    const bool progress = isatty(STDERR_FILENO) != 0;  // a progress line for a terminal
    if (progress) {
      calibrator.setProgress([](const ht::CalibrationProgress& p) {
        ht::examples::drawCalibrationProgress("handtrack_calibrate", p.fraction,
                                              ht::examples::progressDetail(p));
      });
    }
    ht::CalibrationResult result;
    {
      // The line ends with the fit, or before its error.
      const ht::examples::ProgressLineEnd end_line{progress};
      result = calibrator.calibrate(observations, poses, confidences);
    }
    if (const auto parent = std::filesystem::path(output).parent_path(); !parent.empty()) {
      std::filesystem::create_directories(parent);
    }
    result.description.save(output);
    std::cout << result.briefReport() << "\n";
    if (!report.empty()) {
      nlohmann::ordered_json j;
      j["input"] = input;
      j["output"] = output;
      j["frames"] = observations.size();
      j["usable_frames"] = result.usable_frames;
      j["tracking_confidence"] = confidences;  // per frame; -1: no hand
      j["reinitialised_frames"] = reinitialised;
      std::vector<int> chosen;
      for (const auto& f : result.frames) chosen.push_back(f.index);
      j["chosen_frames"] = chosen;
      j["scale"] = result.shape.scale;
      j["palm_width"] = result.shape.palm_width;
      j["palm_length"] = result.shape.palm_length;
      j["finger_length"] = result.shape.finger_length;
      j["thickness"] = result.shape.thickness;
      j["finger_length_mm"] = result.measures.finger_length_mm;
      j["palm_width_mm"] = result.measures.palm_width_mm;
      j["palm_length_mm"] = result.measures.palm_length_mm;
      j["initial_confidence"] = result.initial_confidence;
      j["final_confidence"] = result.final_confidence;
      j["at_bound"] = result.at_bound;
      j["evaluations"] = result.evaluations;
      j["seconds"] = result.seconds;
      std::ofstream out(report);
      out << j.dump(2) << "\n";
      if (!out) throw ht::RuntimeError("cannot write the report '" + report + "'");
    }
    std::printf("wrote %s (calibrated on %zu frames in %.2f s)\n", output.c_str(),
                observations.size(), result.seconds);
    std::fputs(ht::examples::thicknessHint(result, thickness, "--thickness").c_str(), stdout);
  } catch (const std::exception& e) {
    std::cerr << "handtrack_calibrate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
