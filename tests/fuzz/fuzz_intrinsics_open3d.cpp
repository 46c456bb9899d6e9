// Fuzz target: Open3D's PinholeCameraIntrinsic JSON ({"width", "height", "intrinsic_matrix"}) as
// the frame sources read it, io::detail::readIntrinsicsFile (the parser behind
// readIntrinsicsJson, which also says whether the file stated a depth unit). Its seeds and
// dictionary are Open3D's layout; own-format files reach it too. What parses from an Open3D
// file must state no depth unit and hold exactly the matrix's fx, fy, cx, cy.
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "io/intrinsics_file.hpp"

using namespace handtrack::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = TempDir::write("open3d_intrinsics.json", data, size);
  handtrack::io::detail::IntrinsicsFile file;
  if (!ownErrorsOnly([&] { file = handtrack::io::detail::readIntrinsicsFile(path); })) return 0;
  file.camera.validate();  // throws (and so stops the run) for invalid intrinsics
  // It parsed, so the text is JSON (nlohmann, as the library reads it).
  const nlohmann::json j = nlohmann::json::parse(data, data + size);
  if (!j.contains("intrinsic_matrix")) return 0;
  check(!file.depth_unit_mm.has_value(), "an Open3D file gave a depth unit");
  const nlohmann::json& m = j["intrinsic_matrix"];
  check(m.is_array() && m.size() == 9, "accepted an intrinsic_matrix that is not 9 numbers");
  check(file.camera.fx == m[0].get<double>() && file.camera.fy == m[4].get<double>() &&
            file.camera.cx == m[6].get<double>() && file.camera.cy == m[7].get<double>(),
        "fx, fy, cx, cy differ from the matrix's");
  check(file.camera.width == j["width"].get<int>() && file.camera.height == j["height"].get<int>(),
        "size differs from the file's");
  return 0;
}
