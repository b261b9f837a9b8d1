#pragma once

// Helpers every codec of the wire module shares: parsing with a clear error, and the version
// stamp and check (docs/wire.md "Versioning"). Internal to src/wire.

#include <string_view>

#include "wire/pipescan.pb.h"

namespace pipescan::wire::detail {

/// Sets `version` to this build's kVersionMajor.kVersionMinor.
void stampVersion(Version& version);

/// Parses `payload` into `message` (cleared first). Throws WireError naming `what` ("ring
/// scan") when the bytes are not a protobuf message of that type (truncated, garbage).
void parseOrThrow(std::string_view payload, google::protobuf::MessageLite& message,
                  std::string_view what);

/// Throws WireError naming `what` when the version is missing or of another major version.
void checkVersion(bool hasVersion, const Version& version, std::string_view what);

}  // namespace pipescan::wire::detail
