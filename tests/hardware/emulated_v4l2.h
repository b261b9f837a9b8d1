#pragma once

// An emulated V4L2 driver behind the V4l2Device seam, so that tests run the production camera
// code: capabilities, format/size/rate enumeration and negotiation, controls, MMAP buffer
// queues with EAGAIN, monotonic timestamps, sequence numbers with gaps for dropped frames,
// POLLIN readiness, and faults (EBUSY/EACCES on open, ENODEV after an unplug, a replug giving a
// fresh device). Single-threaded: the code under test and the test's frame feeder (onIdle, run
// from poll) share one thread.

#include <linux/videodev2.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pipescan/hardware/v4l2_device.h"

namespace pipescan::hardware::testing {

struct EmulatedFrameSize {
  int width = 0, height = 0;
  std::vector<double> fps;  ///< Discrete rates.
};

struct EmulatedFormat {
  std::uint32_t fourcc = V4L2_PIX_FMT_GREY;
  std::string description;
  std::vector<EmulatedFrameSize> sizes;
};

struct EmulatedControl {
  std::uint32_t id = 0;
  std::string name;
  std::uint32_t type = V4L2_CTRL_TYPE_INTEGER;
  std::int64_t minimum = 0, maximum = 255, step = 1, defaultValue = 0;
  std::vector<std::string> menu;  ///< Menu item names by index ("" = no such item).
  bool readOnly = false;
};

struct EmulatedCameraSpec {
  std::string driver = "uvcvideo";
  std::string card = "Emulated Camera";
  std::string busInfo = "usb-0000:00:14.0-1";
  std::uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<EmulatedFormat> formats;
  std::vector<EmulatedControl> controls;
  bool monotonicTimestamps = true;
  bool settableFrameRate = true;
};

/// An IR camera: GREY 1280x720@60/30, 640x480@30; Y16 1280x720@30; controls brightness, auto
/// exposure (menu 1 manual, 3 aperture priority), exposure time absolute 1..5000, gain 0..255.
EmulatedCameraSpec irCameraSpec(int width = 1280, int height = 720);
/// A colour camera: YUYV 640x480@30 and 960x540@30, MJPG 1280x720@30 and 960x540@30.
EmulatedCameraSpec colourCameraSpec();

class EmulatedV4l2;

/// One emulated device node, as the test sees it.
class EmulatedCamera {
 public:
  /// Makes the next opens fail with `error` (EBUSY, EACCES); 0 clears.
  void failOpenWith(int error) { openError_ = error; }
  /// The device vanishes: open fails (ENOENT), ioctls on open fds fail ENODEV, poll reports
  /// POLLERR|POLLHUP. Mappings stay valid until munmap (as in the kernel).
  void unplug();
  /// It comes back as a fresh device (formats and controls reset).
  void replug();
  bool plugged() const { return plugged_; }

  /// The sensor finishes a frame of `size` bytes at `timestampNs`: it fills the oldest queued
  /// buffer. Returns false (and the sequence number advances: a drop) when none is queued or
  /// the device is not streaming.
  bool deliver(const std::uint8_t* bytes, std::size_t size, std::int64_t timestampNs);
  /// Sets V4L2_BUF_FLAG_ERROR on the next delivered frame.
  void corruptNextFrame() { corruptNext_ = true; }

  /// Called by poll() when no buffer of any device is ready: the test renders the next frame.
  std::function<void()> onIdle;

  bool streaming() const;
  int queuedBuffers() const;
  int doneBuffers() const;
  int bufferCount() const;
  v4l2_pix_format format() const;
  double fps() const;
  std::int64_t control(std::uint32_t id) const;
  std::uint32_t sequence() const;
  int opens() const { return opens_; }
  const std::string& path() const { return path_; }

 private:
  friend class EmulatedV4l2;
  struct Buffer {
    std::vector<std::uint8_t> memory;
    bool queued = false, done = false, mapped = false;
    std::uint32_t bytesUsed = 0, sequence = 0, flags = 0;
    std::int64_t timestampNs = 0;
  };
  /// The device's state from plug-in to unplug.
  struct Instance {
    bool alive = true;
    v4l2_pix_format format{};
    v4l2_fract timePerFrame{1, 30};
    std::map<std::uint32_t, std::int64_t> controls;
    std::vector<Buffer> buffers;
    std::vector<int> queued;  // FIFO of buffer indices waiting for a frame
    std::vector<int> done;    // FIFO of filled buffers
    bool streaming = false;
    int owner = -1;  // fd that allocated the buffers
    std::uint32_t sequence = 0;
  };
  void reset();

  std::string path_;
  EmulatedCameraSpec spec_;
  std::shared_ptr<Instance> instance_;
  bool plugged_ = true;
  int openError_ = 0;
  int opens_ = 0;
  bool corruptNext_ = false;
};

/// The emulated driver: any number of device nodes by path.
class EmulatedV4l2 final : public V4l2Device {
 public:
  EmulatedCamera& add(const std::string& path, EmulatedCameraSpec spec);
  EmulatedCamera& camera(const std::string& path);
  int openFds() const { return static_cast<int>(fds_.size()); }
  int mappedBuffers() const;

  int open(const std::string& path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* argument) override;
  void* mmap(std::size_t length, int protection, int flags, int fd, std::int64_t offset) override;
  int munmap(void* address, std::size_t length) override;
  int poll(struct pollfd* fds, nfds_t count, int timeoutMs) override;

 private:
  struct Open {
    EmulatedCamera* camera;
    std::shared_ptr<EmulatedCamera::Instance> instance;
    bool nonBlocking;
  };
  int handle(Open& open, unsigned long request, void* argument);
  bool anyReady(struct pollfd* fds, nfds_t count);

  std::map<std::string, std::unique_ptr<EmulatedCamera>> cameras_;
  std::map<int, Open> fds_;
  int nextFd_ = 100;
};

}  // namespace pipescan::hardware::testing
