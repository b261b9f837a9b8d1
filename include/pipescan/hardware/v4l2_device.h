#pragma once

#include <poll.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace pipescan::hardware {

/// The seam between the camera code and the kernel: the six calls a V4L2 application makes,
/// with the kernel's own contract (return -1 and set errno on failure; mmap returns MAP_FAILED).
/// Production: LibV4l2Device (libv4l2). Tests: an emulated driver behind the same calls, so the
/// camera code under test is the production code. An implementation serves any number of open
/// device nodes. Thread-safety: as the kernel's (calls on different fds may run concurrently).
class V4l2Device {
 public:
  virtual ~V4l2Device() = default;
  /// open(2) of a device node (`path` already resolved); returns the fd or -1 (errno: ENOENT,
  /// EBUSY, EACCES, ...).
  virtual int open(const std::string& path, int flags) = 0;
  virtual int close(int fd) = 0;
  /// ioctl(2): VIDIOC_* `request` with its argument struct.
  virtual int ioctl(int fd, unsigned long request, void* argument) = 0;
  /// mmap(2) of a buffer at the offset VIDIOC_QUERYBUF gave.
  virtual void* mmap(std::size_t length, int protection, int flags, int fd,
                     std::int64_t offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
  /// poll(2) over device fds; returns the number of fds with events, 0 on timeout, -1 on error.
  virtual int poll(struct pollfd* fds, nfds_t count, int timeoutMs) = 0;
};

}  // namespace pipescan::hardware
