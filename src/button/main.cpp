// pipescan-button: a short press of the robot's push button starts or stops the scanning
// service, a long press stops it (hardware::ButtonService; systemd/pipescan-button.service).
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>

#include "pipescan/common/input_error.h"
#include "pipescan/common/log.h"
#include "pipescan/config/daemon_config.h"
#include "pipescan/daemon/options_from_config.h"
#include "pipescan/hardware/button_service.h"
#include "pipescan/hardware/clock.h"
#include "pipescan/hardware/libgpiod_chip.h"
#include "pipescan/hardware/systemd_unit_control.h"
#include "pipescan/service/service_notifier.h"
#include "pipescan/service/shutdown_signals.h"

namespace {

constexpr const char* kUsage = R"(usage: pipescan-button [--config FILE] [--bus ADDRESS]

Watches the push button ([button] chip, line, active_low, debounce_ms, long_press_ms in FILE)
and drives the scanning unit ([button] unit, default pipescand.service) through systemd:
  short press (released before long_press_ms): start it, or stop it when it is running
  long press (held long_press_ms):             stop it (never starts a scan)

  --config FILE    pipescand's TOML configuration (default /etc/pipescan/pipescand.toml)
  --bus ADDRESS    a D-Bus address instead of the system bus (for tests)
  --help           this text
)";

// The service's lines (presses, unit calls, GPIO faults): the common logger's, at notice so that
// the journal keeps them at the default level.
void logLine(const std::string& line) {
  PIPESCAN_LOG(Hardware, Notice, "%s", line.c_str());
}

// [log] of the shared config: the levels the daemon runs with apply to the button too.
void applyLogLevels(const pipescan::config::LogConfig& levels) {
  for (const pipescan::log::Category category : pipescan::log::kCategories) {
    pipescan::log::setLevel(category, levels.levelOf(category));
  }
}

}  // namespace

int main(int argc, char** argv) {
  pipescan::log::initialize("pipescan-button");  // plain lines, or the journal's under systemd
  std::string file = "/etc/pipescan/pipescand.toml";
  std::string bus;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    if (argument == "--help" || argument == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if ((argument == "--config" || argument == "--bus") && i + 1 < argc) {
      (argument == "--config" ? file : bus) = argv[++i];
    } else {
      std::fprintf(stderr, "pipescan-button: unknown or incomplete argument '%s'\n\n%s", argv[i],
                   kUsage);
      return 2;
    }
  }
  try {
    pipescan::service::ShutdownSignals signals;  // before any thread
    pipescan::service::ServiceNotifier notifier;
    const pipescan::config::DaemonConfig config = pipescan::config::loadDaemonConfig(file);
    applyLogLevels(config.log);
    std::string error;
    auto units = pipescan::hardware::SystemdUnitControl::connect(bus, error);
    if (!units) {
      PIPESCAN_LOG(Service, Error, "%s", error.c_str());
      return 1;
    }
    pipescan::hardware::LibgpiodChipOpener opener;
    pipescan::hardware::MonotonicClock clock;
    pipescan::hardware::ButtonService button(
        opener, *units, pipescan::daemon::buttonOptions(config.button), clock, logLine);
    if (!button.open(error)) {
      // Not fatal: the chip may appear later (a driver loading late); step() retries.
      logLine("button: " + error + "; retrying");
    } else {
      logLine("button: watching line " + std::to_string(config.button.line) + " of " +
              config.button.chip + " for " + config.button.unit);
    }
    notifier.ready();
    notifier.status("watching the button for " + config.button.unit);
    while (!signals.wait(std::chrono::nanoseconds(0))) {
      button.step(std::chrono::milliseconds(200));
    }
    notifier.stopping();
    return 0;
  } catch (const pipescan::InputError& error) {
    PIPESCAN_LOG(Config, Error, "%s", error.what());
    return 2;
  } catch (const std::exception& error) {
    PIPESCAN_LOG(Service, Error, "%s", error.what());
    return 1;
  }
}
