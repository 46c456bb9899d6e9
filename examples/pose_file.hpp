// The pose file of handtrack_track --init (docs/examples.md): a JSON object of the 27 named
// parameters (HandPose::parameterName), or a track.jsonl record, whose "pose" is read. Shared by
// handtrack_track and its fuzz target (tests/fuzz/fuzz_pose_json.cpp).
#pragma once

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/hand_pose.hpp>

namespace handtrack::examples {

/// The pose in `path`; RuntimeError when it cannot be read, InvalidArgument when it is not such
/// JSON or the pose is not valid (HandPose::validate).
inline HandPose readPoseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RuntimeError("--init: cannot read '" + path + "'");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidArgument("--init: '" + path + "' is not JSON: " + e.what());
  }
  if (j.contains("pose")) j = j["pose"];
  HandPose pose;
  for (int i = 0; i < HandPose::kNumParameters; ++i) {
    const std::string& name = HandPose::parameterName(i);
    if (!j.contains(name) || !j[name].is_number()) {
      throw InvalidArgument("--init: '" + path + "' has no number \"" + name + "\"");
    }
    pose[i] = j[name].get<double>();
  }
  pose.validate();
  return pose;
}

}  // namespace handtrack::examples
