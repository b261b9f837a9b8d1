#pragma once

#include "pipescan/hardware/v4l2_device.h"

namespace pipescan::hardware {

/// The production V4l2Device: the node is opened with open(2) and handed to libv4l2
/// (v4l2_fd_open with V4L2_DISABLE_CONVERSION: libv4l2's plugins and control emulation stay on,
/// its software format conversion is off, so VIDIOC_ENUM_FMT lists only what the device itself
/// delivers and no hidden per-frame conversion runs); ioctl/mmap/munmap/close go through
/// v4l2_ioctl etc., poll through poll(2). Stateless; thread-safe.
class LibV4l2Device final : public V4l2Device {
 public:
  int open(const std::string& path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* argument) override;
  void* mmap(std::size_t length, int protection, int flags, int fd, std::int64_t offset) override;
  int munmap(void* address, std::size_t length) override;
  int poll(struct pollfd* fds, nfds_t count, int timeoutMs) override;
};

}  // namespace pipescan::hardware
