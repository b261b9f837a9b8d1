#include "pipescan/hardware/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>

namespace pipescan::hardware {

namespace {

std::uint32_t fourccOf(PixelFormat format) {
  switch (format) {
    case PixelFormat::Grey:
      return V4L2_PIX_FMT_GREY;
    case PixelFormat::Y16:
      return V4L2_PIX_FMT_Y16;
    case PixelFormat::Yuyv:
      return V4L2_PIX_FMT_YUYV;
    case PixelFormat::Mjpg:
      return V4L2_PIX_FMT_MJPEG;
  }
  return 0;
}

std::int64_t monotonicNowNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

std::string errnoText(int error) {
  return std::string(strerrordesc_np(error) ? strerrordesc_np(error) : "unknown error") + " (" +
         (strerrorname_np(error) ? strerrorname_np(error) : std::to_string(error).c_str()) + ")";
}

}  // namespace

bool pixelFormatFromName(const std::string& name, PixelFormat& format) {
  if (name == "GREY" || name == "Y8") {
    format = PixelFormat::Grey;
  } else if (name == "Y16") {
    format = PixelFormat::Y16;
  } else if (name == "YUYV") {
    format = PixelFormat::Yuyv;
  } else if (name == "MJPG" || name == "MJPEG") {
    format = PixelFormat::Mjpg;
  } else {
    return false;
  }
  return true;
}

V4l2Camera::V4l2Camera(V4l2Device& device, V4l2CameraOptions options)
    : device_(device), options_(std::move(options)) {
  path_ = ResolvedDevicePath{options_.settings.device, options_.settings.device};
}

V4l2Camera::~V4l2Camera() {
  close();
}

std::string nameCameraSetting(const CameraSettingNamer& namer, const std::string& role,
                              const std::string& setting) {
  if (namer) return namer(role, setting);
  const std::string camera = role.empty() ? "cameras" : role + " camera";
  return setting.empty() ? camera + " settings" : camera + " setting " + setting;
}

std::string V4l2Camera::settingName(const std::string& setting) const {
  return nameCameraSetting(options_.nameSetting, options_.role, setting);
}

std::string V4l2Camera::name() const {
  return options_.role + " camera " + path_.describe();
}

std::string V4l2Camera::asked() const {
  const V4l2CameraSettings& settings = options_.settings;
  return settings.format + " " + std::to_string(settings.width) + "x" +
         std::to_string(settings.height) + "@" + formatFps(settings.fps);
}

CameraResult V4l2Camera::fail(int error, const std::string& message) {
  lastErrno_ = error;
  close();
  return CameraResult{error, message};
}

CameraResult V4l2Camera::open() {
  close();
  path_ = resolveDevicePath(options_.settings.device);
  CameraResult result = openNode();
  if (!result.ok()) return result;
  for (auto step :
       {&V4l2Camera::checkCapabilities, &V4l2Camera::negotiateFormat, &V4l2Camera::setFrameRate,
        &V4l2Camera::applyControls, &V4l2Camera::mapBuffers}) {
    result = (this->*step)();
    if (!result.ok()) return result;
  }
  sequenceKnown_ = false;
  return {};
}

CameraResult V4l2Camera::openNode() {
  if (options_.settings.device.empty()) {
    return fail(ENOENT, options_.role + " camera: no device configured; set " +
                            settingName("device") + " (see `pipescan devices`)");
  }
  fd_ = device_.open(path_.node, O_RDWR | O_NONBLOCK);
  if (fd_ >= 0) return {};
  const int error = errno;
  fd_ = -1;
  switch (error) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return fail(error, name() + " is not there (" + errnoText(error) +
                             "): check the USB cable and `dmesg`; `pipescan devices` lists the "
                             "cameras found");
    case EBUSY:
      return fail(error, name() +
                             " is busy: another program has it streaming (find it with "
                             "`fuser " +
                             path_.node + "`) and stop it");
    case EACCES:
    case EPERM:
      return fail(error, name() +
                             ": permission denied; run the service in group 'video' "
                             "(SupplementaryGroups=video) or fix the udev rule");
    default:
      return fail(error, name() + ": cannot open: " + errnoText(error));
  }
}

CameraResult V4l2Camera::checkCapabilities() {
  if (!describeV4l2Device(device_, fd_, description_)) {
    const int error = errno == 0 ? ENOTTY : errno;
    return fail(error, name() + " is no V4L2 device (VIDIOC_QUERYCAP: " + errnoText(error) + ")");
  }
  if (!description_.canCapture() || !description_.canStream()) {
    return fail(ENOTTY, name() + " (" + description_.driver + ", '" + description_.card +
                            "') cannot stream video capture: it may be a metadata node (UVC "
                            "cameras have two; use the other) - see `pipescan devices`");
  }
  return {};
}

CameraResult V4l2Camera::negotiateFormat() {
  const V4l2CameraSettings& settings = options_.settings;
  PixelFormat format{};
  if (!pixelFormatFromName(settings.format, format)) {
    return fail(EINVAL, settingName("format") + " = \"" + settings.format +
                            "\" is not supported; use GREY or Y16 (IR), YUYV or MJPG (colour)");
  }
  const std::uint32_t fourcc = fourccOf(format);
  const std::string offers = name() + " offers " + description_.offersSummary() + "; config asks " +
                             asked() + " (" + settingName("") + ")";
  bool offered = false;
  for (const V4l2FormatDescription& entry : description_.formats) {
    if (entry.fourcc != fourcc) continue;
    for (const V4l2FrameSize& size : entry.sizes) {
      if (!size.contains(settings.width, settings.height)) continue;
      offered = offered || (size.fps.empty() && size.maxFps == 0.0) || size.offersFps(settings.fps);
    }
    if (entry.sizes.empty()) offered = true;  // driver cannot enumerate sizes: S_FMT decides
  }
  if (!offered) return fail(EINVAL, offers);

  v4l2_format request{};
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.fmt.pix.width = static_cast<std::uint32_t>(settings.width);
  request.fmt.pix.height = static_cast<std::uint32_t>(settings.height);
  request.fmt.pix.pixelformat = fourcc;
  request.fmt.pix.field = V4L2_FIELD_NONE;
  if (device_.ioctl(fd_, VIDIOC_S_FMT, &request) < 0) {
    const int error = errno;
    if (error == EBUSY) {
      return fail(
          error, name() + " is busy: another program streams from it (`fuser " + path_.node + "`)");
    }
    return fail(error, name() + ": VIDIOC_S_FMT " + asked() + " failed: " + errnoText(error));
  }
  if (request.fmt.pix.pixelformat != fourcc ||
      request.fmt.pix.width != static_cast<std::uint32_t>(settings.width) ||
      request.fmt.pix.height != static_cast<std::uint32_t>(settings.height)) {
    return fail(EINVAL, name() + " set " + fourccName(request.fmt.pix.pixelformat) + " " +
                            std::to_string(request.fmt.pix.width) + "x" +
                            std::to_string(request.fmt.pix.height) + " instead; " + offers);
  }
  layout_.format = format;
  layout_.width = settings.width;
  layout_.height = settings.height;
  const int minimumStride = format == PixelFormat::Grey   ? settings.width
                            : format == PixelFormat::Mjpg ? 0
                                                          : 2 * settings.width;
  layout_.bytesPerLine = std::max(minimumStride, static_cast<int>(request.fmt.pix.bytesperline));
  return {};
}

CameraResult V4l2Camera::setFrameRate() {
  const double wanted = options_.settings.fps;
  fps_ = wanted;
  v4l2_streamparm parameters{};
  parameters.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (device_.ioctl(fd_, VIDIOC_G_PARM, &parameters) < 0 ||
      !(parameters.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    return {};  // the driver has one fixed rate; the format check above matched it
  }
  parameters.parm.capture.timeperframe.numerator = 1000;
  parameters.parm.capture.timeperframe.denominator =
      static_cast<std::uint32_t>(std::lround(wanted * 1000.0));
  if (device_.ioctl(fd_, VIDIOC_S_PARM, &parameters) < 0) {
    const int error = errno;
    return fail(error, name() + ": VIDIOC_S_PARM " + formatFps(wanted) +
                           " fps failed: " + errnoText(error));
  }
  const v4l2_fract& set = parameters.parm.capture.timeperframe;
  const double got =
      set.numerator == 0 ? 0.0 : static_cast<double>(set.denominator) / set.numerator;
  if (std::abs(got - wanted) > 0.01 * wanted) {
    return fail(EINVAL, name() + " runs at " + formatFps(got) + " fps, not the configured " +
                            formatFps(wanted) + "; offers " + description_.offersSummary());
  }
  fps_ = got;
  return {};
}

CameraResult V4l2Camera::setControl(const std::string& key, std::int64_t value,
                                    const std::string& setting) {
  const V4l2ControlDescription* control = description_.findControl(key);
  if (control == nullptr) {
    std::string known;
    for (const V4l2ControlDescription& entry : description_.controls) {
      known += (known.empty() ? "" : ", ") + entry.key;
    }
    return fail(EINVAL, settingName(setting) + ": " + name() + " has no control '" + key +
                            "' (it has: " + (known.empty() ? "none" : known) + ")");
  }
  if (control->readOnly) {
    return fail(EACCES, settingName(setting) + ": control '" + control->key + "' of " + name() +
                            " is read-only");
  }
  const std::int64_t step = control->step > 0 ? control->step : 1;
  if (value < control->minimum || value > control->maximum ||
      (value - control->minimum) % step != 0) {
    return fail(ERANGE, settingName(setting) + " = " + std::to_string(value) +
                            " is out of range for control '" + control->key + "' of " + name() +
                            ": " + std::to_string(control->minimum) + ".." +
                            std::to_string(control->maximum) + " step " + std::to_string(step) +
                            " (default " + std::to_string(control->defaultValue) + ")");
  }
  v4l2_control set{};
  set.id = control->id;
  set.value = static_cast<std::int32_t>(value);
  if (device_.ioctl(fd_, VIDIOC_S_CTRL, &set) < 0) {
    const int error = errno;
    return fail(error, settingName(setting) + ": setting '" + control->key +
                           "' = " + std::to_string(value) + " on " + name() +
                           " failed: " + errnoText(error));
  }
  return {};
}

CameraResult V4l2Camera::applyControls() {
  const V4l2CameraSettings& settings = options_.settings;
  CameraResult result;
  if (settings.exposureUs > 0) {
    // Manual exposure first (auto_exposure = 1, V4L2_EXPOSURE_MANUAL), then the time, whose unit
    // is 100 us (V4L2_CID_EXPOSURE_ABSOLUTE).
    if (description_.findControl("auto_exposure") != nullptr) {
      result = setControl("auto_exposure", V4L2_EXPOSURE_MANUAL, "exposure_us");
      if (!result.ok()) return result;
    }
    result = setControl("exposure_time_absolute", std::max(1, settings.exposureUs / 100),
                        "exposure_us (in 100 us units)");
    if (!result.ok()) return result;
  }
  if (settings.gain >= 0) {
    if (description_.findControl("gain_automatic") != nullptr) {
      result = setControl("gain_automatic", 0, "gain");
      if (!result.ok()) return result;
    }
    result = setControl("gain", settings.gain, "gain");
    if (!result.ok()) return result;
  }
  for (const auto& [key, value] : settings.controls) {
    result = setControl(key, value, "controls." + key);
    if (!result.ok()) return result;
  }
  return {};
}

CameraResult V4l2Camera::mapBuffers() {
  v4l2_requestbuffers request{};
  request.count = static_cast<std::uint32_t>(options_.settings.buffers);
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (device_.ioctl(fd_, VIDIOC_REQBUFS, &request) < 0) {
    const int error = errno;
    return fail(error, name() + ": VIDIOC_REQBUFS " + std::to_string(options_.settings.buffers) +
                           " mmap buffers failed: " + errnoText(error));
  }
  if (request.count < 2) {
    return fail(ENOMEM, name() + " granted " + std::to_string(request.count) +
                            " buffers; streaming needs at least 2");
  }
  buffers_.reserve(request.count);
  for (std::uint32_t index = 0; index < request.count; ++index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    if (device_.ioctl(fd_, VIDIOC_QUERYBUF, &buffer) < 0) {
      const int error = errno;
      return fail(error, name() + ": VIDIOC_QUERYBUF failed: " + errnoText(error));
    }
    void* start =
        device_.mmap(buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buffer.m.offset);
    if (start == MAP_FAILED) {
      const int error = errno;
      return fail(error, name() + ": mmap of buffer " + std::to_string(index) +
                             " failed: " + errnoText(error));
    }
    buffers_.push_back(Buffer{start, buffer.length});
  }
  return {};
}

CameraResult V4l2Camera::start() {
  if (fd_ < 0) return CameraResult{EBADF, name() + " is not open"};
  for (std::size_t index = 0; index < buffers_.size(); ++index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = static_cast<std::uint32_t>(index);
    if (device_.ioctl(fd_, VIDIOC_QBUF, &buffer) < 0) {
      const int error = errno;
      return fail(error, name() + ": VIDIOC_QBUF failed: " + errnoText(error));
    }
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (device_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0) {
    const int error = errno;
    return fail(error, name() + ": VIDIOC_STREAMON failed: " + errnoText(error) +
                           (error == ENOSPC ? " (USB bandwidth: put the cameras on separate "
                                              "ports or lower the rate)"
                                            : ""));
  }
  streaming_ = true;
  sequenceKnown_ = false;
  return {};
}

void V4l2Camera::close() {
  if (fd_ < 0) return;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    device_.ioctl(fd_, VIDIOC_STREAMOFF, &type);  // fails after an unplug; nothing to do then
    streaming_ = false;
  }
  for (const Buffer& buffer : buffers_) device_.munmap(buffer.start, buffer.length);
  buffers_.clear();
  v4l2_requestbuffers release{};
  release.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  release.memory = V4L2_MEMORY_MMAP;
  device_.ioctl(fd_, VIDIOC_REQBUFS, &release);
  device_.close(fd_);
  fd_ = -1;
}

DequeueStatus V4l2Camera::dequeue(CapturedFrame& frame) {
  v4l2_buffer buffer{};
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  if (device_.ioctl(fd_, VIDIOC_DQBUF, &buffer) < 0) {
    lastErrno_ = errno;
    if (lastErrno_ == EAGAIN) return DequeueStatus::Again;
    if (lastErrno_ == ENODEV) return DequeueStatus::Lost;
    return DequeueStatus::Failed;
  }
  if (buffer.index >= buffers_.size()) {
    lastErrno_ = EIO;
    return DequeueStatus::Failed;
  }
  frame.buffer = static_cast<int>(buffer.index);
  frame.data = static_cast<const std::uint8_t*>(buffers_[buffer.index].start);
  frame.bytesUsed = std::min<std::size_t>(buffer.bytesused, buffers_[buffer.index].length);
  frame.sequence = buffer.sequence;
  frame.corrupted = (buffer.flags & V4L2_BUF_FLAG_ERROR) != 0;
  if ((buffer.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    frame.timestampNs = static_cast<std::int64_t>(buffer.timestamp.tv_sec) * 1'000'000'000 +
                        static_cast<std::int64_t>(buffer.timestamp.tv_usec) * 1000;
  } else {
    frame.timestampNs = monotonicNowNs();
    ++clockFallbacks_;
  }
  frame.lostBefore = sequenceKnown_ ? buffer.sequence - lastSequence_ - 1 : 0;
  if (sequenceKnown_ && buffer.sequence <= lastSequence_) frame.lostBefore = 0;  // restarted
  framesLost_ += frame.lostBefore;
  lastSequence_ = buffer.sequence;
  sequenceKnown_ = true;
  ++framesDequeued_;
  return DequeueStatus::Frame;
}

bool V4l2Camera::requeue(const CapturedFrame& frame) {
  v4l2_buffer buffer{};
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  buffer.index = static_cast<std::uint32_t>(frame.buffer);
  if (device_.ioctl(fd_, VIDIOC_QBUF, &buffer) < 0) {
    lastErrno_ = errno;
    return false;
  }
  return true;
}

}  // namespace pipescan::hardware
