#pragma once
// The few exception types the core throws at its boundary. Every message names what was wrong
// (the file, the array, the field, the expected and the actual value).

#include <stdexcept>
#include <string>

namespace gp {

/// Base of every error the core library throws on bad input.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A value, array or parameter is invalid (wrong size, not finite, out of range).
class InputError : public Error {
 public:
  using Error::Error;
};

/// A file cannot be read or written, or its content is malformed.
class FileError : public Error {
 public:
  using Error::Error;
};

}  // namespace gp
