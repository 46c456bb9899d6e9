// TrackResult and TrackerState (include/handtrack/track_result.hpp).
#include <handtrack/track_result.hpp>

#include <sstream>

namespace handtrack {

const char* toString(TrackerState state) {
  switch (state) {
    case TrackerState::kNoHand:
      return "no_hand";
    case TrackerState::kInitialising:
      return "initialising";
    case TrackerState::kTracking:
      return "tracking";
    case TrackerState::kLost:
      return "lost";
  }
  return "unknown";
}

std::string TrackResult::briefReport() const {
  std::ostringstream s;
  s << "frame " << frame << ": " << toString(state) << ", confidence " << confidence << ", energy "
    << energy << ", " << evaluations << " evaluations, " << seconds * 1e3 << " ms";
  return s.str();
}

}  // namespace handtrack
