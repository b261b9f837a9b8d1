#pragma once

#include <stdexcept>
#include <string>

namespace pipescan {

/// Thrown at a boundary (rig file, recording, config, command line) when input is unusable.
/// The message is written for the user: it names the file, key or row, the value found, and
/// what would be valid. Never thrown inside the real-time path.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace pipescan
