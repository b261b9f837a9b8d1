#include "emulated_gpio.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <filesystem>

namespace pipescan::hardware::testing {

EmulatedGpio::EmulatedGpio(std::string name, std::string label, std::vector<std::string> lineNames)
    : name_(std::move(name)), label_(std::move(label)) {
  for (std::string& lineName : lineNames)
    lines_.push_back(Line{std::move(lineName), "", false, false});
}

void EmulatedGpio::setLevel(unsigned offset, bool level, std::int64_t timestampNs) {
  std::lock_guard lock(mutex_);
  Line& line = lines_.at(offset);
  if (line.level == level) return;
  line.level = level;
  if (line.requested) {
    events_.push_back(GpioEdgeEvent{offset, level, timestampNs});
    readerIdle_ = false;
  }
  changed_.notify_all();
}

void EmulatedGpio::pushEvent(const GpioEdgeEvent& event) {
  std::lock_guard lock(mutex_);
  lines_.at(event.offset).level = event.rising;
  events_.push_back(event);
  readerIdle_ = false;
  changed_.notify_all();
}

void EmulatedGpio::unplug() {
  std::lock_guard lock(mutex_);
  plugged_ = false;
  ++generation_;
  events_.clear();
  for (Line& line : lines_) {
    line.requested = false;
    line.consumer.clear();
  }
  changed_.notify_all();
}

void EmulatedGpio::replug() {
  std::lock_guard lock(mutex_);
  plugged_ = true;
  changed_.notify_all();
}

bool EmulatedGpio::plugged() const {
  std::lock_guard lock(mutex_);
  return plugged_;
}

int EmulatedGpio::requests() const {
  std::lock_guard lock(mutex_);
  return requests_;
}

void EmulatedGpio::holdLine(unsigned offset, const std::string& consumer) {
  std::lock_guard lock(mutex_);
  lines_.at(offset).consumer = consumer;
}

bool EmulatedGpio::waitUntilConsumed() {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, std::chrono::seconds(2),
                           [this] { return events_.empty() && readerIdle_; });
}

/// Requested lines of an emulated chip.
class EmulatedGpioLinesHandle final : public GpioLines {
 public:
  EmulatedGpioLinesHandle(std::shared_ptr<EmulatedGpio> chip, std::vector<unsigned> offsets)
      : chip_(std::move(chip)), offsets_(std::move(offsets)), generation_(chip_->generation_) {}
  ~EmulatedGpioLinesHandle() override {
    std::lock_guard lock(chip_->mutex_);
    if (chip_->generation_ != generation_) return;
    for (unsigned offset : offsets_) {
      chip_->lines_[offset].requested = false;
      chip_->lines_[offset].consumer.clear();
    }
  }

  int wait(std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(chip_->mutex_);
    if (chip_->generation_ != generation_) {
      errno = ENODEV;
      return -1;
    }
    if (!chip_->events_.empty()) return 1;
    chip_->readerIdle_ = true;
    chip_->changed_.notify_all();
    chip_->changed_.wait_for(lock, timeout, [this] {
      return !chip_->events_.empty() || chip_->generation_ != generation_;
    });
    if (chip_->generation_ != generation_) {
      errno = ENODEV;
      return -1;
    }
    return chip_->events_.empty() ? 0 : 1;
  }

  int read(GpioEdgeEvent* events, int capacity) override {
    std::lock_guard lock(chip_->mutex_);
    if (chip_->generation_ != generation_) {
      errno = ENODEV;
      return -1;
    }
    int count = 0;
    while (count < capacity && !chip_->events_.empty()) {
      events[count++] = chip_->events_.front();
      chip_->events_.pop_front();
    }
    sortByTimestamp(events, count);
    return count;
  }

  bool levels(std::vector<int>& levels) override {
    std::lock_guard lock(chip_->mutex_);
    if (chip_->generation_ != generation_) {
      errno = ENODEV;
      return false;
    }
    levels.clear();
    for (unsigned offset : offsets_) levels.push_back(chip_->lines_[offset].level ? 1 : 0);
    return true;
  }

 private:
  std::shared_ptr<EmulatedGpio> chip_;
  std::vector<unsigned> offsets_;
  std::uint64_t generation_;
};

/// An open emulated chip.
class EmulatedGpioChipHandle final : public GpioChip {
 public:
  explicit EmulatedGpioChipHandle(std::shared_ptr<EmulatedGpio> chip) : chip_(std::move(chip)) {}
  std::string name() const override { return chip_->name(); }
  std::string label() const override { return chip_->label(); }
  unsigned lineCount() const override { return chip_->lineCount(); }
  bool lineInfo(unsigned offset, GpioLineInfo& info) override {
    std::lock_guard lock(chip_->mutex_);
    if (offset >= chip_->lines_.size()) return false;
    const EmulatedGpio::Line& line = chip_->lines_[offset];
    info = GpioLineInfo{offset, line.name, line.consumer, !line.consumer.empty(), false, false};
    return true;
  }
  std::unique_ptr<GpioLines> requestBothEdges(const std::vector<unsigned>& offsets,
                                              const std::string& consumer, bool,
                                              std::string& error) override {
    std::lock_guard lock(chip_->mutex_);
    for (unsigned offset : offsets) {
      if (offset >= chip_->lines_.size()) {
        error = chip_->name() + " has no line " + std::to_string(offset);
        return nullptr;
      }
      if (!chip_->lines_[offset].consumer.empty()) {
        error = "line " + std::to_string(offset) + " of " + chip_->name() + " is busy (held by " +
                chip_->lines_[offset].consumer + ")";
        return nullptr;
      }
    }
    for (unsigned offset : offsets) {
      chip_->lines_[offset].requested = true;
      chip_->lines_[offset].consumer = consumer;
    }
    ++chip_->requests_;
    return std::make_unique<EmulatedGpioLinesHandle>(chip_, offsets);
  }

 private:
  std::shared_ptr<EmulatedGpio> chip_;
};

std::unique_ptr<GpioChip> EmulatedGpioOpener::open(const std::string& chip, std::string& error) {
  for (const auto& candidate : chips_) {
    const std::string& name = candidate->name();
    const bool matches =
        chip == name || chip == "/dev/" + name || std::filesystem::path(chip).filename() == name ||
        chip == candidate->label() || (name.rfind("gpiochip", 0) == 0 && chip == name.substr(8));
    if (!matches) continue;
    if (!candidate->plugged()) break;
    return std::make_unique<EmulatedGpioChipHandle>(candidate);
  }
  error = "cannot open GPIO chip '" + chip + "': No such file or directory (ENOENT)";
  return nullptr;
}

}  // namespace pipescan::hardware::testing
