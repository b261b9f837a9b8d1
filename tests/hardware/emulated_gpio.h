#pragma once

// An emulated GPIO chip behind the GpioChip seam: named lines with consumers, both-edge event
// requests (EBUSY when a line is taken), edge events with timestamps pushed by the test (bounce
// and illegal sequences included), and an unplug (ENODEV). Thread-safe: the encoder reader's
// thread waits on it while the test pushes.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pipescan/hardware/gpio_chip.h"

namespace pipescan::hardware::testing {

/// One emulated chip, shared by the test and the handles the code under test opened.
class EmulatedGpio {
 public:
  EmulatedGpio(std::string name, std::string label, std::vector<std::string> lineNames);

  /// Line `offset` moves to `level` at `timestampNs` (an event if it is requested).
  void setLevel(unsigned offset, bool level, std::int64_t timestampNs);
  /// An arbitrary event (e.g. a rising edge on a line already high: a missed edge); the line's
  /// level follows the event.
  void pushEvent(const GpioEdgeEvent& event);
  /// The chip vanishes: waits and reads fail with ENODEV, opens fail with ENOENT.
  void unplug();
  void replug();
  /// Blocks until every pushed event was read and the reader waits again (at most 2 s).
  bool waitUntilConsumed();
  /// Marks a line as held by another consumer (for discovery and EBUSY tests).
  void holdLine(unsigned offset, const std::string& consumer);

  const std::string& name() const { return name_; }
  const std::string& label() const { return label_; }
  unsigned lineCount() const { return static_cast<unsigned>(lines_.size()); }
  bool plugged() const;
  int requests() const;

 private:
  friend class EmulatedGpioLinesHandle;
  friend class EmulatedGpioChipHandle;
  struct Line {
    std::string name;
    std::string consumer;
    bool level = false;
    bool requested = false;
  };
  std::string name_, label_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Line> lines_;
  std::deque<GpioEdgeEvent> events_;
  bool plugged_ = true;
  bool readerIdle_ = false;  // the reader waits with nothing queued
  int requests_ = 0;
  std::uint64_t generation_ = 0;  // bumped on unplug: old handles die
};

/// Opens emulated chips by name, "/dev/<name>", number or label.
class EmulatedGpioOpener final : public GpioChipOpener {
 public:
  void add(std::shared_ptr<EmulatedGpio> chip) { chips_.push_back(std::move(chip)); }
  std::unique_ptr<GpioChip> open(const std::string& chip, std::string& error) override;

 private:
  std::vector<std::shared_ptr<EmulatedGpio>> chips_;
};

}  // namespace pipescan::hardware::testing
