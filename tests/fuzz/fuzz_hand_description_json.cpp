// Fuzz target: HandDescription::fromJson (the text of HandDescription::load, handtrack_track
// --hand-model). What parses must round-trip exactly through toJson / fromJson; what also
// validates must build a HandModel whose default-pose keypoints can be computed.
#include <cstddef>
#include <cstdint>
#include <string>

#include <handtrack/hand_description.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/hand_pose.hpp>

#include "fuzz_support.hpp"

using handtrack::HandDescription;
using namespace handtrack::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  HandDescription description;
  if (!ownErrorsOnly([&] { description = HandDescription::fromJson(text); })) return 0;
  HandDescription back;
  check(ownErrorsOnly([&] { back = HandDescription::fromJson(description.toJson()); }),
        "toJson() of a parsed description does not parse");
  check(back == description, "the description does not round-trip through toJson / fromJson");
  ownErrorsOnly([&] {
    description.validate();
    const handtrack::HandModel model(description);
    const auto keypoints = model.keypoints(handtrack::HandPose());
    check(keypoints.size() == 21,
          "a model gave " + std::to_string(keypoints.size()) + " keypoints, not 21");
  });
  return 0;
}
