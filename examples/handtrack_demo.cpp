// handtrack_demo: builds the default hand model, poses it, and writes its 21 keypoints and 37
// primitives as JSON. This is the README's first Quick start command; later it becomes the
// tracking demo on the built-in synthetic sequence.
#include <algorithm>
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

// Renders the hand seen by a VGA camera and writes a binary PPM: every part in its own colour,
// shaded by depth (nearer is brighter). Each part is rendered alone and the nearest wins, so
// the picture needs nothing but the public Renderer API.
bool writePartsImage(const handtrack::HandModel& model, const handtrack::HandPose& pose,
                     const std::string& path) {
  handtrack::CameraIntrinsics cam;
  cam.fx = cam.fy = 575.8;
  cam.cx = 319.5;
  cam.cy = 239.5;
  cam.width = 640;
  cam.height = 480;
  auto renderer = handtrack::createRenderer();
  const auto prims = model.primitives(pose);
  const std::size_t n = static_cast<std::size_t>(cam.width * cam.height);
  std::vector<float> nearest(n, 0.0F), depth(n);
  std::vector<int> part(n, -1);
  for (int p = 0; p < 6; ++p) {
    std::vector<handtrack::PrimitiveInstance> mine;
    for (const auto& q : prims) {
      if (static_cast<int>(q.part) == p) mine.push_back(q);
    }
    renderer->renderDepth(cam, mine.data(), mine.size(), depth.data());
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
  static const unsigned char colours[6][3] = {{230, 190, 80},  {220, 80, 60},  {80, 170, 230},
                                              {90, 200, 110}, {200, 110, 210}, {240, 150, 60}};
  std::ofstream out(path, std::ios::binary);
  if (!out) return false;
  out << "P6\n" << cam.width << " " << cam.height << "\n255\n";
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char rgb[3] = {24, 26, 32};
    if (part[i] >= 0) {
      const float shade = 1.0F - 0.6F * (nearest[i] - zmin) / std::max(zmax - zmin, 1.0F);
      for (int c = 0; c < 3; ++c) {
        rgb[c] = static_cast<unsigned char>(static_cast<float>(colours[part[i]][c]) * shade);
      }
    }
    out.write(reinterpret_cast<const char*>(rgb), 3);
  }
  return static_cast<bool>(out);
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
    const std::string image = (std::filesystem::path(output) / "hand_parts.ppm").string();
    if (!writePartsImage(model, pose, image)) {
      std::cerr << "handtrack_demo: writing " << image << " failed\n";
      return 1;
    }
    std::cout << "wrote " << image << ": the hand rendered by the CPU backend, one colour per part\n";
    std::cout << "wrote " << path << ": " << j["handedness"].get<std::string>() << " hand, "
              << handtrack::HandModel::kNumKeypoints << " keypoints, "
              << handtrack::HandModel::kNumPrimitives << " primitives\n";
  } catch (const std::exception& e) {
    std::cerr << "handtrack_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
