// handtrack_demo: builds the default hand model, poses it, and writes its 21 keypoints and 37
// primitives as JSON. This is the README's first Quick start command; later it becomes the
// tracking demo on the built-in synthetic sequence.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <handtrack/handtrack.hpp>

namespace {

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Build the default libhandtrack hand model and write its keypoints and primitives"};
  std::string output = "out";
  std::string hand = "right";
  std::string description_path;
  app.add_option("-o,--output", output, "Folder to write hand.json into")->capture_default_str();
  app.add_option("--hand", hand, "Which hand: left or right")
      ->check(CLI::IsMember({"left", "right"}))
      ->capture_default_str();
  app.add_option("--description", description_path,
                 "Hand description JSON (as written by HandDescription::save) instead of the default")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);

  try {
    handtrack::HandDescription desc = description_path.empty()
                                          ? handtrack::HandDescription::defaultRight()
                                          : handtrack::HandDescription::load(description_path);
    if (description_path.empty() && hand == "left") desc = handtrack::HandDescription::defaultLeft();
    const handtrack::HandModel model(desc);
    const handtrack::HandPose pose = model.defaultPose();

    nlohmann::json j;
    j["library_version"] = handtrack::versionString();
    j["handedness"] = model.handedness() == handtrack::Handedness::kLeft ? "left" : "right";
    j["units"] = {{"length", "mm"}, {"angle", "rad"}, {"frame", "camera (x right, y down, z forward)"}};
    nlohmann::json params = nlohmann::json::object();
    for (int i = 0; i < handtrack::HandPose::kNumParameters; ++i) {
      params[handtrack::HandPose::parameterName(i)] = pose[i];
    }
    j["pose"] = params;
    nlohmann::json kps = nlohmann::json::array();
    const auto keypoints = model.keypoints(pose);
    for (int i = 0; i < handtrack::HandModel::kNumKeypoints; ++i) {
      const auto& k = keypoints[static_cast<std::size_t>(i)];
      kps.push_back({{"name", handtrack::HandModel::keypointName(i)}, {"xyz_mm", {k.x(), k.y(), k.z()}}});
    }
    j["keypoints"] = kps;
    nlohmann::json prims = nlohmann::json::array();
    for (const auto& p : model.primitives(pose)) prims.push_back(primitiveJson(p));
    j["primitives"] = prims;

    std::filesystem::create_directories(output);
    const std::string path = (std::filesystem::path(output) / "hand.json").string();
    std::ofstream out(path);
    if (!out) {
      std::cerr << "handtrack_demo: cannot write " << path << ": " << std::strerror(errno) << "\n";
      return 1;
    }
    out << j.dump(2) << "\n";
    out.close();
    if (!out) {
      std::cerr << "handtrack_demo: writing " << path << " failed\n";
      return 1;
    }
    std::cout << "wrote " << path << ": " << j["handedness"].get<std::string>() << " hand, "
              << handtrack::HandModel::kNumKeypoints << " keypoints, "
              << handtrack::HandModel::kNumPrimitives << " primitives\n";
  } catch (const std::exception& e) {
    std::cerr << "handtrack_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
