#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipescan/hardware/v4l2_device.h"

namespace pipescan::hardware {

/// "GREY", "Y16 ", "YUYV", "MJPG" from a V4L2 fourcc (trailing blanks trimmed; unprintable bytes
/// as '?').
std::string fourccName(std::uint32_t fourcc);
/// The fourcc of "GREY", "Y16", "YUYV", "MJPG", ... (padded with blanks); 0 when not 1..4 chars.
std::uint32_t fourccFromName(const std::string& name);

/// One frame size a format offers, with its frame rates. A stepwise/continuous size range has
/// maxWidth/maxHeight/step set; a stepwise/continuous interval range has fpsRange set.
struct V4l2FrameSize {
  int width = 0, height = 0;  ///< The size (the minimum of a range).
  int maxWidth = 0, maxHeight = 0, stepWidth = 0, stepHeight = 0;  ///< Range; 0 = discrete.
  std::vector<double> fps;        ///< Discrete rates, frames per second, fastest first.
  double minFps = 0, maxFps = 0;  ///< A continuous rate range (fps empty); 0 = none known.
  bool contains(int w, int h) const;
  bool offersFps(double rate) const;  ///< Within 0.5 % of a discrete rate or inside the range.
};

/// One pixel format a capture device offers.
struct V4l2FormatDescription {
  std::uint32_t fourcc = 0;
  std::string description;  ///< The driver's words ("YUYV 4:2:2").
  bool compressed = false;
  std::vector<V4l2FrameSize> sizes;
};

/// One control (VIDIOC_QUERYCTRL), with its value now.
struct V4l2ControlDescription {
  std::uint32_t id = 0;
  std::string name;        ///< The driver's name ("Exposure Time, Absolute").
  std::string key;         ///< controlKey(name): what the config calls it.
  std::uint32_t type = 0;  ///< V4L2_CTRL_TYPE_*.
  std::int64_t minimum = 0, maximum = 0, step = 1, defaultValue = 0;
  std::int64_t value = 0;  ///< VIDIOC_G_CTRL now (valueKnown false when it failed).
  bool valueKnown = false;
  bool readOnly = false, inactive = false;
  std::vector<std::pair<std::int64_t, std::string>> menu;  ///< Menu items (index, name).
  std::string typeName() const;  ///< "int", "bool", "menu", "button", "int64", ...
};

/// What a device node is and offers: VIDIOC_QUERYCAP, ENUM_FMT / ENUM_FRAMESIZES /
/// ENUM_FRAMEINTERVALS of video capture, QUERYCTRL (with NEXT_CTRL) and QUERYMENU.
struct V4l2DeviceDescription {
  std::string driver, card, busInfo;
  std::uint32_t capabilities = 0;  ///< device_caps when the driver sets them, else capabilities.
  std::vector<V4l2FormatDescription> formats;
  std::vector<V4l2ControlDescription> controls;
  bool canCapture() const;  ///< V4L2_CAP_VIDEO_CAPTURE
  bool canStream() const;   ///< V4L2_CAP_STREAMING
  /// "YUYV 640x480@30, MJPG 1280x720@30/15" (every size and rate, compact), for errors.
  std::string offersSummary() const;
  /// The control whose key (controlKey) equals controlKey(name); nullptr when none.
  const V4l2ControlDescription* findControl(const std::string& name) const;
};

/// A control name as a config key: lower case, runs of anything but letters and digits as one
/// '_', trimmed ("Exposure Time, Absolute" -> "exposure_time_absolute"; v4l2-ctl's names).
std::string controlKey(const std::string& name);

/// Queries `fd` of `device`. Returns false with errno kept when VIDIOC_QUERYCAP fails (the
/// node is no V4L2 device, or it vanished); the enumerations tolerate drivers that do not
/// implement them (the lists stay empty). Not for the real-time path (allocates).
bool describeV4l2Device(V4l2Device& device, int fd, V4l2DeviceDescription& description);

/// "12.5" / "30" / "29.97": a rate for messages.
std::string formatFps(double fps);

}  // namespace pipescan::hardware
