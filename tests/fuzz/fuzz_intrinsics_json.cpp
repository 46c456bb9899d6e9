// Fuzz target: this library's intrinsics JSON, io::readIntrinsicsJson (a file, as
// intrinsics.json or FrameSourceOptions::intrinsics_path). What parses must be valid intrinsics
// with a finite, positive depth unit, and must read back the same after writeIntrinsicsJson.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <handtrack/io/frame_source.hpp>

#include "fuzz_support.hpp"

using handtrack::CameraIntrinsics;
using namespace handtrack::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = TempDir::write("intrinsics.json", data, size);
  CameraIntrinsics camera;
  double unit = 0.0;
  if (!ownErrorsOnly([&] { camera = handtrack::io::readIntrinsicsJson(path, &unit); })) return 0;
  check(std::isfinite(camera.fx) && camera.fx > 0.0, "fx not finite and > 0");
  check(std::isfinite(camera.fy) && camera.fy > 0.0, "fy not finite and > 0");
  check(std::isfinite(camera.cx) && std::isfinite(camera.cy), "principal point not finite");
  check(camera.width >= 1 && camera.width <= 1'000'000, "width out of [1, 1e6]");
  check(camera.height >= 1 && camera.height <= 1'000'000, "height out of [1, 1e6]");
  check(std::isfinite(unit) && unit > 0.0, "depth unit not finite and > 0");
  const std::string copy = (TempDir::path() / "intrinsics_copy.json").string();
  handtrack::io::writeIntrinsicsJson(copy, camera, unit);
  double unit_back = 0.0;
  const CameraIntrinsics back = handtrack::io::readIntrinsicsJson(copy, &unit_back);
  check(back == camera && unit_back == unit, "intrinsics do not read back as written");
  return 0;
}
