#include "pipescan/hardware/v4l2_frame_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "pipescan/common/input_error.h"
#include "pipescan/common/log.h"

namespace pipescan::hardware {

namespace {

using source::SourceStatus;

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

void requireSize(const V4l2CameraSettings& camera, const std::string& table, int width, int height,
                 const std::string& rigCamera) {
  if (camera.width == width && camera.height == height) return;
  throw InputError(table + " = " + sizeText(camera.width, camera.height) + " but rig.yaml's " +
                   rigCamera + " camera is " + sizeText(width, height) +
                   ": configure the size the rig was calibrated at");
}

}  // namespace

V4l2FrameSource::V4l2FrameSource(V4l2Device& device, const geometry::Rig& rig,
                                 V4l2FrameSourceOptions options, const EncoderSource* encoder,
                                 Clock& clock)
    : v4l2_(device),
      rig_(rig),
      options_(std::move(options)),
      encoder_(encoder),
      clock_(clock),
      assembler_(FrameSetAssemblerOptions{
          options_.pairToleranceMs,
          !options_.colour.device.empty() && options_.colourSync == ColourSync::Paired,
          std::clamp(options_.slotsPerStream, 2, 8)}),
      backoff_(options_.retryInitialNs, options_.retryMaximumNs) {
  const V4l2FrameSourceOptions& cameras = options_;
  const auto setting = [&](const std::string& role, const std::string& name) {
    return nameCameraSetting(options_.nameSetting, role, name);
  };
  auto add = [&](const V4l2CameraSettings& camera, const std::string& role, Stream first,
                 bool sideBySide, ImageTarget target) {
    V4l2CameraOptions cameraOptions;
    cameraOptions.role = role;
    cameraOptions.settings = camera;
    cameraOptions.y16ShiftBits = options_.y16ShiftBits;
    cameraOptions.nameSetting = options_.nameSetting;
    Device entry;
    entry.camera = std::make_unique<V4l2Camera>(v4l2_, cameraOptions);
    entry.first = first;
    entry.sideBySide = sideBySide;
    entry.target = target;
    devices_.push_back(std::move(entry));
  };
  if (cameras.layout == CameraLayout::SideBySide) {
    requireSize(cameras.stereo, setting("stereo", "width x height"), 2 * rig_.left.widthPx,
                rig_.left.heightPx, "left (twice its width, side by side)");
    if (rig_.right.widthPx != rig_.left.widthPx || rig_.right.heightPx != rig_.left.heightPx) {
      throw InputError(setting("", "layout") +
                       " = \"side-by-side\" needs equal IR image sizes, but "
                       "rig.yaml's left is " +
                       sizeText(rig_.left.widthPx, rig_.left.heightPx) + " and right " +
                       sizeText(rig_.right.widthPx, rig_.right.heightPx));
    }
    if (cameras.stereo.format == "YUYV" && cameras.stereo.width % 4 != 0) {
      throw InputError(setting("stereo", "width") +
                       " must be a multiple of 4 for YUYV side by side");
    }
    add(cameras.stereo, "stereo", Stream::Left, true, ImageTarget::Grey);
  } else {
    requireSize(cameras.left, setting("left", "width x height"), rig_.left.widthPx,
                rig_.left.heightPx, "left");
    requireSize(cameras.right, setting("right", "width x height"), rig_.right.widthPx,
                rig_.right.heightPx, "right");
    add(cameras.left, "left", Stream::Left, false, ImageTarget::Grey);
    add(cameras.right, "right", Stream::Right, false, ImageTarget::Grey);
  }
  if (!cameras.colour.device.empty()) {
    requireSize(cameras.colour, setting("colour", "width x height"), rig_.rgb.widthPx,
                rig_.rgb.heightPx, "rgb");
    add(cameras.colour, "colour", Stream::Colour, false, ImageTarget::Bgr);
  }
  pollFds_.resize(devices_.size());
  health_.state = "starting: cameras not opened yet";
}

V4l2FrameSource::~V4l2FrameSource() {
  close();
}

std::string V4l2FrameSource::description() const {
  std::string text = "v4l2";
  for (const Device& device : devices_) {
    text += " " + device.camera->options().role + "=" + device.camera->options().settings.device;
  }
  return text;
}

void V4l2FrameSource::close() {
  for (Device& device : devices_) device.camera->close();
  opened_ = false;
}

std::string V4l2FrameSource::streamingState() const {
  std::string text = "streaming (";
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    const V4l2Camera& camera = *devices_[i].camera;
    text += (i ? ", " : "") + camera.name() + " " + camera.options().settings.format + " " +
            sizeText(camera.layout().width, camera.layout().height) + "@" + formatFps(camera.fps());
  }
  return text + ")";
}

SourceStatus V4l2FrameSource::faultStatus(const std::string& why) {
  close();
  assembler_.reset();
  hasLatestColour_ = false;
  if (!faulted_) ++health_.faults;  // one fault per outage, however many retries
  faulted_ = true;
  lastFault_ = why;
  const bool outageStarts = !health_.faulted;
  const std::int64_t delayNs = backoff_.failed(clock_.nowNs());
  health_.faulted = true;
  health_.state = "reconnecting: " + why + " (attempt " + std::to_string(backoff_.failures()) +
                  ", next in " + formatFps(static_cast<double>(delayNs) * 1e-9) + " s)";
  // Logged once per outage where it is detected; the retries (seconds apart) at debug only.
  if (outageStarts) {
    PIPESCAN_LOG(Hardware, Warning, "cameras: %s", health_.state.c_str());
  } else {
    PIPESCAN_LOG(Hardware, Debug, "cameras: %s", health_.state.c_str());
  }
  return SourceStatus::Fault;
}

bool V4l2FrameSource::openAll() {
  for (Device& device : devices_) {
    CameraResult result = device.camera->open();
    if (result.ok()) result = device.camera->start();
    if (!result.ok()) {
      faultStatus(result.message);
      return false;
    }
    const RawFrameLayout& layout = device.camera->layout();
    device.converter.emplace(layout, device.target, device.sideBySide, options_.y16ShiftBits);
    // Every staging image at its final size now, so that no frame ever allocates (not even
    // the first one that waits for a late partner in a slot not used before).
    const int type = device.target == ImageTarget::Grey ? CV_8UC1 : CV_8UC3;
    for (int slot = 0; slot < assembler_.options().slotsPerStream; ++slot) {
      const auto index = static_cast<std::size_t>(slot);
      staging_[static_cast<int>(device.first)][index].create(device.converter->outputHeight(),
                                                             device.converter->outputWidth(), type);
      if (device.sideBySide) {
        staging_[static_cast<int>(Stream::Right)][index].create(
            device.converter->outputHeight(), device.converter->outputWidth(), type);
      }
    }
  }
  if (latestColour() && !options_.colour.device.empty()) {
    latestColour_.create(rig_.rgb.heightPx, rig_.rgb.widthPx, CV_8UC3);
  }
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    pollFds_[i] = pollfd{devices_[i].camera->fd(), POLLIN, 0};
  }
  const bool recovered = health_.faulted;
  if (faulted_) ++health_.reconnects;
  faulted_ = false;
  opened_ = true;
  backoff_.succeeded();
  health_.faulted = false;
  health_.state = streamingState();
  if (recovered) PIPESCAN_LOG(Hardware, Notice, "cameras: %s again", health_.state.c_str());
  return true;
}

bool V4l2FrameSource::open() {
  close();
  return openAll();
}

bool V4l2FrameSource::drain(Device& device, std::string& fault) {
  V4l2Camera& camera = *device.camera;
  CapturedFrame captured;
  for (;;) {
    const DequeueStatus status = camera.dequeue(captured);
    if (status == DequeueStatus::Again) return true;
    if (status == DequeueStatus::Lost) {
      fault = camera.name() + " was unplugged (ENODEV): check the cable; reconnecting";
      return false;
    }
    if (status == DequeueStatus::Failed) {
      const int error = camera.lastErrno();
      fault = camera.name() + ": VIDIOC_DQBUF failed: " +
              (strerrordesc_np(error) ? strerrordesc_np(error) : "error");
      return false;
    }
    const bool left = device.first == Stream::Left;
    std::int64_t number = 0;
    if (left) {
      leftFrameNumber_ += captured.lostBefore;
      leftLost_ += captured.lostBefore;
      number = leftFrameNumber_++;
    }
    bool converted = false;
    int slot = -1, secondSlot = -1;
    if (device.first == Stream::Colour && latestColour()) {
      // Not paired: converted into a scratch image that becomes the newest colour frame.
      cv::Mat& scratch = staging_[static_cast<int>(Stream::Colour)][0];
      converted = !captured.corrupted &&
                  device.converter->convert(captured.data, captured.bytesUsed, scratch, nullptr);
      if (!camera.requeue(captured)) {
        const int error = camera.lastErrno();
        fault = camera.name() + (error == ENODEV ? " was unplugged (ENODEV): check the cable"
                                                 : ": VIDIOC_QBUF failed");
        return false;
      }
      if (converted) {
        std::swap(scratch, latestColour_);
        latestColourNs_ = captured.timestampNs;
        hasLatestColour_ = true;
      }
      continue;
    }
    if (!captured.corrupted) {
      slot = assembler_.acquireSlot(device.first);
      cv::Mat* second = nullptr;
      if (device.sideBySide) {
        secondSlot = assembler_.acquireSlot(Stream::Right);
        second = &staging_[static_cast<int>(Stream::Right)][static_cast<std::size_t>(secondSlot)];
      }
      converted = device.converter->convert(
          captured.data, captured.bytesUsed,
          staging_[static_cast<int>(device.first)][static_cast<std::size_t>(slot)], second);
    }
    if (!camera.requeue(captured)) {
      const int error = camera.lastErrno();
      fault = camera.name() + (error == ENODEV ? " was unplugged (ENODEV): check the cable"
                                               : ": VIDIOC_QBUF failed");
      return false;
    }
    if (!converted) {
      if (left) ++leftLost_;  // a corrupt frame or an undecodable JPEG: the set is lost
      continue;
    }
    if (left) stagingIndex_[static_cast<std::size_t>(slot)] = number;
    bool ready = assembler_.commit(device.first, slot, captured.timestampNs);
    if (device.sideBySide)
      ready = assembler_.commit(Stream::Right, secondSlot, captured.timestampNs);
    if (ready) return true;  // deliver before dequeuing more: keeps latency and slots low
  }
}

void V4l2FrameSource::deliver(const AssembledSet& set, FrameSet& frame) {
  const auto swapIn = [&](Stream stream, cv::Mat& into) {
    std::swap(into, staging_[static_cast<int>(stream)]
                            [static_cast<std::size_t>(set.slot[static_cast<int>(stream)])]);
  };
  swapIn(Stream::Left, frame.left);
  swapIn(Stream::Right, frame.right);
  // Paired: the assembler pairs the colour frame within its tolerance, the set's instant.
  std::int64_t rgbTimestampNs = set.timestampNs;
  if (assembler_.uses(Stream::Colour)) {
    swapIn(Stream::Colour, frame.rgb);
  } else if (hasLatestColour_ && set.timestampNs - latestColourNs_ <= options_.colourMaxAgeNs) {
    latestColour_.copyTo(frame.rgb);  // into the caller's buffer: no allocation once sized
    rgbTimestampNs = latestColourNs_;
  } else {
    frame.rgb.release();
  }
  frame.index = stagingIndex_[static_cast<std::size_t>(set.slot[0])];
  frame.timestampNs = set.timestampNs;
  frame.rgbTimestampNs = frame.rgb.empty() ? 0 : rgbTimestampNs;
  frame.encoderCounts = encoder_ ? std::llround(encoder_->countsAt(set.timestampNs).counts) : 0;
  ++health_.framesDelivered;
}

SourceStatus V4l2FrameSource::next(FrameSet& frame, std::chrono::nanoseconds timeout) {
  if (!opened_) {
    const std::int64_t nowNs = clock_.nowNs();
    if (!backoff_.due(nowNs)) {
      clock_.sleepForNs(std::min<std::int64_t>(timeout.count(), backoff_.nextAttemptNs() - nowNs));
      if (!backoff_.due(clock_.nowNs())) return SourceStatus::Fault;
    }
    if (!openAll()) return SourceStatus::Fault;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    AssembledSet set;
    if (assembler_.takeSet(set)) {
      deliver(set, frame);
      return SourceStatus::Frame;
    }
    for (Device& device : devices_) {
      std::string fault;
      if (!drain(device, fault)) return faultStatus(fault);
      if (assembler_.takeSet(set)) {
        deliver(set, frame);
        return SourceStatus::Frame;
      }
    }
    const auto remaining = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (remaining.count() <= 0) return SourceStatus::Timeout;
    for (pollfd& entry : pollFds_) entry.revents = 0;
    const int ready =
        v4l2_.poll(pollFds_.data(), pollFds_.size(),
                   static_cast<int>(std::clamp<std::int64_t>(remaining.count(), 1, 1 << 30)));
    if (ready == 0) return SourceStatus::Timeout;
    if (ready < 0)
      return faultStatus("poll on the cameras failed: " +
                         std::string(strerrordesc_np(errno) ? strerrordesc_np(errno) : "error"));
    for (std::size_t i = 0; i < pollFds_.size(); ++i) {
      if (pollFds_[i].revents & (POLLERR | POLLHUP | POLLNVAL)) {
        // An unplugged node reports POLLERR and DQBUF then says ENODEV: ask it, for the
        // message. Otherwise the queue is in error (vb2 sets it on a fatal driver error) or
        // stopped streaming: only a reopen helps.
        std::string fault;
        if (!drain(devices_[i], fault)) return faultStatus(fault);
        return faultStatus(devices_[i].camera->name() +
                           ": the driver reports a streaming error (POLLERR); reopening");
      }
    }
  }
}

source::SourceHealth V4l2FrameSource::health() const {
  source::SourceHealth health = health_;
  health.framesDropped = assembler_.droppedFrom(Stream::Left) + leftLost_;
  if (encoder_ != nullptr) {
    const EncoderHealth encoder = encoder_->health();
    health.state += "; encoder " + encoder.state + ", " + std::to_string(encoder.counts) +
                    " counts, " + std::to_string(encoder.illegalTransitions) +
                    " illegal transitions";
  }
  return health;
}

}  // namespace pipescan::hardware
