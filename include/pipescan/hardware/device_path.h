#pragma once

#include <filesystem>
#include <string>

namespace pipescan::hardware {

/// A device path as configured and the node it names.
struct ResolvedDevicePath {
  std::string configured;  ///< As written in the config ("/dev/v4l/by-id/usb-...-index0").
  std::string node;        ///< The node it resolves to ("/dev/video2"); = configured when direct.
  /// For messages: "/dev/video2" or "/dev/v4l/by-id/usb-...-index0 -> /dev/video2".
  std::string describe() const;
};

/// Follows symbolic links from `path` (stable names under /dev/v4l/by-id and by-path, or any
/// other link) to the node they name, without requiring the node to exist (a link to an unplugged
/// camera still resolves, so the error can say which node is missing). Relative link targets are
/// resolved against the link's folder; at most 16 links are followed. A path that is no link is
/// returned as is. Thread-safe (reads the filesystem only).
ResolvedDevicePath resolveDevicePath(const std::string& path);

}  // namespace pipescan::hardware
