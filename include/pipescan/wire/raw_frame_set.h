#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "pipescan/common/frame_set.h"

namespace pipescan::wire {

class RawFrameSet;  // The generated protobuf message, kept out of users.

/// Encodes raw frame sets for the recorder (topic "frames", docs/wire.md) into a buffer it owns
/// and reuses: once it has held a set of the rig's sizes, no heap memory is allocated. Bound to
/// one thread.
class RawFrameEncoder {
 public:
  RawFrameEncoder();
  ~RawFrameEncoder();
  RawFrameEncoder(const RawFrameEncoder&) = delete;
  RawFrameEncoder& operator=(const RawFrameEncoder&) = delete;

  /// `frame`'s images must be 8-bit (IR: 1 channel, colour: 3 channels or empty).
  const std::string& encode(const FrameSet& frame, std::uint64_t sessionId);

 private:
  std::unique_ptr<RawFrameSet> message_;
  std::string payload_;
};

/// The inverse: fills `frame` (new buffers) and `sessionId`. Throws WireError for an
/// unparsable payload, an unknown major version or image sizes that do not match the bytes.
void decodeRawFrameSet(std::string_view payload, FrameSet& frame, std::uint64_t& sessionId);

}  // namespace pipescan::wire
