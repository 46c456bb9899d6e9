// Exception types of libhandtrack.
//
// Two families, following the standard library's split:
//  - InvalidArgument (a std::invalid_argument): the caller broke a documented contract, e.g. a
//    vector of the wrong size, a NaN parameter, an option out of range. The message names the
//    argument and the offending value.
//  - RuntimeError (a std::runtime_error): the environment failed, e.g. a file that cannot be
//    read or a GPU context that cannot be created. The message says what was tried and what to
//    do about it.
// Library code never prints; nothing fails silently.
#pragma once

#include <stdexcept>
#include <string>

#include <handtrack/export.hpp>

namespace handtrack {

/// A violated precondition: the message names the argument and the value received.
/// Threads: exception values, as their std:: bases.
class HANDTRACK_EXPORT InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& what);
  ~InvalidArgument() override;
  InvalidArgument(const InvalidArgument&) = default;
  InvalidArgument& operator=(const InvalidArgument&) = default;
};

/// An environment failure (I/O, missing device, ...): the message says what was tried.
class HANDTRACK_EXPORT RuntimeError : public std::runtime_error {
 public:
  explicit RuntimeError(const std::string& what);
  ~RuntimeError() override;
  RuntimeError(const RuntimeError&) = default;
  RuntimeError& operator=(const RuntimeError&) = default;
};

}  // namespace handtrack
