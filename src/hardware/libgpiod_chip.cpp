#include "pipescan/hardware/libgpiod_chip.h"

#include <gpiod.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace pipescan::hardware {

namespace {

std::string errnoName(int error) {
  const char* name = strerrorname_np(error);
  const char* description = strerrordesc_np(error);
  return std::string(description ? description : "error") + " (" +
         (name ? name : std::to_string(error)) + ")";
}

class LibgpiodLines final : public GpioLines {
 public:
  LibgpiodLines(gpiod_line_bulk bulk, std::vector<unsigned> offsets)
      : bulk_(bulk), offsets_(std::move(offsets)) {
    for (unsigned i = 0; i < bulk_.num_lines; ++i) {
      pollfd entry{};
      entry.fd = gpiod_line_event_get_fd(bulk_.lines[i]);
      entry.events = POLLIN | POLLPRI;
      fds_.push_back(entry);
    }
  }
  ~LibgpiodLines() override { gpiod_line_release_bulk(&bulk_); }

  int wait(std::chrono::nanoseconds timeout) override {
    const int timeoutMs = static_cast<int>(
        std::clamp<std::int64_t>((timeout.count() + 999'999) / 1'000'000, 0, 1'000'000));
    int ready;
    do {
      ready = ::poll(fds_.data(), fds_.size(), timeoutMs);
    } while (ready < 0 && errno == EINTR);
    if (ready <= 0) return ready;
    for (const pollfd& entry : fds_) {
      if (entry.revents & (POLLERR | POLLHUP | POLLNVAL)) {
        errno = ENODEV;
        return -1;
      }
    }
    return 1;
  }

  int read(GpioEdgeEvent* events, int capacity) override {
    int count = 0;
    for (std::size_t i = 0; i < fds_.size() && count < capacity; ++i) {
      pollfd probe = fds_[i];
      if (::poll(&probe, 1, 0) <= 0 || !(probe.revents & (POLLIN | POLLPRI))) continue;
      gpiod_line_event batch[16];
      const int room = std::min(16, capacity - count);
      const int got =
          gpiod_line_event_read_fd_multiple(fds_[i].fd, batch, static_cast<unsigned>(room));
      if (got < 0) return -1;
      for (int k = 0; k < got; ++k) {
        events[count].offset = offsets_[i];
        events[count].rising = batch[k].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
        events[count].timestampNs =
            static_cast<std::int64_t>(batch[k].ts.tv_sec) * 1'000'000'000 + batch[k].ts.tv_nsec;
        ++count;
      }
    }
    sortByTimestamp(events, count);
    return count;
  }

  bool levels(std::vector<int>& levels) override {
    levels.assign(bulk_.num_lines, 0);
    return gpiod_line_get_value_bulk(&bulk_, levels.data()) == 0;
  }

 private:
  gpiod_line_bulk bulk_;
  std::vector<unsigned> offsets_;
  std::vector<pollfd> fds_;
};

class LibgpiodChip final : public GpioChip {
 public:
  explicit LibgpiodChip(gpiod_chip* chip) : chip_(chip) {}
  ~LibgpiodChip() override { gpiod_chip_close(chip_); }

  std::string name() const override { return gpiod_chip_name(chip_); }
  std::string label() const override { return gpiod_chip_label(chip_); }
  unsigned lineCount() const override { return gpiod_chip_num_lines(chip_); }

  bool lineInfo(unsigned offset, GpioLineInfo& info) override {
    gpiod_line* line = gpiod_chip_get_line(chip_, offset);
    if (line == nullptr) return false;
    gpiod_line_update(line);
    info.offset = offset;
    info.name = gpiod_line_name(line) ? gpiod_line_name(line) : "";
    info.consumer = gpiod_line_consumer(line) ? gpiod_line_consumer(line) : "";
    info.used = gpiod_line_is_used(line);
    info.output = gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT;
    info.activeLow = gpiod_line_active_state(line) == GPIOD_LINE_ACTIVE_STATE_LOW;
    return true;
  }

  std::unique_ptr<GpioLines> requestBothEdges(const std::vector<unsigned>& offsets,
                                              const std::string& consumer, bool activeLow,
                                              std::string& error) override {
    std::string list;
    for (unsigned offset : offsets) list += (list.empty() ? "" : ",") + std::to_string(offset);
    const std::string what = "lines " + list + " of " + name();
    if (offsets.empty() || offsets.size() > GPIOD_LINE_BULK_MAX_LINES) {
      error =
          "cannot request " + what + ": 1.." + std::to_string(GPIOD_LINE_BULK_MAX_LINES) + " lines";
      return nullptr;
    }
    gpiod_line_bulk bulk;
    gpiod_line_bulk_init(&bulk);
    for (unsigned offset : offsets) {
      gpiod_line* line = gpiod_chip_get_line(chip_, offset);
      if (line == nullptr) {
        error = name() + " has no line " + std::to_string(offset) + " (it has 0.." +
                std::to_string(lineCount() - 1) + "; see `pipescan devices`)";
        return nullptr;
      }
      gpiod_line_bulk_add(&bulk, line);
    }
    const int flags = activeLow ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (gpiod_line_request_bulk_both_edges_events_flags(&bulk, consumer.c_str(), flags) < 0) {
      const int code = errno;
      error = "cannot request " + what + " for edge events: " + errnoName(code) +
              (code == EBUSY ? " - another program holds them (`gpioinfo " + name() + "`)"
               : code == EACCES || code == EPERM
                   ? " - run the service in group 'gpio' or fix the udev rule"
                   : "");
      return nullptr;
    }
    return std::make_unique<LibgpiodLines>(bulk, offsets);
  }

 private:
  gpiod_chip* chip_;
};

}  // namespace

std::unique_ptr<GpioChip> LibgpiodChipOpener::open(const std::string& chip, std::string& error) {
  gpiod_chip* handle = gpiod_chip_open_lookup(chip.c_str());
  if (handle == nullptr) {
    const int code = errno;
    error =
        "cannot open GPIO chip '" + chip + "': " + errnoName(code) +
        (code == EACCES || code == EPERM ? " - run the service in group 'gpio' or fix the udev rule"
                                         : " - check the chip name against `pipescan devices`");
    return nullptr;
  }
  return std::make_unique<LibgpiodChip>(handle);
}

}  // namespace pipescan::hardware
