// The version of the library actually linked (include/handtrack/version.hpp, generated from
// cmake/version.hpp.in), to compare with the headers' kVersionMajor/Minor/Patch.
#include <handtrack/version.hpp>

namespace handtrack {

const char* versionString() { return HANDTRACK_VERSION_STRING; }

}  // namespace handtrack
