#include "wire/envelope.h"

#include <limits>
#include <string>

#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"

namespace pipescan::wire::detail {

void stampVersion(Version& version) {
  version.set_major(kVersionMajor);
  version.set_minor(kVersionMinor);
}

void parseOrThrow(std::string_view payload, google::protobuf::MessageLite& message,
                  std::string_view what) {
  if (payload.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw WireError(std::string(what) + ": payload of " + std::to_string(payload.size()) +
                    " bytes is larger than any pipescan message can be; refusing to parse it");
  }
  if (!message.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    throw WireError(
        std::string(what) + ": payload of " + std::to_string(payload.size()) +
        " bytes is not a valid protobuf " + message.GetTypeName() +
        " (truncated, corrupted, a text field that is not UTF-8, or not from this topic/channel)");
  }
}

void checkVersion(bool hasVersion, const Version& version, std::string_view what) {
  const std::string name(what);
  if (!hasVersion) {
    throw WireError(name +
                    " has no version field: not a pipescan wire message, or one from a "
                    "sender that does not follow docs/wire.md");
  }
  if (version.major() == kVersionMajor) return;  // Any minor: unknown fields are ignored.
  const std::string found = name + " of wire version " + std::to_string(version.major()) +
                            ".x; this build decodes " + std::to_string(kVersionMajor) + ".x: ";
  if (version.major() > kVersionMajor) throw WireError(found + "update pipescan");
  throw WireError(found + "the sender is older than this format; update the sender");
}

}  // namespace pipescan::wire::detail
