// Fuzz target: the pose file of handtrack_track --init (examples/pose_file.hpp): a JSON object of
// the 27 named parameters or a track.jsonl record. What parses must be a valid pose.
#include <cstddef>
#include <cstdint>

#include <handtrack/hand_pose.hpp>

#include "fuzz_support.hpp"
#include "pose_file.hpp"

using namespace handtrack::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = TempDir::write("pose.json", data, size);
  handtrack::HandPose pose;
  if (!ownErrorsOnly([&] { pose = handtrack::examples::readPoseFile(path); })) return 0;
  check(ownErrorsOnly([&] { pose.validate(); }), "a pose read from a file does not validate");
  return 0;
}
