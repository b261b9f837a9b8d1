#include "pipescan/hardware/v4l2_description.h"

#include <linux/videodev2.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace pipescan::hardware {

namespace {

std::string fixedString(const __u8* text, std::size_t capacity) {
  const char* chars = reinterpret_cast<const char*>(text);
  return std::string(chars, strnlen(chars, capacity));
}

double fpsOf(const v4l2_fract& interval) {
  return interval.numerator == 0 ? 0.0
                                 : static_cast<double>(interval.denominator) / interval.numerator;
}

void enumerateIntervals(V4l2Device& device, int fd, std::uint32_t fourcc, V4l2FrameSize& size) {
  for (std::uint32_t index = 0; index < 256; ++index) {
    v4l2_frmivalenum interval{};
    interval.index = index;
    interval.pixel_format = fourcc;
    interval.width = static_cast<std::uint32_t>(size.width);
    interval.height = static_cast<std::uint32_t>(size.height);
    if (device.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &interval) < 0) break;
    if (interval.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      size.fps.push_back(fpsOf(interval.discrete));
    } else {
      size.minFps = fpsOf(interval.stepwise.max);  // the longest interval is the slowest rate
      size.maxFps = fpsOf(interval.stepwise.min);
      break;
    }
  }
  std::sort(size.fps.rbegin(), size.fps.rend());
}

void enumerateSizes(V4l2Device& device, int fd, V4l2FormatDescription& format) {
  for (std::uint32_t index = 0; index < 256; ++index) {
    v4l2_frmsizeenum frameSize{};
    frameSize.index = index;
    frameSize.pixel_format = format.fourcc;
    if (device.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &frameSize) < 0) break;
    V4l2FrameSize size;
    if (frameSize.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      size.width = static_cast<int>(frameSize.discrete.width);
      size.height = static_cast<int>(frameSize.discrete.height);
    } else {
      size.width = static_cast<int>(frameSize.stepwise.min_width);
      size.height = static_cast<int>(frameSize.stepwise.min_height);
      size.maxWidth = static_cast<int>(frameSize.stepwise.max_width);
      size.maxHeight = static_cast<int>(frameSize.stepwise.max_height);
      size.stepWidth = std::max(1, static_cast<int>(frameSize.stepwise.step_width));
      size.stepHeight = std::max(1, static_cast<int>(frameSize.stepwise.step_height));
    }
    enumerateIntervals(device, fd, format.fourcc, size);
    format.sizes.push_back(size);
    if (frameSize.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;
  }
}

void enumerateControls(V4l2Device& device, int fd, std::vector<V4l2ControlDescription>& out) {
  std::uint32_t next = V4L2_CTRL_FLAG_NEXT_CTRL;
  for (int guard = 0; guard < 1024; ++guard) {
    v4l2_queryctrl query{};
    query.id = next;
    if (device.ioctl(fd, VIDIOC_QUERYCTRL, &query) < 0) break;
    next = query.id | V4L2_CTRL_FLAG_NEXT_CTRL;
    if ((query.flags & V4L2_CTRL_FLAG_DISABLED) || query.type == V4L2_CTRL_TYPE_CTRL_CLASS) {
      continue;
    }
    V4l2ControlDescription control;
    control.id = query.id;
    control.name = fixedString(query.name, sizeof(query.name));
    control.key = controlKey(control.name);
    control.type = query.type;
    control.minimum = query.minimum;
    control.maximum = query.maximum;
    control.step = query.step;
    control.defaultValue = query.default_value;
    control.readOnly = (query.flags & V4L2_CTRL_FLAG_READ_ONLY) != 0;
    control.inactive = (query.flags & V4L2_CTRL_FLAG_INACTIVE) != 0;
    if (query.type == V4L2_CTRL_TYPE_MENU || query.type == V4L2_CTRL_TYPE_INTEGER_MENU) {
      for (std::int64_t item = query.minimum; item <= query.maximum && item < 64; ++item) {
        v4l2_querymenu menu{};
        menu.id = query.id;
        menu.index = static_cast<std::uint32_t>(item);
        if (device.ioctl(fd, VIDIOC_QUERYMENU, &menu) < 0) continue;
        control.menu.emplace_back(item, query.type == V4L2_CTRL_TYPE_MENU
                                            ? fixedString(menu.name, sizeof(menu.name))
                                            : std::to_string(menu.value));
      }
    }
    v4l2_control current{};
    current.id = query.id;
    if (query.type != V4L2_CTRL_TYPE_BUTTON && device.ioctl(fd, VIDIOC_G_CTRL, &current) == 0) {
      control.value = current.value;
      control.valueKnown = true;
    }
    out.push_back(std::move(control));
  }
}

}  // namespace

std::string fourccName(std::uint32_t fourcc) {
  std::string name;
  for (int shift = 0; shift < 32; shift += 8) {
    const char c = static_cast<char>((fourcc >> shift) & 0xff);
    name += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  while (!name.empty() && name.back() == ' ') name.pop_back();
  return name;
}

std::uint32_t fourccFromName(const std::string& name) {
  if (name.empty() || name.size() > 4) return 0;
  std::uint32_t fourcc = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const unsigned char c = i < name.size() ? static_cast<unsigned char>(name[i]) : ' ';
    fourcc |= static_cast<std::uint32_t>(c) << (8 * i);
  }
  return fourcc;
}

bool V4l2FrameSize::contains(int w, int h) const {
  if (maxWidth == 0) return w == width && h == height;
  return w >= width && w <= maxWidth && h >= height && h <= maxHeight &&
         (w - width) % stepWidth == 0 && (h - height) % stepHeight == 0;
}

bool V4l2FrameSize::offersFps(double rate) const {
  for (double offered : fps) {
    if (std::abs(offered - rate) <= 0.005 * rate) return true;
  }
  return fps.empty() && maxFps > 0.0 && rate >= minFps * 0.995 && rate <= maxFps * 1.005;
}

std::string formatFps(double fps) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", fps);
  std::string result(text);
  while (result.back() == '0') result.pop_back();
  if (result.back() == '.') result.pop_back();
  return result;
}

std::string V4l2ControlDescription::typeName() const {
  switch (type) {
    case V4L2_CTRL_TYPE_INTEGER:
      return "int";
    case V4L2_CTRL_TYPE_BOOLEAN:
      return "bool";
    case V4L2_CTRL_TYPE_MENU:
      return "menu";
    case V4L2_CTRL_TYPE_INTEGER_MENU:
      return "intmenu";
    case V4L2_CTRL_TYPE_BUTTON:
      return "button";
    case V4L2_CTRL_TYPE_INTEGER64:
      return "int64";
    case V4L2_CTRL_TYPE_BITMASK:
      return "bitmask";
    case V4L2_CTRL_TYPE_STRING:
      return "string";
    default:
      return "type " + std::to_string(type);
  }
}

bool V4l2DeviceDescription::canCapture() const {
  return (capabilities & V4L2_CAP_VIDEO_CAPTURE) != 0;
}

bool V4l2DeviceDescription::canStream() const {
  return (capabilities & V4L2_CAP_STREAMING) != 0;
}

std::string V4l2DeviceDescription::offersSummary() const {
  std::string summary;
  for (const V4l2FormatDescription& format : formats) {
    for (const V4l2FrameSize& size : format.sizes) {
      if (!summary.empty()) summary += ", ";
      summary += fourccName(format.fourcc) + " " + std::to_string(size.width) + "x" +
                 std::to_string(size.height);
      if (size.maxWidth != 0) {
        summary += ".." + std::to_string(size.maxWidth) + "x" + std::to_string(size.maxHeight);
      }
      std::string rates;
      for (double fps : size.fps) rates += (rates.empty() ? "@" : "/") + formatFps(fps);
      if (size.fps.empty() && size.maxFps > 0.0) {
        rates = "@" + formatFps(size.minFps) + ".." + formatFps(size.maxFps);
      }
      summary += rates;
    }
    if (format.sizes.empty()) {
      if (!summary.empty()) summary += ", ";
      summary += fourccName(format.fourcc) + " (sizes not listed)";
    }
  }
  return summary.empty() ? "no capture formats" : summary;
}

const V4l2ControlDescription* V4l2DeviceDescription::findControl(const std::string& name) const {
  const std::string key = controlKey(name);
  for (const V4l2ControlDescription& control : controls) {
    if (control.key == key) return &control;
  }
  return nullptr;
}

std::string controlKey(const std::string& name) {
  std::string key;
  bool separator = false;
  for (const char c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      if (separator && !key.empty()) key += '_';
      key += static_cast<char>(std::tolower(u));
      separator = false;
    } else {
      separator = true;
    }
  }
  return key;
}

bool describeV4l2Device(V4l2Device& device, int fd, V4l2DeviceDescription& description) {
  v4l2_capability capability{};
  if (device.ioctl(fd, VIDIOC_QUERYCAP, &capability) < 0) return false;
  description = V4l2DeviceDescription{};
  description.driver = fixedString(capability.driver, sizeof(capability.driver));
  description.card = fixedString(capability.card, sizeof(capability.card));
  description.busInfo = fixedString(capability.bus_info, sizeof(capability.bus_info));
  description.capabilities = (capability.capabilities & V4L2_CAP_DEVICE_CAPS)
                                 ? capability.device_caps
                                 : capability.capabilities;
  if (description.canCapture()) {
    for (std::uint32_t index = 0; index < 256; ++index) {
      v4l2_fmtdesc format{};
      format.index = index;
      format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      if (device.ioctl(fd, VIDIOC_ENUM_FMT, &format) < 0) break;
      V4l2FormatDescription entry;
      entry.fourcc = format.pixelformat;
      entry.description = fixedString(format.description, sizeof(format.description));
      entry.compressed = (format.flags & V4L2_FMT_FLAG_COMPRESSED) != 0;
      enumerateSizes(device, fd, entry);
      description.formats.push_back(std::move(entry));
    }
  }
  enumerateControls(device, fd, description.controls);
  errno = 0;
  return true;
}

}  // namespace pipescan::hardware
