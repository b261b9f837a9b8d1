#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pipescan::hardware {

/// One line of a GPIO chip as the kernel describes it.
struct GpioLineInfo {
  unsigned offset = 0;
  std::string name;      ///< Empty when unnamed.
  std::string consumer;  ///< Who holds it ("pipescan-encoder"), empty when free.
  bool used = false;     ///< Requested by someone (or reserved by the kernel).
  bool output = false;
  bool activeLow = false;
};

/// One edge on a requested line.
struct GpioEdgeEvent {
  unsigned offset = 0;           ///< The line.
  bool rising = false;           ///< Logical level after the edge (active-low applied).
  std::int64_t timestampNs = 0;  ///< The kernel's event timestamp: CLOCK_MONOTONIC on Linux
                                 ///< >= 5.7 (CLOCK_REALTIME before; see docs/hardware.md).
};

/// Lines requested for both-edge events (libgpiod 1.6: gpiod_line_request_bulk_both_edges_events).
/// Released on destruction. Bound to one thread.
class GpioLines {
 public:
  virtual ~GpioLines() = default;
  /// Waits for an event on any line: 1 = events ready, 0 = timeout, -1 = error (errno; ENODEV
  /// when the chip vanished).
  virtual int wait(std::chrono::nanoseconds timeout) = 0;
  /// Reads the events ready now without blocking, merged over the lines in timestamp order;
  /// returns how many were written (0..capacity) or -1 (errno).
  virtual int read(GpioEdgeEvent* events, int capacity) = 0;
  /// Current logical levels, one per requested line in request order; false on error (errno).
  virtual bool levels(std::vector<int>& levels) = 0;
};

/// An open GPIO chip (gpiod_chip). Bound to one thread.
class GpioChip {
 public:
  virtual ~GpioChip() = default;
  virtual std::string name() const = 0;   ///< "gpiochip0"
  virtual std::string label() const = 0;  ///< "pinctrl-bcm2711"
  virtual unsigned lineCount() const = 0;
  /// Info on line `offset`; false when there is no such line.
  virtual bool lineInfo(unsigned offset, GpioLineInfo& info) = 0;
  /// Requests `offsets` as inputs with both-edge events for `consumer`. `activeLow` inverts the
  /// levels. Returns nullptr with `error` set (naming the lines and why: EBUSY when another
  /// consumer holds one, EINVAL for a line the chip lacks).
  virtual std::unique_ptr<GpioLines> requestBothEdges(const std::vector<unsigned>& offsets,
                                                      const std::string& consumer, bool activeLow,
                                                      std::string& error) = 0;
};

/// Opens GPIO chips: the seam for tests (an emulated chip) and discovery. Thread-safe.
class GpioChipOpener {
 public:
  virtual ~GpioChipOpener() = default;
  /// Opens by name ("gpiochip0"), number ("0"), label or path ("/dev/gpiochip0"), as
  /// gpiod_chip_open_lookup does; nullptr with `error` saying why and what to do.
  virtual std::unique_ptr<GpioChip> open(const std::string& chip, std::string& error) = 0;
};

/// Sorts `events[0..count)` by timestamp (stable; insertion sort: the batches are small and
/// nearly ordered). Shared by the implementations that merge per-line event queues.
void sortByTimestamp(GpioEdgeEvent* events, int count);

}  // namespace pipescan::hardware
