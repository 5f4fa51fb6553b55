// Errors a user can act on: what was wrong, where (file, key, line) and what is allowed.
#pragma once

#include <stdexcept>
#include <string>

namespace sable {

// Bad input from a scene file, a CLI flag or a restart file.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that went wrong (NaN, escaped particle, unstable time step ...).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sable
