// Private: the scene around the synthetic hand (synth/scene.hpp), for SyntheticSequence.
#pragma once

#include <cstdint>
#include <vector>

#include <handtrack/camera.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>
#include <handtrack/renderer.hpp>
#include <handtrack/synth/scene.hpp>

namespace handtrack::synth::detail {

/// The static part of a scene (head, torso, distractor, planes: they do not move in the camera
/// frame) rendered once: `depth` (mm, 0 = nothing), `labels` (SceneLabel) and `color` (B, G, R;
/// pixels showing nothing keep the colour `color` had on entry). `object_depth` is scratch.
/// `distance_mm` is SequenceOptions::distance_mm, which places the scene.
void renderStaticScene(const SceneOptions& scene, const CameraIntrinsics& camera,
                       double distance_mm, Renderer& renderer, std::vector<float>& object_depth,
                       std::vector<float>& depth, std::vector<std::uint8_t>& labels,
                       std::vector<std::uint8_t>& color);

/// Adds the scene's objects to a hand-only frame. In: `clean` = the noise-free hand depth (mm,
/// 0 = nothing), `labels` = kHand where the hand is, kNone elsewhere, `color` = the hand-only
/// colour image (B, G, R); the static layer of renderStaticScene(). Out: the nearest-surface
/// composite of every object, its labels and its colours (before exposure and white balance).
/// `object_depth` is scratch.
void composeScene(const SceneOptions& scene, const CameraIntrinsics& camera, const HandModel& model,
                  const HandPose& truth, Renderer& renderer, const std::vector<float>& static_depth,
                  const std::vector<std::uint8_t>& static_labels,
                  const std::vector<std::uint8_t>& static_color, std::vector<float>& object_depth,
                  std::vector<float>& clean, std::vector<std::uint8_t>& labels,
                  std::vector<std::uint8_t>& color);

/// Multiplies every channel by exposure · white_balance[channel], rounded and clipped to
/// [0, 255]; nothing when both are 1.
void applyColourGains(const SceneOptions& scene, std::vector<std::uint8_t>& color);

/// The Kinect-v1-like sensor model (synth/scene.hpp) of the noise-free depth `clean` into
/// `out` (same size), seeded from (seed, frame). `drop` is scratch.
void kinectDepth(const CameraIntrinsics& camera, std::uint64_t seed, int frame,
                 const std::vector<float>& clean, std::vector<std::uint8_t>& drop,
                 std::vector<float>& out);

}  // namespace handtrack::synth::detail
