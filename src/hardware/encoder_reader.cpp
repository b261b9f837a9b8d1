#include "pipescan/hardware/encoder_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "pipescan/common/log.h"

namespace pipescan::hardware {

namespace {

constexpr int kEventBatch = 64;

std::string errnoName(int error) {
  const char* name = strerrorname_np(error);
  return name ? name : std::to_string(error);
}

}  // namespace

EncoderReader::EncoderReader(GpioChipOpener& opener, EncoderReaderOptions options, Clock& clock)
    : opener_(opener),
      options_(std::move(options)),
      clock_(clock),
      events_(kEventBatch),
      backoff_(options_.retryInitialNs, options_.retryMaximumNs),
      decoder_(options_.reverse),
      track_(options_.historyEdges, options_.mmPerCount) {
  levels_.reserve(2);
}

EncoderReader::~EncoderReader() {
  stop();
}

void EncoderReader::fault(const std::string& why) {
  lines_.reset();
  chip_.reset();
  const std::int64_t delay = backoff_.failed(clock_.nowNs());
  std::lock_guard lock(mutex_);
  const bool outageStarts = !health_.faulted;
  if (outageStarts) ++health_.faults;  // one fault per outage, however many retries
  health_.faulted = true;
  health_.state =
      "reconnecting: " + why + " (next try in " + std::to_string(delay / 1'000'000'000) + " s)";
  // Logged once per outage where it is detected; the retries (seconds apart) at debug only.
  if (outageStarts) {
    PIPESCAN_LOG(Hardware, Warning, "encoder: %s", health_.state.c_str());
  } else {
    PIPESCAN_LOG(Hardware, Debug, "encoder: %s", health_.state.c_str());
  }
}

std::string EncoderReader::settingName(const std::string& setting) const {
  return options_.nameSetting ? options_.nameSetting(setting) : "encoder setting " + setting;
}

bool EncoderReader::open() {
  std::string error;
  chip_ = opener_.open(options_.chip, error);
  if (!chip_) {
    fault(error + " (" + settingName("chip") + ")");
    return false;
  }
  lines_ =
      chip_->requestBothEdges({options_.lineA, options_.lineB}, options_.consumer, false, error);
  if (!lines_) {
    fault(error + " (" + settingName("lines") + ")");
    return false;
  }
  if (!lines_->levels(levels_) || levels_.size() != 2) {
    fault("cannot read the levels of lines " + std::to_string(options_.lineA) + "," +
          std::to_string(options_.lineB) + " of " + options_.chip + ": " + errnoName(errno));
    return false;
  }
  backoff_.succeeded();
  std::lock_guard lock(mutex_);
  decoder_.reset(levels_[0] != 0, levels_[1] != 0);
  if (!everOpened_) track_.start(decoder_.counts());
  const bool recovered = health_.faulted;
  if (recovered) ++health_.reconnects;  // recovered from a fault (also a failed start)
  everOpened_ = true;
  health_.faulted = false;
  health_.state = "counting (" + chip_->name() + " lines " + std::to_string(options_.lineA) + "," +
                  std::to_string(options_.lineB) + ")";
  if (recovered) PIPESCAN_LOG(Hardware, Notice, "encoder: %s again", health_.state.c_str());
  return true;
}

int EncoderReader::pollOnce(std::chrono::nanoseconds timeout) {
  if (!lines_) {
    if (!backoff_.due(clock_.nowNs()) || !open()) return -1;
  }
  const int ready = lines_->wait(timeout);
  if (ready < 0) {
    fault("lost " + options_.chip + " (" + errnoName(errno) + ")");
    return -1;
  }
  if (ready == 0) return 0;
  const int count = lines_->read(events_.data(), kEventBatch);
  if (count < 0) {
    fault("reading " + options_.chip + " failed (" + errnoName(errno) + ")");
    return -1;
  }
  std::lock_guard lock(mutex_);
  for (int i = 0; i < count; ++i) {
    const GpioEdgeEvent& event = events_[static_cast<std::size_t>(i)];
    if (event.offset != options_.lineA && event.offset != options_.lineB) continue;
    decoder_.edge(event.offset == options_.lineB, event.rising);
    track_.record(event.timestampNs, decoder_.counts());
  }
  return count;
}

void EncoderReader::run() {
  while (running_.load(std::memory_order_relaxed)) {
    if (pollOnce(std::chrono::milliseconds(100)) < 0) {
      // Faulted: wait (interruptibly) until the retry is due, in short slices.
      std::unique_lock lock(wakeMutex_);
      const std::int64_t waitNs = std::clamp<std::int64_t>(
          backoff_.nextAttemptNs() - clock_.nowNs(), 1'000'000, 100'000'000);
      wake_.wait_for(lock, std::chrono::nanoseconds(waitNs),
                     [this] { return !running_.load(std::memory_order_relaxed); });
    }
  }
}

void EncoderReader::start() {
  if (running_.exchange(true)) return;
  if (!lines_) open();
  thread_ = std::thread([this] { run(); });
}

void EncoderReader::stop() {
  if (running_.exchange(false)) {
    { std::lock_guard lock(wakeMutex_); }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  lines_.reset();
  chip_.reset();
}

EncoderSample EncoderReader::countsAt(std::int64_t timestampNs) const {
  std::lock_guard lock(mutex_);
  return track_.countsAt(timestampNs);
}

EncoderHealth EncoderReader::health() const {
  std::lock_guard lock(mutex_);
  EncoderHealth health = health_;
  health.counts = decoder_.counts();
  health.edges = decoder_.edges();
  health.illegalTransitions = decoder_.illegalTransitions();
  return health;
}

}  // namespace pipescan::hardware
