#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "pipescan/hardware/device_path.h"
#include "pipescan/hardware/frame_converter.h"
#include "pipescan/hardware/v4l2_description.h"
#include "pipescan/hardware/v4l2_device.h"

namespace pipescan::hardware {

/// The outcome of a fallible camera step: errno (0 = success) and, on failure, a message for the
/// user naming the camera, the device and what to do.
struct CameraResult {
  int error = 0;
  std::string message;
  bool ok() const { return error == 0; }
};

/// One dequeued frame, still in the driver's buffer: valid until requeue(). Plain value type.
struct CapturedFrame {
  int buffer = -1;  ///< Driver buffer index.
  const std::uint8_t* data = nullptr;
  std::size_t bytesUsed = 0;
  std::int64_t timestampNs = 0;  ///< CLOCK_MONOTONIC, ns: the kernel's buffer timestamp.
  std::uint32_t sequence = 0;    ///< The driver's frame sequence number.
  std::uint32_t lostBefore = 0;  ///< Frames the driver dropped just before this one.
  bool corrupted = false;        ///< V4L2_BUF_FLAG_ERROR: requeue and drop it.
};

/// What dequeue() found.
enum class DequeueStatus {
  Frame,   ///< A frame was dequeued.
  Again,   ///< No buffer is ready (EAGAIN): poll, then try again.
  Lost,    ///< The device vanished (ENODEV: unplugged): close and reopen it.
  Failed,  ///< Another error (errno in lastErrno()).
};

/// What one camera is asked for. Must be valid (the config reader checks each range, naming the
/// key): width, height 16..8192, fps 1..1000, buffers 2..32, format one of pixelFormatFromName's.
struct V4l2CameraSettings {
  std::string device;           ///< /dev/videoN or a stable /dev/v4l/by-id|by-path name.
  std::string format = "GREY";  ///< "GREY" | "Y16" | "YUYV" | "MJPG".
  int width = 1280;
  int height = 720;
  double fps = 30.0;
  int buffers = 4;     ///< mmap buffers.
  int exposureUs = 0;  ///< Manual exposure; 0 = leave the device's.
  int gain = -1;       ///< -1 = leave the device's.
  /// Further V4L2 controls by name ("brightness" = 0, ...), applied in order.
  std::vector<std::pair<std::string, std::int64_t>> controls;

  bool operator==(const V4l2CameraSettings&) const = default;
};

/// How a message names one setting of the camera with `role` ("left", ...; "" for the cameras
/// as a whole) so that the user finds what to edit. `setting` is the setting's own name
/// ("device", "format", "exposure_us", "gain", "controls.NAME", "width x height", "layout"; ""
/// for all of the camera's settings). The device layer knows no config file: the daemon's edge
/// passes one that names the config's keys ("[cameras.left] gain", daemon/options_from_config.h);
/// without one, messages say "left camera setting gain".
using CameraSettingNamer =
    std::function<std::string(const std::string& role, const std::string& setting)>;

/// `namer`'s name of the setting, or the namer-less default.
std::string nameCameraSetting(const CameraSettingNamer& namer, const std::string& role,
                              const std::string& setting);

/// One camera's settings and role.
struct V4l2CameraOptions {
  std::string role = "left";  ///< "left", "right", "stereo", "colour": names it in messages.
  V4l2CameraSettings settings;
  int y16ShiftBits = 8;            ///< Y16 -> 8 bit: value >> this (FrameConverter), 0..8.
  CameraSettingNamer nameSetting;  ///< Empty: the default names.
};

/// One V4L2 capture device, mapped 1:1 onto the kernel calls (libcamera's V4L2VideoDevice
/// style): open() resolves a stable name, checks VIDEO_CAPTURE + STREAMING, negotiates the
/// configured format, size and rate (VIDIOC_S_FMT, S_PARM) against what the device enumerates,
/// sets the configured controls (manual exposure, gain, named controls, range-checked) and
/// maps `buffers` MMAP buffers; start() queues them and streams; dequeue() never blocks (the
/// node is opened O_NONBLOCK: poll fd() for readiness); requeue() hands the buffer back without
/// copying. The policy (retry, pairing, conversion) lives above, in V4l2FrameSource.
/// Timestamps are the kernel's (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC); a driver without monotonic
/// timestamps gets CLOCK_MONOTONIC at dequeue instead, counted in clockFallbacks().
/// The constructor cannot fail; dequeue/requeue allocate nothing. Bound to one thread.
class V4l2Camera {
 public:
  V4l2Camera(V4l2Device& device, V4l2CameraOptions options);
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  /// Opens and configures the device (see the class comment). Errors (with errno): ENOENT (no
  /// such node), EBUSY (another program streams it), EACCES (permissions), ENOTTY (no capture
  /// device), EINVAL (format, size, rate or control not offered; the message lists the offers),
  /// ENOMEM (buffers). On failure the device is closed again.
  CameraResult open();
  /// Queues every buffer and starts streaming (VIDIOC_QBUF, VIDIOC_STREAMON).
  CameraResult start();
  /// Stops streaming, unmaps the buffers and closes; safe in any state (also after ENODEV).
  void close();

  bool isOpen() const { return fd_ >= 0; }
  bool isStreaming() const { return streaming_; }
  /// The open node's fd, to poll for POLLIN (a frame is ready); -1 when closed.
  int fd() const { return fd_; }

  /// Dequeues one ready buffer (VIDIOC_DQBUF, non-blocking). No allocation.
  DequeueStatus dequeue(CapturedFrame& frame);
  /// Gives a dequeued buffer back to the driver (VIDIOC_QBUF). False with lastErrno() on error.
  bool requeue(const CapturedFrame& frame);

  int lastErrno() const { return lastErrno_; }
  /// "left camera /dev/video0" (or "... /dev/v4l/by-id/x -> /dev/video0"), for messages.
  std::string name() const;
  const V4l2CameraOptions& options() const { return options_; }
  const ResolvedDevicePath& path() const { return path_; }
  /// What the device offered at the last open().
  const V4l2DeviceDescription& description() const { return description_; }
  /// The negotiated layout (valid after open()).
  const RawFrameLayout& layout() const { return layout_; }
  /// The negotiated frame rate, fps (the configured one when the driver cannot set rates).
  double fps() const { return fps_; }
  int bufferCount() const { return static_cast<int>(buffers_.size()); }

  std::uint64_t framesDequeued() const { return framesDequeued_; }
  std::uint64_t framesLost() const { return framesLost_; }  ///< Sequence gaps, summed.
  std::uint64_t clockFallbacks() const { return clockFallbacks_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  CameraResult fail(int error, const std::string& message);
  CameraResult openNode();
  CameraResult checkCapabilities();
  CameraResult negotiateFormat();
  CameraResult setFrameRate();
  CameraResult applyControls();
  CameraResult setControl(const std::string& key, std::int64_t value, const std::string& setting);
  std::string settingName(const std::string& setting) const;
  CameraResult mapBuffers();
  std::string asked() const;

  V4l2Device& device_;
  V4l2CameraOptions options_;
  ResolvedDevicePath path_;
  V4l2DeviceDescription description_;
  RawFrameLayout layout_;
  double fps_ = 0.0;
  int fd_ = -1;
  bool streaming_ = false;
  std::vector<Buffer> buffers_;
  int lastErrno_ = 0;
  bool sequenceKnown_ = false;
  std::uint32_t lastSequence_ = 0;
  std::uint64_t framesDequeued_ = 0;
  std::uint64_t framesLost_ = 0;
  std::uint64_t clockFallbacks_ = 0;
};

/// PixelFormat of a format name ("GREY", "Y16", "YUYV", "MJPG"); false when unknown.
bool pixelFormatFromName(const std::string& name, PixelFormat& format);

}  // namespace pipescan::hardware
