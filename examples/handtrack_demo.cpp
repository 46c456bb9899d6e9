// handtrack_demo: the README's first Quick start command. Tracks the built-in synthetic
// sequence (360 frames of everyday hand motion, rendered with ground truth) the way a camera's
// frames are tracked: each colour + depth frame goes through the ObservationBuilder (depth
// surfaces with skin evidence, told the tracker's prior), and the tracker starts by
// itself (single-frame initialisation on the first frame; --init truth starts it from the
// ground truth instead). --scene puts the hand in one of the realistic synthetic scenes
// (docs/scenes.md: a forearm, a face and torso, clutter, bad exposure, Kinect-like depth, or all
// of them) and --hand-scale renders a hand of another size than the model that tracks it (the
// user's own hand before calibration, docs/calibration.md); with --save-frames the frames are
// written as a camera would give them, for handtrack_track, handtrack_calibrate and
// handtrack_segment. Writes
//   out/track.jsonl        one JSON object per frame: state, confidence, pose (27 named
//                          parameters), 21 named keypoints (mm, camera frame), energy, delta to
//                          the ground truth
//   out/overlay_NNNN.png   every 60th frame: the fitted model over the colour frame, beside
//                          the depth (drawOverlay)
//   out/hand.json          the model's 21 keypoints and 37 primitives in its default pose
//   out/hand_parts.png     the default hand rendered by the CPU backend, one colour per part
// and prints the mean/median delta (the paper's error metric, mm) and frames per second.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include <handtrack/handtrack.hpp>

#include "scene_rows.hpp"

namespace {

using handtrack::HandModel;
using handtrack::HandPose;

nlohmann::json primitiveJson(const handtrack::PrimitiveInstance& p) {
  static const char* parts[] = {"palm", "thumb", "index", "middle", "ring", "pinky"};
  nlohmann::json j;
  j["index"] = p.index;
  j["part"] = parts[static_cast<int>(p.part)];
  j["type"] = p.type == handtrack::PrimitiveType::kCylinder ? "cylinder" : "ellipsoid";
  j["rotation_column_major"] = std::vector<float>(p.rotation, p.rotation + 9);
  j["translation_mm"] = std::vector<float>(p.translation, p.translation + 3);
  j["dims"] = std::vector<float>(p.dims, p.dims + 4);
  return j;
}

nlohmann::json poseJson(const HandPose& pose) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < HandPose::kNumParameters; ++i) j[HandPose::parameterName(i)] = pose[i];
  return j;
}

nlohmann::json keypointsJson(const std::vector<Eigen::Vector3f>& kp) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < HandModel::kNumKeypoints; ++i) {
    const auto& k = kp[static_cast<std::size_t>(i)];
    j.push_back({{"name", HandModel::keypointName(i)}, {"xyz_mm", {k.x(), k.y(), k.z()}}});
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Track libhandtrack's built-in synthetic sequence and write the results"};
  std::string output = "out";
  int frames = 360, particles = 64, generations = 25, threads = 0, overlay_every = 60;
  std::string init = "auto";
  std::string save_frames;
  std::string scene_key = "none";
  double hand_scale = 1.0;
  std::uint64_t seed = 1;
  app.add_option("-o,--output", output, "Folder for the outputs")->capture_default_str();
  app.add_option("--frames", frames, "Frames of the synthetic sequence")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--particles", particles, "PSO particles")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--generations", generations, "PSO generations")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--init", init,
                 "auto: estimate the first pose from the first frame alone; truth: start from "
                 "the ground truth")
      ->check(CLI::IsMember({"auto", "truth"}))
      ->capture_default_str();
  app.add_option("--save-frames", save_frames,
                 "Also write the sequence's colour + depth frames to this folder (image-pair "
                 "format) for handtrack_track and handtrack_segment");
  const std::vector<handtrack_examples::SceneRow> scene_rows = handtrack_examples::sceneRows();
  std::vector<std::string> scene_keys{"none"};
  for (const handtrack_examples::SceneRow& r : scene_rows) scene_keys.push_back(r.key);
  app.add_option("--scene", scene_key,
                 "none, or a realistic synthetic scene to put the hand in (docs/scenes.md)")
      ->check(CLI::IsMember(scene_keys))
      ->capture_default_str();
  app.add_option("--hand-scale", hand_scale,
                 "Size of the hand in the frames, times the default hand (the tracking model "
                 "stays the default: a user's hand before calibration)")
      ->check(CLI::Range(0.7, 1.3))
      ->capture_default_str();
  app.add_option("--seed", seed,
                 "Seed of the scene's sensor noise and of the tracker (every draw comes from it)")
      ->capture_default_str();
  app.add_option("--threads", threads, "Renderer threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--overlay-every", overlay_every,
                 "Write an overlay image every N frames (0 = none)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "handtrack_demo: " << e.what() << " (see --help)\n";
    return 2;  // a bad command line, as the other programs (docs/examples.md)
  }

  handtrack::synth::SceneOptions scene;  // "none": the hand alone
  for (const handtrack_examples::SceneRow& r : scene_rows)
    if (r.key == scene_key) scene = r.scene;

  try {
    std::filesystem::create_directories(output);
    const HandModel model;
    auto renderer = handtrack::createRenderer();
    const auto out = [&](const std::string& name) {
      return (std::filesystem::path(output) / name).string();
    };

    // The model itself.
    {
      const HandPose pose = model.defaultPose();
      nlohmann::json j;
      j["library_version"] = handtrack::versionString();
      j["handedness"] = "right";
      j["units"] = {
          {"length", "mm"}, {"angle", "rad"}, {"frame", "camera (x right, y down, z forward)"}};
      j["pose"] = poseJson(pose);
      j["keypoints"] = keypointsJson(model.keypoints(pose));
      nlohmann::json prims = nlohmann::json::array();
      for (const auto& p : model.primitives(pose)) prims.push_back(primitiveJson(p));
      j["primitives"] = prims;
      std::ofstream f(out("hand.json"));
      f << j.dump(2) << "\n";
      if (!f)
        throw handtrack::RuntimeError("cannot write " + out("hand.json") + ": " +
                                      std::strerror(errno));
      // The default hand alone, one colour per part, over a dark background.
      const handtrack::CameraIntrinsics cam = handtrack::CameraIntrinsics::kinectV1();
      handtrack::OverlayOptions parts;
      parts.alpha = 1.0;
      parts.skeleton = false;
      const cv::Mat dark(cam.height, cam.width, CV_8UC3, cv::Scalar(32, 26, 24));
      if (!cv::imwrite(out("hand_parts.png"),
                       handtrack::drawOverlay(*renderer, model, pose, cam, dark, {}, {}, parts))) {
        throw handtrack::RuntimeError("cannot write " + out("hand_parts.png"));
      }
    }

    // Tracking. The frames show the true hand (the default one, or --hand-scale times it);
    // the default model tracks it, and delta is measured across the two models.
    handtrack::HandDescription true_description = handtrack::HandDescription::defaultRight();
    true_description.scale *= hand_scale;
    const HandModel true_model(true_description);
    handtrack::synth::SequenceOptions so;
    so.frames = frames;
    so.seed = seed;
    so.scene = scene;
    handtrack::synth::SyntheticSequence sequence(true_model, *renderer, so);
    handtrack::TrackerOptions to;
    to.seed = seed;
    to.particles = particles;
    to.generations = generations;
    to.renderer.threads = threads;
    handtrack::Tracker tracker(model, to);
    if (init == "truth") tracker.reset(sequence.groundTruth(0));
    handtrack::ObservationBuilder builder;
    std::unique_ptr<handtrack::io::FrameWriter> recorder;
    if (!save_frames.empty()) {
      recorder = handtrack::io::openFrameWriter(save_frames, handtrack::io::FrameFormat::kPairs,
                                                so.camera);
    }
    handtrack::Observation observation;
    double init_seconds = 0.0;
    handtrack::io::ResultWriter jsonl(out("track.jsonl"), handtrack::io::ResultFormat::kJsonLines);
    const bool progress = isatty(STDERR_FILENO) != 0;
    std::vector<double> errors;
    std::vector<handtrack::TrackerState> states;
    double track_seconds = 0.0;
    handtrack::synth::SyntheticFrame frame;
    for (int i = 0; i < sequence.size(); ++i) {
      sequence.frame(i, frame);
      // The frame as a camera gives it: colour and depth images, segmented by the builder.
      const handtrack::CameraIntrinsics& cam = frame.observation.camera;
      const cv::Mat color(cam.height, cam.width, CV_8UC3, frame.color_bgr.data());
      // The depth the scene's sensor gave (without a scene: the hand's own depth).
      const cv::Mat depth(cam.height, cam.width, CV_32FC1, frame.scene_depth.data());
      handtrack::BuildReport report;
      // The tracker's prior: its hand and wrist plane while tracking, none when it initialises.
      builder.build(color, depth, cam, observation, tracker.handPrior(), &report);
      if (recorder) {
        handtrack::io::RgbdFrame rgbd;
        rgbd.index = i;
        rgbd.timestamp_s = frame.timestamp_s;
        rgbd.color = color;
        rgbd.depth = depth;
        rgbd.camera = cam;
        recorder->write(rgbd);
      }
      const handtrack::TrackResult r = tracker.track(observation);
      if (r.state == handtrack::TrackerState::kInitialising) {
        init_seconds += r.seconds;
      } else {
        track_seconds += r.seconds;
      }
      const double delta =
          handtrack::eval::phalanxEndpointError(model, r.pose, true_model, frame.truth);
      errors.push_back(delta);
      states.push_back(r.state);
      jsonl.write(r, frame.timestamp_s,
                  {{"delta_mm", delta}, {"evaluations", static_cast<double>(r.evaluations)}});
      if (overlay_every > 0 && i % overlay_every == 0) {
        char name[32];
        std::snprintf(name, sizeof name, "overlay_%04d.png", i);
        char caption[96];
        std::snprintf(caption, sizeof caption, "frame %d  %s  confidence %.2f  delta %.1f mm", i,
                      handtrack::toString(r.state), r.confidence, delta);
        if (!cv::imwrite(out(name), handtrack::drawOverlay(*renderer, model, r.pose, cam, color,
                                                           depth, caption))) {
          throw handtrack::RuntimeError("cannot write " + out(name));
        }
      }
      if (progress) {
        std::fprintf(
            stderr,
            "\rframe %d/%d  %.0f frames/s  %s  confidence %.2f  energy %.3f  delta %.1f mm   ",
            i + 1, sequence.size(), (i + 1) / std::max(track_seconds + init_seconds, 1e-9),
            handtrack::toString(r.state), r.confidence, r.energy, delta);
      }
    }
    if (recorder) recorder->close();
    jsonl.close();
    if (progress) std::fprintf(stderr, "\n");
    const auto e = handtrack::eval::summarize(errors);
    std::printf("tracked %d frames of the synthetic sequence (%dx%d, CPU renderer: %s)\n",
                sequence.size(), particles, generations, tracker.renderer().info().c_str());
    if (scene.any() || hand_scale != 1.0) {
      std::printf("scene %s, hand %.3g x the default (tracked with the default model)\n",
                  scene_key.c_str(), hand_scale);
    }
    std::printf("delta (mean phalanx end point error): mean %.2f mm, median %.2f mm, max %.2f mm\n",
                e.mean, e.median, e.max);
    const long tracked = std::count_if(states.begin(), states.end(), [](handtrack::TrackerState t) {
      return t != handtrack::TrackerState::kInitialising;
    });
    std::printf("speed: %.1f frames/s (tracking only; %.3f s for %ld initialisation(s))\n",
                static_cast<double>(tracked) / std::max(track_seconds, 1e-9), init_seconds,
                static_cast<long>(states.size()) - tracked);
    std::printf("wrote %s, %s, %s and overlay images\n", out("track.jsonl").c_str(),
                out("hand.json").c_str(), out("hand_parts.png").c_str());
  } catch (const std::exception& e) {
    std::cerr << "handtrack_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
