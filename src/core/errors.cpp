// The two exception families (include/handtrack/errors.hpp), defined out of line so that their
// type information and vtables live in the library once.
#include <handtrack/errors.hpp>

#include "core/option_error.hpp"

namespace handtrack {

InvalidArgument::InvalidArgument(const std::string& what) : std::invalid_argument(what) {}
InvalidArgument::~InvalidArgument() = default;
RuntimeError::RuntimeError(const std::string& what) : std::runtime_error(what) {}
RuntimeError::~RuntimeError() = default;

}  // namespace handtrack

namespace handtrack::detail {

void throwBadOption(const std::string& owner, const std::string& field, const std::string& need,
                    const std::string& got) {
  throw InvalidArgument(owner + "::" + field + " must be " + need + ", got " + got);
}

}  // namespace handtrack::detail
