#include "emulated_v4l2.h"

#include <fcntl.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace pipescan::hardware::testing {

namespace {

constexpr std::int64_t kOffsetStride = 1 << 24;  // mmap offset of buffer i: i * stride

int bytesPerPixel(std::uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
      return 1;
    case V4L2_PIX_FMT_Y16:
    case V4L2_PIX_FMT_YUYV:
      return 2;
    default:
      return 0;
  }
}

void copyName(__u8* into, std::size_t capacity, const std::string& text) {
  std::memset(into, 0, capacity);
  std::memcpy(into, text.data(), std::min(capacity - 1, text.size()));
}

int fail(int error) {
  errno = error;
  return -1;
}

}  // namespace

EmulatedCameraSpec irCameraSpec(int width, int height) {
  EmulatedCameraSpec spec;
  spec.card = "Emulated IR Camera";
  spec.formats = {
      {V4L2_PIX_FMT_GREY, "8-bit Greyscale", {{width, height, {60, 30}}, {640, 480, {30}}}},
      {V4L2_PIX_FMT_Y16, "16-bit Greyscale", {{width, height, {30}}}},
  };
  spec.controls = {
      {V4L2_CID_BRIGHTNESS, "Brightness", V4L2_CTRL_TYPE_INTEGER, -64, 64, 1, 0, {}, false},
      {V4L2_CID_EXPOSURE_AUTO,
       "Auto Exposure",
       V4L2_CTRL_TYPE_MENU,
       0,
       3,
       1,
       3,
       {"", "Manual Mode", "", "Aperture Priority Mode"},
       false},
      {V4L2_CID_EXPOSURE_ABSOLUTE,
       "Exposure Time, Absolute",
       V4L2_CTRL_TYPE_INTEGER,
       1,
       5000,
       1,
       166,
       {},
       false},
      {V4L2_CID_GAIN, "Gain", V4L2_CTRL_TYPE_INTEGER, 0, 255, 1, 32, {}, false},
  };
  return spec;
}

EmulatedCameraSpec colourCameraSpec() {
  EmulatedCameraSpec spec;
  spec.card = "Emulated Colour Camera";
  spec.formats = {
      {V4L2_PIX_FMT_YUYV, "YUYV 4:2:2", {{640, 480, {30}}, {960, 540, {30}}}},
      {V4L2_PIX_FMT_MJPEG, "Motion-JPEG", {{1280, 720, {30}}, {960, 540, {30}}}},
  };
  spec.controls = {
      {V4L2_CID_BRIGHTNESS, "Brightness", V4L2_CTRL_TYPE_INTEGER, 0, 255, 1, 128, {}, false},
      {V4L2_CID_AUTO_WHITE_BALANCE,
       "White Balance, Automatic",
       V4L2_CTRL_TYPE_BOOLEAN,
       0,
       1,
       1,
       1,
       {},
       false},
      {V4L2_CID_POWER_LINE_FREQUENCY,
       "Power Line Frequency",
       V4L2_CTRL_TYPE_MENU,
       0,
       2,
       1,
       1,
       {"Disabled", "50 Hz", "60 Hz"},
       false},
      {V4L2_CID_PRIVACY, "Privacy", V4L2_CTRL_TYPE_BOOLEAN, 0, 1, 1, 0, {}, true},
  };
  return spec;
}

// ---- EmulatedCamera -------------------------------------------------------------------------

void EmulatedCamera::reset() {
  instance_ = std::make_shared<Instance>();
  const EmulatedFormat& first = spec_.formats.front();
  instance_->format.pixelformat = first.fourcc;
  instance_->format.width = static_cast<std::uint32_t>(first.sizes.front().width);
  instance_->format.height = static_cast<std::uint32_t>(first.sizes.front().height);
  instance_->format.bytesperline =
      instance_->format.width * static_cast<std::uint32_t>(bytesPerPixel(first.fourcc));
  for (const EmulatedControl& control : spec_.controls) {
    instance_->controls[control.id] = control.defaultValue;
  }
}

void EmulatedCamera::unplug() {
  plugged_ = false;
  instance_->alive = false;
}

void EmulatedCamera::replug() {
  plugged_ = true;
  reset();
}

bool EmulatedCamera::deliver(const std::uint8_t* bytes, std::size_t size,
                             std::int64_t timestampNs) {
  Instance& device = *instance_;
  if (!device.alive || !device.streaming) return false;
  const std::uint32_t sequence = device.sequence++;
  if (device.queued.empty()) return false;  // no buffer: the frame is lost, sequence moves on
  const int index = device.queued.front();
  device.queued.erase(device.queued.begin());
  Buffer& buffer = device.buffers[static_cast<std::size_t>(index)];
  const std::size_t used = std::min(size, buffer.memory.size());
  std::memcpy(buffer.memory.data(), bytes, used);
  buffer.bytesUsed = static_cast<std::uint32_t>(used);
  buffer.sequence = sequence;
  buffer.timestampNs = timestampNs;
  buffer.flags = (spec_.monotonicTimestamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
                                            : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN) |
                 V4L2_BUF_FLAG_TSTAMP_SRC_SOE | (corruptNext_ ? V4L2_BUF_FLAG_ERROR : 0u);
  corruptNext_ = false;
  buffer.queued = false;
  buffer.done = true;
  device.done.push_back(index);
  return true;
}

bool EmulatedCamera::streaming() const {
  return instance_->streaming;
}
int EmulatedCamera::queuedBuffers() const {
  return static_cast<int>(instance_->queued.size());
}
int EmulatedCamera::doneBuffers() const {
  return static_cast<int>(instance_->done.size());
}
int EmulatedCamera::bufferCount() const {
  return static_cast<int>(instance_->buffers.size());
}
v4l2_pix_format EmulatedCamera::format() const {
  return instance_->format;
}
double EmulatedCamera::fps() const {
  return static_cast<double>(instance_->timePerFrame.denominator) /
         instance_->timePerFrame.numerator;
}
std::int64_t EmulatedCamera::control(std::uint32_t id) const {
  const auto found = instance_->controls.find(id);
  return found == instance_->controls.end() ? -1 : found->second;
}
std::uint32_t EmulatedCamera::sequence() const {
  return instance_->sequence;
}

// ---- EmulatedV4l2 ---------------------------------------------------------------------------

EmulatedCamera& EmulatedV4l2::add(const std::string& path, EmulatedCameraSpec spec) {
  auto camera = std::make_unique<EmulatedCamera>();
  camera->path_ = path;
  camera->spec_ = std::move(spec);
  camera->reset();
  EmulatedCamera& reference = *camera;
  cameras_[path] = std::move(camera);
  return reference;
}

EmulatedCamera& EmulatedV4l2::camera(const std::string& path) {
  return *cameras_.at(path);
}

int EmulatedV4l2::mappedBuffers() const {
  int mapped = 0;
  for (const auto& [path, camera] : cameras_) {
    for (const auto& buffer : camera->instance_->buffers) mapped += buffer.mapped ? 1 : 0;
  }
  return mapped;
}

int EmulatedV4l2::open(const std::string& path, int flags) {
  const auto found = cameras_.find(path);
  if (found == cameras_.end() || !found->second->plugged_) return fail(ENOENT);
  EmulatedCamera& camera = *found->second;
  if (camera.openError_ != 0) return fail(camera.openError_);
  ++camera.opens_;
  const int fd = nextFd_++;
  fds_[fd] = Open{&camera, camera.instance_, (flags & O_NONBLOCK) != 0};
  return fd;
}

int EmulatedV4l2::close(int fd) {
  const auto found = fds_.find(fd);
  if (found == fds_.end()) return fail(EBADF);
  EmulatedCamera::Instance& device = *found->second.instance;
  if (device.owner == fd) {
    device.streaming = false;
    device.owner = -1;
    bool mapped = false;
    for (const auto& buffer : device.buffers) mapped = mapped || buffer.mapped;
    if (!mapped) device.buffers.clear();
    device.queued.clear();
    device.done.clear();
  }
  fds_.erase(found);
  return 0;
}

void* EmulatedV4l2::mmap(std::size_t length, int, int, int fd, std::int64_t offset) {
  const auto found = fds_.find(fd);
  if (found == fds_.end()) {
    errno = EBADF;
    return MAP_FAILED;
  }
  EmulatedCamera::Instance& device = *found->second.instance;
  if (!device.alive) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  const std::int64_t index = offset / kOffsetStride;
  if (offset % kOffsetStride != 0 || index < 0 ||
      index >= static_cast<std::int64_t>(device.buffers.size()) ||
      length > device.buffers[static_cast<std::size_t>(index)].memory.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  auto& buffer = device.buffers[static_cast<std::size_t>(index)];
  buffer.mapped = true;
  return buffer.memory.data();
}

int EmulatedV4l2::munmap(void* address, std::size_t) {
  for (auto& [path, camera] : cameras_) {
    (void)path;
    for (auto& buffer : camera->instance_->buffers) {
      if (buffer.memory.data() == address) {
        buffer.mapped = false;
        return 0;
      }
    }
  }
  // A mapping of a replaced (unplugged) instance: its memory lives in the fds' old instance
  // and goes with it; nothing to track.
  return 0;
}

bool EmulatedV4l2::anyReady(struct pollfd* fds, nfds_t count) {
  bool ready = false;
  for (nfds_t i = 0; i < count; ++i) {
    fds[i].revents = 0;
    const auto found = fds_.find(fds[i].fd);
    if (found == fds_.end()) {
      fds[i].revents = POLLNVAL;
      ready = true;
      continue;
    }
    const EmulatedCamera::Instance& device = *found->second.instance;
    if (!device.alive) {
      fds[i].revents = POLLERR | POLLHUP;
      ready = true;
    } else if (!device.done.empty()) {
      fds[i].revents = static_cast<short>(fds[i].events & (POLLIN | POLLRDNORM));
      ready = ready || fds[i].revents != 0;
    }
  }
  return ready;
}

int EmulatedV4l2::poll(struct pollfd* fds, nfds_t count, int) {
  if (!anyReady(fds, count)) {
    for (nfds_t i = 0; i < count; ++i) {
      const auto found = fds_.find(fds[i].fd);
      if (found != fds_.end() && found->second.camera->onIdle) found->second.camera->onIdle();
    }
    if (!anyReady(fds, count)) return 0;  // emulated time: the timeout passes at once
  }
  int ready = 0;
  for (nfds_t i = 0; i < count; ++i) ready += fds[i].revents != 0 ? 1 : 0;
  return ready;
}

int EmulatedV4l2::ioctl(int fd, unsigned long request, void* argument) {
  const auto found = fds_.find(fd);
  if (found == fds_.end()) return fail(EBADF);
  if (!found->second.instance->alive) return fail(ENODEV);
  return handle(found->second, request, argument);
}

int EmulatedV4l2::handle(Open& open, unsigned long request, void* argument) {
  EmulatedCamera& camera = *open.camera;
  const EmulatedCameraSpec& spec = camera.spec_;
  EmulatedCamera::Instance& device = *open.instance;
  const int fd = [&] {
    for (const auto& [key, value] : fds_) {
      if (&value == &open) return key;
    }
    return -1;
  }();
  const bool capture = (spec.capabilities & V4L2_CAP_VIDEO_CAPTURE) != 0;
  const auto findFormat = [&](std::uint32_t fourcc) -> const EmulatedFormat* {
    for (const EmulatedFormat& format : spec.formats) {
      if (format.fourcc == fourcc) return &format;
    }
    return nullptr;
  };
  const auto findControl = [&](std::uint32_t id) -> const EmulatedControl* {
    for (const EmulatedControl& control : spec.controls) {
      if (control.id == id) return &control;
    }
    return nullptr;
  };
  const auto negotiate = [&](v4l2_pix_format& pix) {
    const EmulatedFormat* format = findFormat(pix.pixelformat);
    if (format == nullptr) format = &spec.formats.front();  // drivers pick one they have
    const EmulatedFrameSize* best = &format->sizes.front();
    long bestDistance = -1;
    for (const EmulatedFrameSize& size : format->sizes) {
      const long distance = std::labs(size.width - static_cast<long>(pix.width)) +
                            std::labs(size.height - static_cast<long>(pix.height));
      if (bestDistance < 0 || distance < bestDistance) {
        best = &size;
        bestDistance = distance;
      }
    }
    pix.pixelformat = format->fourcc;
    pix.width = static_cast<std::uint32_t>(best->width);
    pix.height = static_cast<std::uint32_t>(best->height);
    pix.field = V4L2_FIELD_NONE;
    pix.bytesperline = pix.width * static_cast<std::uint32_t>(bytesPerPixel(format->fourcc));
    pix.sizeimage =
        pix.bytesperline != 0 ? pix.bytesperline * pix.height : pix.width * pix.height * 2;
  };

  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto& cap = *static_cast<v4l2_capability*>(argument);
      cap = v4l2_capability{};
      copyName(cap.driver, sizeof(cap.driver), spec.driver);
      copyName(cap.card, sizeof(cap.card), spec.card);
      copyName(cap.bus_info, sizeof(cap.bus_info), spec.busInfo);
      cap.version = 0x060100;
      cap.device_caps = spec.capabilities;
      cap.capabilities = spec.capabilities | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto& desc = *static_cast<v4l2_fmtdesc*>(argument);
      if (!capture || desc.type != V4L2_BUF_TYPE_VIDEO_CAPTURE ||
          desc.index >= spec.formats.size()) {
        return fail(EINVAL);
      }
      const EmulatedFormat& format = spec.formats[desc.index];
      desc.pixelformat = format.fourcc;
      desc.flags = format.fourcc == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      copyName(desc.description, sizeof(desc.description), format.description);
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto& size = *static_cast<v4l2_frmsizeenum*>(argument);
      const EmulatedFormat* format = findFormat(size.pixel_format);
      if (format == nullptr || size.index >= format->sizes.size()) return fail(EINVAL);
      size.type = V4L2_FRMSIZE_TYPE_DISCRETE;
      size.discrete.width = static_cast<std::uint32_t>(format->sizes[size.index].width);
      size.discrete.height = static_cast<std::uint32_t>(format->sizes[size.index].height);
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto& interval = *static_cast<v4l2_frmivalenum*>(argument);
      const EmulatedFormat* format = findFormat(interval.pixel_format);
      if (format == nullptr) return fail(EINVAL);
      for (const EmulatedFrameSize& size : format->sizes) {
        if (size.width != static_cast<int>(interval.width) ||
            size.height != static_cast<int>(interval.height)) {
          continue;
        }
        if (interval.index >= size.fps.size()) return fail(EINVAL);
        interval.type = V4L2_FRMIVAL_TYPE_DISCRETE;
        interval.discrete.numerator = 1000;
        interval.discrete.denominator =
            static_cast<std::uint32_t>(std::lround(size.fps[interval.index] * 1000.0));
        return 0;
      }
      return fail(EINVAL);
    }
    case VIDIOC_G_FMT: {
      auto& format = *static_cast<v4l2_format*>(argument);
      if (format.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      format.fmt.pix = device.format;
      return 0;
    }
    case VIDIOC_TRY_FMT:
    case VIDIOC_S_FMT: {
      auto& format = *static_cast<v4l2_format*>(argument);
      if (format.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || !capture) return fail(EINVAL);
      negotiate(format.fmt.pix);
      if (request == VIDIOC_S_FMT) {
        if (device.owner >= 0 && !device.buffers.empty()) return fail(EBUSY);
        device.format = format.fmt.pix;
      }
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto& parameters = *static_cast<v4l2_streamparm*>(argument);
      if (parameters.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (request == VIDIOC_S_PARM && spec.settableFrameRate) {
        const v4l2_fract asked = parameters.parm.capture.timeperframe;
        const double wanted =
            asked.numerator == 0 ? 30.0 : static_cast<double>(asked.denominator) / asked.numerator;
        double best = 0.0;
        if (const EmulatedFormat* format = findFormat(device.format.pixelformat)) {
          for (const EmulatedFrameSize& size : format->sizes) {
            if (size.width != static_cast<int>(device.format.width) ||
                size.height != static_cast<int>(device.format.height)) {
              continue;
            }
            for (double fps : size.fps) {
              if (best == 0.0 || std::abs(fps - wanted) < std::abs(best - wanted)) best = fps;
            }
          }
        }
        if (best > 0.0) {
          device.timePerFrame = {1000, static_cast<std::uint32_t>(std::lround(best * 1000.0))};
        }
      }
      parameters.parm.capture = v4l2_captureparm{};
      parameters.parm.capture.capability = spec.settableFrameRate ? V4L2_CAP_TIMEPERFRAME : 0;
      parameters.parm.capture.timeperframe = device.timePerFrame;
      return 0;
    }
    case VIDIOC_QUERYCTRL: {
      auto& query = *static_cast<v4l2_queryctrl*>(argument);
      const EmulatedControl* control = nullptr;
      if (query.id & V4L2_CTRL_FLAG_NEXT_CTRL) {
        const std::uint32_t after =
            query.id & ~(V4L2_CTRL_FLAG_NEXT_CTRL | V4L2_CTRL_FLAG_NEXT_COMPOUND);
        for (const EmulatedControl& candidate : spec.controls) {
          if (candidate.id > after && (control == nullptr || candidate.id < control->id)) {
            control = &candidate;
          }
        }
      } else {
        control = findControl(query.id);
      }
      if (control == nullptr) return fail(EINVAL);
      query = v4l2_queryctrl{};
      query.id = control->id;
      query.type = control->type;
      copyName(query.name, sizeof(query.name), control->name);
      query.minimum = static_cast<std::int32_t>(control->minimum);
      query.maximum = static_cast<std::int32_t>(control->maximum);
      query.step = static_cast<std::int32_t>(control->step);
      query.default_value = static_cast<std::int32_t>(control->defaultValue);
      query.flags = control->readOnly ? V4L2_CTRL_FLAG_READ_ONLY : 0;
      return 0;
    }
    case VIDIOC_QUERYMENU: {
      auto& menu = *static_cast<v4l2_querymenu*>(argument);
      const EmulatedControl* control = findControl(menu.id);
      if (control == nullptr || menu.index >= control->menu.size() ||
          control->menu[menu.index].empty()) {
        return fail(EINVAL);
      }
      copyName(menu.name, sizeof(menu.name), control->menu[menu.index]);
      return 0;
    }
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto& value = *static_cast<v4l2_control*>(argument);
      const EmulatedControl* control = findControl(value.id);
      if (control == nullptr) return fail(EINVAL);
      if (request == VIDIOC_G_CTRL) {
        value.value = static_cast<std::int32_t>(device.controls[value.id]);
        return 0;
      }
      if (control->readOnly) return fail(EACCES);
      if (value.value < control->minimum || value.value > control->maximum) return fail(ERANGE);
      if (control->type == V4L2_CTRL_TYPE_MENU &&
          (static_cast<std::size_t>(value.value) >= control->menu.size() ||
           control->menu[static_cast<std::size_t>(value.value)].empty())) {
        return fail(EINVAL);
      }
      device.controls[value.id] = value.value;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto& request_ = *static_cast<v4l2_requestbuffers*>(argument);
      if (request_.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || request_.memory != V4L2_MEMORY_MMAP) {
        return fail(EINVAL);
      }
      if (device.owner >= 0 && device.owner != fd) return fail(EBUSY);
      if (device.streaming) return fail(EBUSY);
      for (const auto& buffer : device.buffers) {
        if (buffer.mapped && request_.count != 0) return fail(EBUSY);
      }
      device.queued.clear();
      device.done.clear();
      if (request_.count == 0) {
        device.buffers.clear();
        device.owner = -1;
        return 0;
      }
      request_.count = std::clamp<std::uint32_t>(request_.count, 2, 8);
      device.buffers.assign(request_.count, EmulatedCamera::Buffer{});
      for (auto& buffer : device.buffers) buffer.memory.assign(device.format.sizeimage, 0);
      device.owner = fd;
      return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF: {
      auto& buffer = *static_cast<v4l2_buffer*>(argument);
      if (buffer.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buffer.memory != V4L2_MEMORY_MMAP ||
          buffer.index >= device.buffers.size() || device.owner != fd) {
        return fail(EINVAL);
      }
      auto& state = device.buffers[buffer.index];
      if (request == VIDIOC_QUERYBUF) {
        buffer.length = static_cast<std::uint32_t>(state.memory.size());
        buffer.m.offset = static_cast<std::uint32_t>(buffer.index * kOffsetStride);
        buffer.flags =
            (state.queued ? V4L2_BUF_FLAG_QUEUED : 0u) | (state.done ? V4L2_BUF_FLAG_DONE : 0u);
        return 0;
      }
      if (state.queued || state.done) return fail(EINVAL);
      state.queued = true;
      device.queued.push_back(static_cast<int>(buffer.index));
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto& buffer = *static_cast<v4l2_buffer*>(argument);
      if (device.owner != fd) return fail(EINVAL);
      if (device.done.empty()) return fail(EAGAIN);  // blocking mode is not emulated
      const int index = device.done.front();
      device.done.erase(device.done.begin());
      auto& state = device.buffers[static_cast<std::size_t>(index)];
      state.done = false;
      buffer.index = static_cast<std::uint32_t>(index);
      buffer.bytesused = state.bytesUsed;
      buffer.flags = state.flags;
      buffer.field = V4L2_FIELD_NONE;
      buffer.sequence = state.sequence;
      buffer.timestamp.tv_sec = static_cast<time_t>(state.timestampNs / 1'000'000'000);
      buffer.timestamp.tv_usec =
          static_cast<suseconds_t>((state.timestampNs % 1'000'000'000) / 1000);
      buffer.length = static_cast<std::uint32_t>(state.memory.size());
      return 0;
    }
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      if (*static_cast<int*>(argument) != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (device.owner != fd) return fail(device.owner < 0 ? EINVAL : EBUSY);
      if (request == VIDIOC_STREAMON) {
        if (device.buffers.empty()) return fail(EINVAL);
        if (!device.streaming) device.sequence = 0;
        device.streaming = true;
        return 0;
      }
      device.streaming = false;
      for (auto& state : device.buffers) state.queued = state.done = false;
      device.queued.clear();
      device.done.clear();
      return 0;
    }
    default:
      return fail(ENOTTY);
  }
}

}  // namespace pipescan::hardware::testing
