#include "pipescan/hardware/libv4l2_device.h"

#include <fcntl.h>
#include <libv4l2.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>

namespace pipescan::hardware {

int LibV4l2Device::open(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return -1;
  // Only a V4L2 node is handed to libv4l2 (which would complain on stderr about anything
  // else). It returns the same fd, or -1 when it cannot wrap it; then the raw fd stays usable:
  // every v4l2_* call falls through to the plain syscall for an fd libv4l2 does not know.
  v4l2_capability capability{};
  if (::ioctl(fd, VIDIOC_QUERYCAP, &capability) == 0) v4l2_fd_open(fd, V4L2_DISABLE_CONVERSION);
  errno = 0;
  return fd;
}

int LibV4l2Device::close(int fd) {
  return v4l2_close(fd);
}

int LibV4l2Device::ioctl(int fd, unsigned long request, void* argument) {
  int result;
  do {
    result = v4l2_ioctl(fd, request, argument);
  } while (result < 0 && errno == EINTR);
  return result;
}

void* LibV4l2Device::mmap(std::size_t length, int protection, int flags, int fd,
                          std::int64_t offset) {
  return v4l2_mmap(nullptr, length, protection, flags, fd, offset);
}

int LibV4l2Device::munmap(void* address, std::size_t length) {
  return v4l2_munmap(address, length);
}

int LibV4l2Device::poll(struct pollfd* fds, nfds_t count, int timeoutMs) {
  int result;
  do {
    result = ::poll(fds, count, timeoutMs);
  } while (result < 0 && errno == EINTR);
  return result;
}

}  // namespace pipescan::hardware
