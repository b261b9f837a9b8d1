#include "pipescan/hardware/device_report.h"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <string>
#include <system_error>
#include <vector>

#include "pipescan/hardware/device_path.h"
#include "pipescan/hardware/v4l2_description.h"

namespace pipescan::hardware {

namespace {

namespace fs = std::filesystem;

/// Nodes named `prefix<N>` in `directory`, ordered by N.
std::vector<fs::path> numberedNodes(const fs::path& directory, const std::string& prefix) {
  std::vector<std::pair<long, fs::path>> found;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) continue;
    const std::string digits = name.substr(prefix.size());
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    found.emplace_back(std::stol(digits), entry.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> nodes;
  for (auto& [number, path] : found) nodes.push_back(path);
  return nodes;
}

/// node -> the stable names (by-id, by-path links) resolving to it.
std::map<std::string, std::vector<std::string>> stableNames(const fs::path& devDirectory) {
  std::map<std::string, std::vector<std::string>> names;
  for (const char* folder : {"v4l/by-id", "v4l/by-path"}) {
    std::error_code error;
    std::vector<std::string> links;
    for (const auto& entry : fs::directory_iterator(devDirectory / folder, error)) {
      links.push_back(entry.path().string());
    }
    std::sort(links.begin(), links.end());
    for (const std::string& link : links) names[resolveDevicePath(link).node].push_back(link);
  }
  return names;
}

std::string capabilityWords(std::uint32_t capabilities) {
  std::string words;
  const auto add = [&](std::uint32_t bit, const char* word) {
    if (capabilities & bit) words += (words.empty() ? "" : ", ") + std::string(word);
  };
  add(0x00000001, "video capture");     // V4L2_CAP_VIDEO_CAPTURE
  add(0x00800000, "metadata capture");  // V4L2_CAP_META_CAPTURE
  add(0x04000000, "streaming");         // V4L2_CAP_STREAMING
  add(0x01000000, "read/write");        // V4L2_CAP_READWRITE
  return words.empty() ? "none we use" : words;
}

void writeCamera(std::ostream& out, const V4l2DeviceDescription& description) {
  out << "  driver " << description.driver << ", card '" << description.card << "', bus "
      << description.busInfo << "\n  capabilities: " << capabilityWords(description.capabilities)
      << (description.canCapture() && description.canStream() ? "" : "  (not usable as a camera)")
      << "\n";
  for (const V4l2FormatDescription& format : description.formats) {
    out << "  format " << fourccName(format.fourcc) << " (" << format.description << ")\n";
    for (const V4l2FrameSize& size : format.sizes) {
      out << "    " << size.width << "x" << size.height;
      if (size.maxWidth != 0) {
        out << " .. " << size.maxWidth << "x" << size.maxHeight << " step " << size.stepWidth << "x"
            << size.stepHeight;
      }
      if (!size.fps.empty()) {
        out << " @";
        for (std::size_t i = 0; i < size.fps.size(); ++i) {
          out << (i ? " " : " ") << formatFps(size.fps[i]);
        }
        out << " fps";
      } else if (size.maxFps > 0.0) {
        out << " @ " << formatFps(size.minFps) << ".." << formatFps(size.maxFps) << " fps";
      }
      out << "\n";
    }
  }
  if (!description.controls.empty()) out << "  controls ([cameras.*] controls key = value):\n";
  for (const V4l2ControlDescription& control : description.controls) {
    out << "    " << control.key << " (" << control.typeName() << ") " << control.minimum << ".."
        << control.maximum;
    if (control.step > 1) out << " step " << control.step;
    out << " default " << control.defaultValue;
    if (control.valueKnown) out << " value " << control.value;
    if (control.readOnly) out << " read-only";
    if (control.inactive) out << " inactive";
    out << "\n";
    for (const auto& [index, name] : control.menu) {
      out << "        " << index << ": " << name << "\n";
    }
  }
}

}  // namespace

int writeDeviceReport(std::ostream& out, V4l2Device& v4l2, GpioChipOpener& gpio,
                      const fs::path& devDirectory) {
  int cameras = 0;
  const std::vector<fs::path> videoNodes = numberedNodes(devDirectory, "video");
  const auto names = stableNames(devDirectory);
  out << "cameras:\n";
  if (videoNodes.empty()) {
    out << "  no cameras found (no " << (devDirectory / "video*").string()
        << " device): check the USB cable and `dmesg`\n";
  }
  for (const fs::path& node : videoNodes) {
    out << node.string() << "\n";
    const auto stable = names.find(node.string());
    if (stable != names.end()) {
      for (const std::string& name : stable->second) out << "  also " << name << "\n";
    }
    const int fd = v4l2.open(node.string(), O_RDWR | O_NONBLOCK);
    if (fd < 0) {
      const int error = errno;
      out << "  cannot open: " << std::strerror(error)
          << (error == EACCES  ? " (add yourself to group 'video')"
              : error == EBUSY ? " (in use by another program)"
                               : "")
          << "\n";
      continue;
    }
    V4l2DeviceDescription description;
    if (describeV4l2Device(v4l2, fd, description)) {
      writeCamera(out, description);
      if (description.canCapture() && description.canStream()) ++cameras;
    } else {
      out << "  no V4L2 device: " << std::strerror(errno) << "\n";
    }
    v4l2.close(fd);
  }

  out << "GPIO chips:\n";
  const std::vector<fs::path> chips = numberedNodes(devDirectory, "gpiochip");
  if (chips.empty()) {
    out << "  no GPIO chips found (no " << (devDirectory / "gpiochip*").string()
        << " device): is this the robot's computer?\n";
  }
  for (const fs::path& path : chips) {
    std::string error;
    const std::unique_ptr<GpioChip> chip = gpio.open(path.string(), error);
    if (!chip) {
      out << path.string() << "\n  " << error << "\n";
      continue;
    }
    out << path.string() << " [" << chip->label() << "] " << chip->lineCount() << " lines\n";
    for (unsigned offset = 0; offset < chip->lineCount(); ++offset) {
      GpioLineInfo info;
      if (!chip->lineInfo(offset, info)) continue;
      out << "  line " << offset << ": "
          << (info.name.empty() ? "unnamed" : "\"" + info.name + "\"");
      if (info.used) {
        out << " used by " << (info.consumer.empty() ? "the kernel" : "\"" + info.consumer + "\"");
      } else {
        out << " free";
      }
      if (info.output) out << " output";
      if (info.activeLow) out << " active-low";
      out << "\n";
    }
  }
  return cameras;
}

}  // namespace pipescan::hardware
