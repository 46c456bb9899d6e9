// Intrinsics JSON files: this library's own {"width", "height", "fx", "fy", "cx", "cy",
// "depth_unit_mm"} and Open3D's PinholeCameraIntrinsic {"width", "height", "intrinsic_matrix"}.
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/io/frame_source.hpp>

#include "io/file_reading.hpp"
#include "io/intrinsics_file.hpp"

namespace handtrack::io {

namespace {

using Json = nlohmann::json;

[[noreturn]] void bad(const std::string& path, const std::string& problem) {
  throw InvalidArgument(path + ": " + problem);
}

const Json& field(const Json& j, const char* key, const std::string& path) {
  const auto it = j.find(key);
  if (it == j.end()) bad(path, std::string("field '") + key + "' is missing");
  return *it;
}

double number(const Json& j, const char* key, const std::string& path) {
  const Json& v = field(j, key, path);
  if (!v.is_number()) {
    bad(path, std::string("field '") + key + "' must be a number, got " + v.dump());
  }
  return v.get<double>();
}

int integer(const Json& j, const char* key, const std::string& path) {
  const Json& v = field(j, key, path);
  if (!v.is_number_integer()) {
    bad(path, std::string("field '") + key + "' must be an integer, got " + v.dump());
  }
  const auto value = v.get<long long>();
  if (value <= 0 || value > 1'000'000) {
    bad(path, std::string("field '") + key + "' must be in [1, 1000000], got " + v.dump());
  }
  return static_cast<int>(value);
}

// Open3D's column-major 3x3 [fx, 0, 0, 0, fy, 0, cx, cy, 1].
void readOpen3dMatrix(const Json& matrix, const std::string& path, CameraIntrinsics& camera) {
  if (!matrix.is_array() || matrix.size() != 9) {
    bad(path, "field 'intrinsic_matrix' must be an array of 9 numbers, got " + matrix.dump());
  }
  double m[9];
  for (std::size_t i = 0; i < 9; ++i) {
    if (!matrix[i].is_number()) {
      bad(path, "field 'intrinsic_matrix' must be an array of 9 numbers, got " + matrix.dump());
    }
    m[i] = matrix[i].get<double>();
  }
  if (m[1] != 0.0 || m[2] != 0.0 || m[3] != 0.0 || m[5] != 0.0 || m[8] != 1.0) {
    bad(path,
        "field 'intrinsic_matrix' must be a pinhole matrix without skew, column-major "
        "[fx, 0, 0, 0, fy, 0, cx, cy, 1], got " +
            matrix.dump());
  }
  camera.fx = m[0];
  camera.fy = m[4];
  camera.cx = m[6];
  camera.cy = m[7];
}

}  // namespace

namespace detail {

IntrinsicsFile readIntrinsicsFile(const std::string& path) {
  if (!isFile(path)) throw RuntimeError(path + ": intrinsics file does not exist");
  std::ifstream in(path);
  if (!in) throw RuntimeError(path + ": intrinsics file cannot be opened for reading");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for a number like 1e400
    bad(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) bad(path, "must hold a JSON object, got " + std::string(j.type_name()));

  IntrinsicsFile file;
  CameraIntrinsics& camera = file.camera;
  camera.width = integer(j, "width", path);
  camera.height = integer(j, "height", path);
  if (j.contains("intrinsic_matrix")) {
    for (const char* key : {"fx", "fy", "cx", "cy", "depth_unit_mm"}) {
      if (j.contains(key)) {
        bad(path,
            std::string("has both Open3D's 'intrinsic_matrix' and '") + key + "': use one format");
      }
    }
    readOpen3dMatrix(j["intrinsic_matrix"], path, camera);
  } else {
    camera.fx = number(j, "fx", path);
    camera.fy = number(j, "fy", path);
    camera.cx = number(j, "cx", path);
    camera.cy = number(j, "cy", path);
    if (j.contains("depth_unit_mm")) {
      const double unit = number(j, "depth_unit_mm", path);
      if (!std::isfinite(unit) || unit <= 0.0) {
        std::ostringstream msg;
        msg << "field 'depth_unit_mm' must be finite and > 0, got " << unit;
        bad(path, msg.str());
      }
      file.depth_unit_mm = unit;
    }
  }
  try {
    camera.validate();
  } catch (const InvalidArgument& e) {
    bad(path, e.what());
  }
  return file;
}

std::optional<CameraIntrinsics> overrideCamera(const FrameSourceOptions& options) {
  if (options.camera) return options.camera;
  if (!options.intrinsics_path.empty()) return readIntrinsicsFile(options.intrinsics_path).camera;
  return std::nullopt;
}

}  // namespace detail

CameraIntrinsics readIntrinsicsJson(const std::string& path, double* depth_unit_mm) {
  const detail::IntrinsicsFile file = detail::readIntrinsicsFile(path);
  if (depth_unit_mm != nullptr) *depth_unit_mm = file.depth_unit_mm.value_or(1.0);
  return file.camera;
}

void writeIntrinsicsJson(const std::string& path, const CameraIntrinsics& camera,
                         double depth_unit_mm) {
  camera.validate();
  if (!std::isfinite(depth_unit_mm) || depth_unit_mm <= 0.0) {
    std::ostringstream msg;
    msg << "writeIntrinsicsJson: depth_unit_mm must be finite and > 0, got " << depth_unit_mm;
    throw InvalidArgument(msg.str());
  }
  nlohmann::ordered_json j;
  j["width"] = camera.width;
  j["height"] = camera.height;
  j["fx"] = camera.fx;
  j["fy"] = camera.fy;
  j["cx"] = camera.cx;
  j["cy"] = camera.cy;
  j["depth_unit_mm"] = depth_unit_mm;
  std::ofstream out(path);
  if (!out) throw RuntimeError(path + ": cannot be opened for writing");
  out << j.dump(2) << "\n";
  out.close();
  if (!out) throw RuntimeError(path + ": write error");
}

}  // namespace handtrack::io
