#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pipescan/hardware/button_debouncer.h"
#include "pipescan/hardware/clock.h"
#include "pipescan/hardware/gpio_chip.h"
#include "pipescan/hardware/retry_backoff.h"
#include "pipescan/hardware/unit_control.h"

namespace pipescan::hardware {

/// Counters of the button service.
struct ButtonCounters {
  std::uint64_t shortPresses = 0, longPresses = 0;
  std::uint64_t starts = 0, stops = 0;  ///< StartUnit / StopUnit calls that succeeded.
  std::uint64_t errors = 0;             ///< Bus calls that failed.
  std::uint64_t gpioFaults = 0;
};

/// The button's line and what it drives. Must be valid (the config reader checks the ranges,
/// naming the keys): debounceMs 1..1000, longPressMs 100..10000.
struct ButtonOptions {
  std::string chip = "gpiochip0";
  unsigned line = 2;
  bool activeLow = true;
  int debounceMs = 30;
  int longPressMs = 1500;
  std::string unit = "pipescand.service";  ///< What a press starts and stops.
  /// How a message names the button's settings `setting` ("chip, line"): the edge names the
  /// config keys (daemon/options_from_config.h). Empty: "button setting chip, line".
  std::function<std::string(const std::string& setting)> nameSetting;
};

/// pipescan-button's logic: watches the button's line (both-edge events, active-low as
/// configured), debounces it (ButtonDebouncer) and drives the scanning unit through UnitControl:
///   short press: toggles - StopUnit when the unit is active, activating or reloading, else
///                StartUnit (so a failed or stopped daemon starts again);
///   long press:  StopUnit, always: a safe "stop whatever it is doing" that cannot start a scan.
/// Mode "replace" for both. A lost GPIO chip is retried with back-off. `log` receives one line
/// per action or error (the executable writes them to the journal). Bound to one thread.
class ButtonService {
 public:
  ButtonService(GpioChipOpener& opener, UnitControl& units, ButtonOptions options, Clock& clock,
                std::function<void(const std::string&)> log);

  /// Opens the chip and requests the line; false with `error` saying why.
  bool open(std::string& error);
  /// One round: waits for edges at most `maxWait` (less when the debouncer has a deadline),
  /// feeds them, and acts on the debounced events. Returns false on a GPIO fault (then the
  /// next call retries after the back-off).
  bool step(std::chrono::nanoseconds maxWait);
  /// Steps until `stop` is set (checked at least every 200 ms).
  void run(const std::atomic<bool>& stop);

  const ButtonCounters& counters() const { return counters_; }
  bool pressed() const { return debouncer_.pressed(); }

 private:
  void act(const ButtonEvent& event);
  void fault(const std::string& why);
  std::string settingName(const std::string& setting) const;

  GpioChipOpener& opener_;
  UnitControl& units_;
  ButtonOptions options_;
  Clock& clock_;
  std::function<void(const std::string&)> log_;
  std::unique_ptr<GpioChip> chip_;
  std::unique_ptr<GpioLines> line_;
  ButtonDebouncer debouncer_;
  RetryBackoff backoff_;
  std::vector<GpioEdgeEvent> events_;
  std::vector<int> levels_;
  ButtonCounters counters_;
};

}  // namespace pipescan::hardware
