// handtrack_demo: the README's first Quick start command. Tracks the built-in synthetic
// sequence (360 frames of everyday hand motion, rendered with ground truth) the way a camera's
// frames are tracked: each colour + depth frame goes through the ObservationBuilder (skin
// detection, largest blob, depth window around the previous hand), and the tracker starts by
// itself (single-frame initialisation on the first frame; --init truth starts it from the
// ground truth instead). Writes
//   out/track.jsonl        one JSON object per frame: state, confidence, pose (27 named
//                          parameters), 21 named keypoints (mm, camera frame), energy, delta to
//                          the ground truth
//   out/overlay_NNNN.ppm   a few colour frames with the fitted model drawn over them
//   out/hand.json          the model's 21 keypoints and 37 primitives in its default pose
//   out/hand_parts.ppm     the default hand rendered by the CPU backend, one colour per part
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

#include <handtrack/handtrack.hpp>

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

bool writePpm(const std::string& path, int w, int h, const std::vector<unsigned char>& rgb) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return false;
  out << "P6\n" << w << " " << h << "\n255\n";
  out.write(reinterpret_cast<const char*>(rgb.data()), static_cast<std::streamsize>(rgb.size()));
  return static_cast<bool>(out);
}

// The default hand, every part in its own colour, shaded by depth.
bool writePartsImage(handtrack::Renderer& renderer, const HandModel& model, const HandPose& pose,
                     const std::string& path) {
  const auto cam = handtrack::CameraIntrinsics::kinectV1();
  const auto prims = model.primitives(pose);
  const std::size_t n = static_cast<std::size_t>(cam.width * cam.height);
  std::vector<float> nearest(n, 0.0F), depth(n);
  std::vector<int> part(n, -1);
  for (int p = 0; p < 6; ++p) {
    std::vector<handtrack::PrimitiveInstance> mine;
    for (const auto& q : prims) {
      if (static_cast<int>(q.part) == p) mine.push_back(q);
    }
    renderer.renderDepth(cam, mine.data(), mine.size(), depth.data());
    for (std::size_t i = 0; i < n; ++i) {
      if (depth[i] > 0.0F && (nearest[i] == 0.0F || depth[i] < nearest[i])) {
        nearest[i] = depth[i];
        part[i] = p;
      }
    }
  }
  float zmin = 1e9F, zmax = 0.0F;
  for (float z : nearest) {
    if (z > 0.0F) {
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
    }
  }
  static const unsigned char colours[6][3] = {{230, 190, 80}, {220, 80, 60},   {80, 170, 230},
                                              {90, 200, 110}, {200, 110, 210}, {240, 150, 60}};
  std::vector<unsigned char> rgb(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char c[3] = {24, 26, 32};
    if (part[i] >= 0) {
      const float shade = 1.0F - 0.6F * (nearest[i] - zmin) / std::max(zmax - zmin, 1.0F);
      for (int k = 0; k < 3; ++k)
        c[k] = static_cast<unsigned char>(static_cast<float>(colours[part[i]][k]) * shade);
    }
    std::memcpy(&rgb[3 * i], c, 3);
  }
  return writePpm(path, cam.width, cam.height, rgb);
}

// The colour frame with the fitted model's silhouette tinted and its skeleton drawn.
bool writeOverlay(handtrack::Renderer& renderer, const HandModel& model, const HandPose& pose,
                  const handtrack::synth::SyntheticFrame& frame, const std::string& path) {
  const auto& cam = frame.observation.camera;
  const std::size_t n = static_cast<std::size_t>(cam.width * cam.height);
  std::vector<float> depth(n);
  const auto prims = model.primitives(pose);
  renderer.renderDepth(cam, prims.data(), prims.size(), depth.data());
  std::vector<unsigned char> rgb(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    // BGR → RGB, model silhouette tinted green.
    int r = frame.color_bgr[3 * i + 2], g = frame.color_bgr[3 * i + 1], b = frame.color_bgr[3 * i];
    if (depth[i] > 0.0F) {
      r = r / 2;
      g = (g + 255) / 2;
      b = b / 2;
    }
    rgb[3 * i] = static_cast<unsigned char>(r);
    rgb[3 * i + 1] = static_cast<unsigned char>(g);
    rgb[3 * i + 2] = static_cast<unsigned char>(b);
  }
  const auto kp = model.keypoints(pose);
  auto plot = [&](double x, double y, unsigned char r, unsigned char g, unsigned char b) {
    const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
    if (xi < 0 || yi < 0 || xi >= cam.width || yi >= cam.height) return;
    const std::size_t i = 3 * static_cast<std::size_t>(yi * cam.width + xi);
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  };
  for (const auto& e : HandModel::skeletonEdges()) {
    const Eigen::Vector2d a = cam.project(kp[static_cast<std::size_t>(e[0])].cast<double>());
    const Eigen::Vector2d b = cam.project(kp[static_cast<std::size_t>(e[1])].cast<double>());
    const int steps = static_cast<int>((b - a).norm()) + 1;
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
      plot(p.x(), p.y(), 255, 255, 255);
    }
  }
  for (const auto& k : kp) {
    const Eigen::Vector2d p = cam.project(k.cast<double>());
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) plot(p.x() + dx, p.y() + dy, 220, 30, 30);
    }
  }
  return writePpm(path, cam.width, cam.height, rgb);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Track libhandtrack's built-in synthetic sequence and write the results"};
  std::string output = "out";
  int frames = 360, particles = 64, generations = 25, threads = 0, overlay_every = 60;
  std::string init = "auto";
  std::string save_frames;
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
  app.add_option("--threads", threads, "Renderer threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--overlay-every", overlay_every,
                 "Write an overlay image every N frames (0 = none)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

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
      if (!writePartsImage(*renderer, model, pose, out("hand_parts.ppm"))) {
        throw handtrack::RuntimeError("cannot write " + out("hand_parts.ppm"));
      }
    }

    // Tracking.
    handtrack::synth::SequenceOptions so;
    so.frames = frames;
    handtrack::synth::SyntheticSequence sequence(model, *renderer, so);
    handtrack::TrackerOptions to;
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
    std::optional<Eigen::Vector3d> previous_hand;
    double init_seconds = 0.0;
    std::ofstream jsonl(out("track.jsonl"));
    if (!jsonl)
      throw handtrack::RuntimeError("cannot write " + out("track.jsonl") + ": " +
                                    std::strerror(errno));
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
      const cv::Mat depth(cam.height, cam.width, CV_32FC1, frame.observation.depth.data());
      handtrack::BuildReport report;
      builder.build(color, depth, cam, observation, previous_hand, &report);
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
      previous_hand = r.state == handtrack::TrackerState::kNoHand
                          ? std::nullopt
                          : std::optional<Eigen::Vector3d>(r.pose.position());
      const double delta = handtrack::eval::phalanxEndpointError(model, r.pose, frame.truth);
      errors.push_back(delta);
      states.push_back(r.state);
      nlohmann::json j;
      j["frame"] = i;
      j["timestamp_s"] = frame.timestamp_s;
      j["state"] = handtrack::toString(r.state);
      j["confidence"] = r.confidence;
      j["energy"] = r.energy;
      j["evaluations"] = r.evaluations;
      j["delta_mm"] = delta;
      j["pose"] = poseJson(r.pose);
      j["keypoints"] = keypointsJson(r.keypoints);
      j["units"] = {{"length", "mm"}, {"angle", "rad"}};
      jsonl << j.dump() << "\n";
      if (overlay_every > 0 && i % overlay_every == 0) {
        char name[32];
        std::snprintf(name, sizeof name, "overlay_%04d.ppm", i);
        if (!writeOverlay(*renderer, model, r.pose, frame, out(name))) {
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
    if (!jsonl) throw handtrack::RuntimeError("writing " + out("track.jsonl") + " failed");
    if (progress) std::fprintf(stderr, "\n");
    const auto e = handtrack::eval::summarize(errors);
    std::printf("tracked %d frames of the synthetic sequence (%dx%d, CPU renderer: %s)\n",
                sequence.size(), particles, generations, tracker.renderer().info().c_str());
    std::printf("delta (mean phalanx end point error): mean %.2f mm, median %.2f mm, max %.2f mm\n",
                e.mean, e.median, e.max);
    const long tracked = std::count_if(states.begin(), states.end(), [](handtrack::TrackerState t) {
      return t != handtrack::TrackerState::kInitialising;
    });
    std::printf("speed: %.1f frames/s (tracking only; %.3f s for %ld initialisation(s))\n",
                static_cast<double>(tracked) / std::max(track_seconds, 1e-9), init_seconds,
                static_cast<long>(states.size()) - tracked);
    std::printf("wrote %s, %s, %s and overlay images\n", out("track.jsonl").c_str(),
                out("hand.json").c_str(), out("hand_parts.ppm").c_str());
  } catch (const std::exception& e) {
    std::cerr << "handtrack_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
