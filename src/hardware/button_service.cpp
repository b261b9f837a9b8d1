#include "pipescan/hardware/button_service.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace pipescan::hardware {

namespace {

constexpr int kEventBatch = 16;

}  // namespace

ButtonService::ButtonService(GpioChipOpener& opener, UnitControl& units, ButtonOptions options,
                             Clock& clock, std::function<void(const std::string&)> log)
    : opener_(opener),
      units_(units),
      options_(std::move(options)),
      clock_(clock),
      log_(std::move(log)),
      debouncer_(options_.debounceMs, options_.longPressMs),
      events_(kEventBatch) {}

std::string ButtonService::settingName(const std::string& setting) const {
  return options_.nameSetting ? options_.nameSetting(setting) : "button setting " + setting;
}

bool ButtonService::open(std::string& error) {
  line_.reset();
  chip_ = opener_.open(options_.chip, error);
  if (!chip_) {
    error += " (" + settingName("chip") + ")";
    return false;
  }
  line_ = chip_->requestBothEdges({options_.line}, "pipescan-button", options_.activeLow, error);
  if (!line_) {
    error += " (" + settingName("chip, line") + ")";
    return false;
  }
  if (!line_->levels(levels_) || levels_.size() != 1) {
    error = "cannot read line " + std::to_string(options_.line) + " of " + options_.chip + ": " +
            std::strerror(errno);
    line_.reset();
    return false;
  }
  // A button held while the service (re)starts is not a press: wait for its release.
  debouncer_ =
      ButtonDebouncer(options_.debounceMs, options_.longPressMs, levels_[0] != 0, clock_.nowNs());
  backoff_.succeeded();
  return true;
}

void ButtonService::fault(const std::string& why) {
  line_.reset();
  chip_.reset();
  ++counters_.gpioFaults;
  const std::int64_t delay = backoff_.failed(clock_.nowNs());
  if (log_) {
    log_("button: " + why + "; retrying in " + std::to_string(delay / 1'000'000'000) + " s");
  }
}

void ButtonService::act(const ButtonEvent& event) {
  std::string error;
  if (event.kind == ButtonEvent::Kind::ShortPress) {
    ++counters_.shortPresses;
    const std::string state = units_.activeState(options_.unit, error);
    if (state.empty()) {
      ++counters_.errors;
      if (log_) log_("button: short press, but " + error);
      return;
    }
    const bool running = state == "active" || state == "activating" || state == "reloading";
    const bool ok =
        running ? units_.stopUnit(options_.unit, error) : units_.startUnit(options_.unit, error);
    if (!ok) {
      ++counters_.errors;
      if (log_) log_("button: " + error);
      return;
    }
    ++(running ? counters_.stops : counters_.starts);
    if (log_) {
      log_("button: short press: " + std::string(running ? "stopping " : "starting ") +
           options_.unit + " (was " + state + ")");
    }
  } else if (event.kind == ButtonEvent::Kind::LongPress) {
    ++counters_.longPresses;
    if (!units_.stopUnit(options_.unit, error)) {
      ++counters_.errors;
      if (log_) log_("button: " + error);
      return;
    }
    ++counters_.stops;
    if (log_) log_("button: long press: stopping " + options_.unit);
  }
}

bool ButtonService::step(std::chrono::nanoseconds maxWait) {
  if (!line_) {
    if (!backoff_.due(clock_.nowNs())) {
      clock_.sleepForNs(
          std::min<std::int64_t>(maxWait.count(), backoff_.nextAttemptNs() - clock_.nowNs()));
      return false;
    }
    std::string error;
    if (!open(error)) {
      fault(error);
      return false;
    }
    if (log_)
      log_("button: watching line " + std::to_string(options_.line) + " of " + options_.chip);
  }
  const std::int64_t nowNs = clock_.nowNs();
  const std::int64_t untilDeadline = debouncer_.nextDeadlineNs() - nowNs;
  const std::int64_t waitNs = std::clamp<std::int64_t>(untilDeadline, 0, maxWait.count());
  const int ready = line_->wait(std::chrono::nanoseconds(waitNs));
  if (ready < 0) {
    fault("lost line " + std::to_string(options_.line) + " of " + options_.chip + " (" +
          std::strerror(errno) + ")");
    return false;
  }
  if (ready > 0) {
    const int count = line_->read(events_.data(), kEventBatch);
    if (count < 0) {
      fault("reading line " + std::to_string(options_.line) + " failed (" + std::strerror(errno) +
            ")");
      return false;
    }
    for (int i = 0; i < count; ++i) {
      debouncer_.edge(events_[static_cast<std::size_t>(i)].rising,
                      events_[static_cast<std::size_t>(i)].timestampNs);
    }
  }
  debouncer_.advance(clock_.nowNs());
  ButtonEvent event;
  while (debouncer_.nextEvent(event)) act(event);
  return true;
}

void ButtonService::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) step(std::chrono::milliseconds(200));
}

}  // namespace pipescan::hardware
