// Consumer of the installed libhandtrack package: compiles against the installed headers, links
// the installed library, uses it, and prints the version it was built against.
#include <handtrack/handtrack.hpp>
#include <handtrack/version.hpp>

#include <iostream>
#include <string>

int main() {
  const handtrack::HandModel model;
  const auto keypoints = model.keypoints(model.defaultPose());
  if (keypoints.size() != 21 ||
      std::string(handtrack::versionString()) != HANDTRACK_VERSION_STRING) {
    std::cerr << "unexpected library behaviour\n";
    return 1;
  }
  std::cout << "libhandtrack " << HANDTRACK_VERSION_STRING << ": " << keypoints.size()
            << " keypoints, " << handtrack::HandModel::keypointName(8)
            << " at z = " << keypoints[8].z() << " mm\n";
  return 0;
}
