// The named realistic scenes of the synthetic sequence (docs/scenes.md): the hand alone, each
// scene element alone, and all of them (synth::SceneOptions::all()). handtrack_reproduce's
// scene experiment runs them as its rows; --scene of the shape experiment and of handtrack_demo
// takes one by its key.
#pragma once

#include <string>
#include <vector>

#include <handtrack/synth/scene.hpp>

namespace handtrack_examples {

struct SceneRow {
  std::string key;
  handtrack::synth::SceneOptions scene;
};

inline std::vector<SceneRow> sceneRows() {
  using handtrack::synth::Forearm;
  using handtrack::synth::SceneOptions;
  std::vector<SceneRow> rows;
  auto add = [&](const std::string& key, auto change) {
    SceneRow r{key, SceneOptions()};
    change(r.scene);
    rows.push_back(r);
  };
  add("hand_only", [](SceneOptions&) {});
  add("forearm_bare", [](SceneOptions& s) { s.forearm = Forearm::kBare; });
  add("forearm_sleeve", [](SceneOptions& s) { s.forearm = Forearm::kSleeve; });
  add("body", [](SceneOptions& s) { s.body = true; });
  add("skin_distractor", [](SceneOptions& s) { s.skin_distractor = true; });
  add("background", [](SceneOptions& s) { s.background = true; });
  add("over_exposure", [](SceneOptions& s) { s.exposure = SceneOptions::all().exposure; });
  add("under_exposure", [](SceneOptions& s) { s.exposure = 0.4; });
  add("white_balance",
      [](SceneOptions& s) { s.white_balance = SceneOptions::all().white_balance; });
  add("kinect_depth", [](SceneOptions& s) { s.kinect_depth = true; });
  add("all", [](SceneOptions& s) { s = SceneOptions::all(); });
  return rows;
}

/// The rows' keys, comma-separated (for messages and --help).
inline std::string sceneRowKeys() {
  std::string keys;
  for (const SceneRow& r : sceneRows()) keys += (keys.empty() ? "" : ", ") + r.key;
  return keys;
}

}  // namespace handtrack_examples
