#pragma once
/// @file
/// The exceptions smurf throws for bad input. A miss or an undefined quantity is never an
/// exception (it is an empty std::optional or a flag); an Error means the caller handed
/// smurf something it cannot work with, and the message says what, where and why.

#include <stdexcept>
#include <string>

namespace smurf {

/// Base of everything smurf throws. Derived from std::runtime_error; what() names the
/// file or argument, the field and the problem.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// An argument that breaks a documented precondition (a zero or NaN ray direction,
/// tMin > tMax, an empty parameter domain, a negative radius, ...).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be read or written, or whose content is malformed.
class FileError : public Error {
 public:
  using Error::Error;
};

/// A user-supplied function that misbehaves (returns NaN, vanishes on a whole region) so
/// that a guaranteed answer cannot be given.
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace smurf
