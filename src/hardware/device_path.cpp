#include "pipescan/hardware/device_path.h"

#include <system_error>

namespace pipescan::hardware {

std::string ResolvedDevicePath::describe() const {
  return node == configured ? node : configured + " -> " + node;
}

ResolvedDevicePath resolveDevicePath(const std::string& path) {
  namespace fs = std::filesystem;
  ResolvedDevicePath resolved{path, path};
  fs::path current(path);
  for (int hop = 0; hop < 16; ++hop) {
    std::error_code error;
    if (!fs::is_symlink(fs::symlink_status(current, error)) || error) break;
    const fs::path target = fs::read_symlink(current, error);
    if (error) break;
    current = target.is_absolute() ? target : (current.parent_path() / target);
    current = current.lexically_normal();
  }
  resolved.node = current.string();
  return resolved;
}

}  // namespace pipescan::hardware
