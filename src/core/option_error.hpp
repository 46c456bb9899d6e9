// The one message shape of an options struct's validate() (docs/errors.md):
//   "<Owner>::<field> must be <requirement>, got <value>"
// thrown as InvalidArgument. Internal to the library (not installed).
#pragma once

#include <sstream>
#include <string>

#include <handtrack/errors.hpp>

namespace handtrack::detail {

/// Throws InvalidArgument("<owner>::<field> must be <need>, got <got>").
[[noreturn]] void throwBadOption(const std::string& owner, const std::string& field,
                                 const std::string& need, const std::string& got);

/// The same with the value printed by operator<< (six significant digits for floating point).
template <typename T>
[[noreturn]] void failOption(const std::string& owner, const std::string& field,
                             const std::string& need, const T& value) {
  std::ostringstream got;
  got << value;
  throwBadOption(owner, field, need, got.str());
}

}  // namespace handtrack::detail
