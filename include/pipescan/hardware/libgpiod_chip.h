#pragma once

#include "pipescan/hardware/gpio_chip.h"

namespace pipescan::hardware {

/// Production GpioChipOpener over the libgpiod 1.6 C API (gpiod_chip_open_lookup,
/// gpiod_line_request_bulk_both_edges_events_flags, event fds polled with poll(2) and read with
/// gpiod_line_event_read_fd_multiple; each line has its own kernel event queue of 16 events, so
/// the reader must drain them promptly: EncoderReader runs its own thread). Thread-safe.
class LibgpiodChipOpener final : public GpioChipOpener {
 public:
  std::unique_ptr<GpioChip> open(const std::string& chip, std::string& error) override;
};

}  // namespace pipescan::hardware
