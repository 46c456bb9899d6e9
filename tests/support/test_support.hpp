// Shared helpers of the test suite: a standard camera, seeded poses, and observation tiles
// rendered exactly from a ground-truth pose.
#pragma once

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include <handtrack/camera.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>

namespace handtrack::test {

/// The default right hand with its description's `scale` set (every length and radius × scale).
inline HandModel scaledDefaultHand(double scale) {
  HandDescription description = HandDescription::defaultRight();
  description.scale = scale;
  return HandModel(description);
}

/// A Kinect-v1-like VGA camera.
/// The CPU backend with all cores (tests that need a renderer but test something else).
inline std::unique_ptr<Renderer> cpuRenderer() {
  RendererOptions o;
  o.backend = RendererBackend::kCpu;
  return createRenderer(o);
}

inline CameraIntrinsics vgaCamera() { return CameraIntrinsics::kinectV1(); }

/// A pose in front of the camera with random articulation and orientation (seeded).
inline HandPose randomPose(const HandModel& model, std::mt19937& rng, double z = 500.0) {
  HandPose p = model.defaultPose();
  for (int i = HandPose::kFirstFingerAngle; i < HandPose::kNumParameters; ++i) {
    p[i] = std::uniform_real_distribution<double>(model.bounds().lower[i],
                                                  model.bounds().upper[i])(rng);
  }
  std::normal_distribution<double> g(0.0, 1.0);
  p.setOrientation(Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized());
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  p.setPosition(Eigen::Vector3d(u(rng), u(rng), z + u(rng)));
  return p;
}

/// The pose with Gaussian noise added (position mm, quaternion components, angles rad).
inline HandPose perturb(const HandModel& model, const HandPose& pose, std::mt19937& rng,
                        double sigma_mm, double sigma_q, double sigma_angle) {
  HandPose p = pose;
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 3; ++i) p[i] += sigma_mm * g(rng);
  for (int i = 3; i < 7; ++i) p[i] += sigma_q * g(rng);
  for (int i = 7; i < HandPose::kNumParameters; ++i) p[i] += sigma_angle * g(rng);
  return model.clamp(p);
}

/// The square ROI (with margin) around the projection of the pose's keypoints.
inline RegionOfInterest roiAround(const HandModel& model, const HandPose& pose,
                                  const CameraIntrinsics& cam, double margin_px = 20.0) {
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  for (const auto& k : model.keypoints(pose)) {
    const Eigen::Vector2d uv = cam.project(k.cast<double>());
    u0 = std::min(u0, uv.x());
    u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y());
    v1 = std::max(v1, uv.y());
  }
  const double side = std::max(u1 - u0, v1 - v0) + 2 * margin_px;
  RegionOfInterest r;
  r.x = static_cast<int>(0.5 * (u0 + u1) - 0.5 * side);
  r.y = static_cast<int>(0.5 * (v0 + v1) - 0.5 * side);
  r.width = r.height = static_cast<int>(side);
  return r;
}

/// An observation tile rendered directly with the tile camera from `pose`: o_d is the
/// rendered depth and o_s its silhouette, so the pose explains it exactly.
inline ObservationTile renderedTile(Renderer& renderer, const HandModel& model,
                                    const HandPose& pose, const CameraIntrinsics& full, int size) {
  ObservationTile tile;
  tile.camera = full.tileCamera(roiAround(model, pose, full), size, size);
  tile.depth.resize(static_cast<std::size_t>(size * size));
  const auto prims = model.primitives(pose);
  renderer.renderDepth(tile.camera, prims.data(), prims.size(), tile.depth.data());
  tile.skin.resize(tile.depth.size());
  for (std::size_t i = 0; i < tile.depth.size(); ++i) tile.skin[i] = tile.depth[i] > 0.0F ? 1 : 0;
  return tile;
}

/// A full-frame observation rendered from `pose`: o_d is the rendered depth, o_s its
/// silhouette and the ROI the silhouette's bounding box with a margin (what a working
/// segmentation gives).
inline Observation renderedObservation(Renderer& renderer, const HandModel& model,
                                       const HandPose& pose, const CameraIntrinsics& cam,
                                       int margin = 10) {
  Observation o;
  o.camera = cam;
  o.depth.assign(static_cast<std::size_t>(cam.width * cam.height), 0.0F);
  const auto prims = model.primitives(pose);
  renderer.renderDepth(cam, prims.data(), prims.size(), o.depth.data());
  o.skin.resize(o.depth.size());
  int x0 = cam.width, y0 = cam.height, x1 = -1, y1 = -1;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const bool hit = o.depth[static_cast<std::size_t>(y * cam.width + x)] > 0.0F;
      o.skin[static_cast<std::size_t>(y * cam.width + x)] = hit ? 1 : 0;
      if (hit) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
  }
  const int side = std::max(x1 - x0, y1 - y0) + 1 + 2 * margin;
  o.roi.x = (x0 + x1) / 2 - side / 2;
  o.roi.y = (y0 + y1) / 2 - side / 2;
  o.roi.width = o.roi.height = side;
  return o;
}

}  // namespace handtrack::test
