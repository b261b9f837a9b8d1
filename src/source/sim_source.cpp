#include "pipescan/source/sim_source.h"

#include <string>
#include <thread>

#include "pipescan/common/monotonic_clock.h"

namespace pipescan::source {

namespace {

void copyInto(const cv::Mat& from, cv::Mat& to) {
  if (from.empty()) {
    to.release();
    return;
  }
  from.copyTo(to);  // Reuses `to`'s buffer once it has the size and type.
}

}  // namespace

SimFrameSource::SimFrameSource(const sim::ScenarioParams& params, const SimSourceOptions& options)
    : simulator_(std::make_unique<sim::Simulator>(params)), options_(options) {
  frames_ = options.frames > 0 ? options.frames : params.frameCount;
  period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / params.fps));
  const auto count = std::min<std::int64_t>(options.prerender, frames_);
  prerendered_.resize(static_cast<std::size_t>(count));
  // Each set starts empty, so each gets buffers of its own.
  for (std::int64_t k = 0; k < count; ++k) {
    simulator_->render(k, prerendered_[static_cast<std::size_t>(k)]);
  }
  if (prerendered_.empty() && options.renderThreads > 1) {
    slots_.resize(static_cast<std::size_t>(options.renderThreads));
    for (std::size_t w = 0; w < slots_.size(); ++w) {
      slots_[w] = std::make_unique<RenderSlot>();
      slots_[w]->simulator = std::make_unique<sim::Simulator>(params);
    }
    for (std::size_t w = 0; w < slots_.size(); ++w) {
      RenderSlot& slot = *slots_[w];
      slot.thread =
          std::thread([this, &slot, w] { renderAhead(slot, static_cast<std::int64_t>(w)); });
    }
  }
  health_.state = "streaming";
}

SimFrameSource::~SimFrameSource() {
  for (auto& slot : slots_) {
    {
      const std::lock_guard lock(slot->mutex);
      stopping_ = true;
    }
    slot->changed.notify_all();
  }
  for (auto& slot : slots_) {
    if (slot->thread.joinable()) slot->thread.join();
  }
}

void SimFrameSource::renderAhead(RenderSlot& slot, std::int64_t first) {
  const auto stride = static_cast<std::int64_t>(slots_.size());
  for (std::int64_t k = first; k < frames_; k += stride) {
    {
      // Wait until the capture thread has taken the frame rendered before.
      std::unique_lock lock(slot.mutex);
      slot.changed.wait(lock, [&] { return !slot.ready || stopping_; });
      if (stopping_) return;
    }
    slot.simulator->render(k, slot.frame);
    {
      const std::lock_guard lock(slot.mutex);
      slot.frameIndex = k;
      slot.ready = true;
    }
    slot.changed.notify_all();
  }
}

std::string SimFrameSource::description() const {
  std::string text = "sim " + simulator_->params().name;
  if (!options_.paced) text += " (free-running)";
  if (!prerendered_.empty()) text += " (" + std::to_string(prerendered_.size()) + " prerendered)";
  return text;
}

const geometry::Rig& SimFrameSource::rig() const {
  return simulator_->rig();
}

SourceStatus SimFrameSource::next(FrameSet& frame, std::chrono::nanoseconds timeout) {
  if (next_ >= frames_) {
    health_.state = "ended";
    return SourceStatus::End;
  }
  if (options_.paced) {
    const auto now = std::chrono::steady_clock::now();
    if (next_ == 0) start_ = now;
    const auto due = start_ + next_ * period_;
    if (due > now) {
      if (due - now > timeout) {
        std::this_thread::sleep_for(timeout);
        return SourceStatus::Timeout;
      }
      std::this_thread::sleep_until(due);
    }
  }
  if (!slots_.empty()) {
    RenderSlot& slot =
        *slots_[static_cast<std::size_t>(next_ % static_cast<std::int64_t>(slots_.size()))];
    std::unique_lock lock(slot.mutex);
    if (!slot.changed.wait_for(lock, timeout, [&] { return slot.ready; })) {
      return SourceStatus::Timeout;
    }
    copyInto(slot.frame.left, frame.left);
    copyInto(slot.frame.right, frame.right);
    copyInto(slot.frame.rgb, frame.rgb);
    frame.timestampNs = slot.frame.timestampNs;
    frame.rgbTimestampNs = slot.frame.rgbTimestampNs;
    frame.index = slot.frame.index;
    frame.encoderCounts = slot.frame.encoderCounts;
    slot.ready = false;
    lock.unlock();
    slot.changed.notify_all();
    ++next_;
    return delivered(frame);
  }
  const std::int64_t k = next_++;
  if (prerendered_.empty()) {
    simulator_->render(k, frame);
  } else {
    const auto cycle = static_cast<std::int64_t>(prerendered_.size());
    const FrameSet& source = prerendered_[static_cast<std::size_t>(k % cycle)];
    copyInto(source.left, frame.left);
    copyInto(source.right, frame.right);
    copyInto(source.rgb, frame.rgb);
    frame.timestampNs = source.timestampNs;
    frame.rgbTimestampNs = source.rgbTimestampNs;
    const std::int64_t laps = k / cycle;
    const FrameSet& first = prerendered_.front();
    const FrameSet& last = prerendered_.back();
    frame.index = k;
    frame.encoderCounts =
        source.encoderCounts +
        laps * (last.encoderCounts - first.encoderCounts +
                (cycle > 1 ? (last.encoderCounts - first.encoderCounts) / (cycle - 1) : 0));
  }
  return delivered(frame);
}

SourceStatus SimFrameSource::delivered(FrameSet& frame) {
  // Stamped when handed over, as a camera's frame is when dequeued: the simulator's own time
  // (k / fps) is scenario time, and docs/wire.md promises CLOCK_MONOTONIC. Nothing measured
  // depends on it (distance comes from the encoder counts), so the rings stay those of
  // `pipescan process` on a RUN the simulator wrote; only their capture times differ.
  // The colour exposure keeps its offset from the IR exposure (a colour camera on its own clock).
  const std::int64_t colourOffsetNs = frame.rgbTimestampNs - frame.timestampNs;
  frame.timestampNs = monotonicNs();
  frame.rgbTimestampNs = frame.rgb.empty() ? 0 : frame.timestampNs + colourOffsetNs;
  ++health_.framesDelivered;
  return SourceStatus::Frame;
}

SourceHealth SimFrameSource::health() const {
  return health_;
}

}  // namespace pipescan::source
