#pragma once

#include <stdexcept>
#include <string>

namespace pipescan::wire {

/// Thrown by the decoders when a payload cannot be decoded: not a protobuf message, no version,
/// another major version, or contents that contradict themselves (array lengths, indices). The
/// message names the message type, what was found and what to do. Encoders do not throw it for
/// well-formed input.
class WireError : public std::runtime_error {
 public:
  explicit WireError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace pipescan::wire
