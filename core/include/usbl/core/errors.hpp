#pragma once
/// \file
/// \brief The error type of every input file and configuration problem a user can fix.

#include <stdexcept>

namespace usbl::core {

/// \brief A problem in an input file; the message starts with "file:line:" or "file: key".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// \brief A command line that parses but cannot be right (a folder where a file is needed, an
/// option a form of the command does not take); the program exits with 2 for it, 1 otherwise.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace usbl::core
