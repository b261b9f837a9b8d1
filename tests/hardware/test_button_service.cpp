// pipescan-button's logic end to end without hardware: an emulated GPIO line, a private
// dbus-daemon and a stand-in for systemd's Manager that records StartUnit/StopUnit.
#include <memory>

#include <catch2/catch.hpp>

#include "emulated_gpio.h"
#include "manual_clock.h"
#include "pipescan/hardware/button_service.h"
#include "pipescan/hardware/systemd_unit_control.h"
#include "private_dbus.h"

using namespace pipescan;
using namespace pipescan::hardware;
using namespace pipescan::hardware::testing;
using Catch::Matchers::Contains;

namespace {

constexpr std::int64_t kMs = 1'000'000;

struct ButtonBench {
  ButtonBench()
      : gpio(std::make_shared<EmulatedGpio>("gpiochip0", "pinctrl-emulated",
                                            std::vector<std::string>{"ENC_A", "ENC_B", "BUTTON"})),
        manager(bus.address(), "pipescand.service") {
    opener.add(gpio);
    config.chip = "gpiochip0";
    config.line = 2;
    config.unit = "pipescand.service";
  }
  /// Presses for `heldMs` (with contact bounce) starting now; steps the service through it.
  void press(ButtonService& service, int heldMs) {
    const std::int64_t start = clock.nowNs();
    const std::vector<std::pair<std::int64_t, bool>> edges = {
        {start, true},
        {start + 2 * kMs, false},  // contact bounce
        {start + 3 * kMs, true},
        {start + heldMs * kMs, false},
        {start + heldMs * kMs + 1 * kMs, true},  // release bounce
        {start + heldMs * kMs + 2 * kMs, false},
    };
    // Time passes in 1 ms steps; the line's edges happen when their time comes.
    std::size_t next = 0;
    for (int t = 0; t <= heldMs + 100; ++t) {
      clock.advance(kMs);
      while (next < edges.size() && edges[next].first <= clock.nowNs()) {
        gpio->setLevel(2, edges[next].second, edges[next].first);
        ++next;
      }
      service.step(std::chrono::nanoseconds(0));
    }
  }
  PrivateDbus bus;
  std::shared_ptr<EmulatedGpio> gpio;
  EmulatedGpioOpener opener;
  FakeSystemdManager manager;
  ManualClock clock{5'000 * kMs};
  ButtonOptions config;
  std::vector<std::string> log;
};

}  // namespace

TEST_CASE("systemd unit control talks to the Manager on an injected bus") {
  ButtonBench bench;
  REQUIRE_FALSE(bench.bus.address().empty());
  REQUIRE(bench.manager.ready());
  std::string error;
  auto units = SystemdUnitControl::connect(bench.bus.address(), error);
  REQUIRE(units);
  CHECK(units->activeState("pipescand.service", error) == "inactive");
  CHECK(units->startUnit("pipescand.service", error));
  CHECK(units->activeState("pipescand.service", error) == "active");
  CHECK(units->stopUnit("pipescand.service", error));
  CHECK(units->activeState("other.service", error) == "inactive");  // NoSuchUnit: not loaded
  CHECK(bench.manager.calls() == std::vector<std::string>{"StartUnit pipescand.service replace",
                                                          "StopUnit pipescand.service replace"});
  bench.manager.denyNextStart();
  CHECK_FALSE(units->startUnit("pipescand.service", error));
  CHECK_THAT(error, Contains("StartUnit pipescand.service failed") && Contains("AccessDenied"));
  auto nowhere = SystemdUnitControl::connect("unix:path=/nonexistent/bus", error);
  CHECK_FALSE(nowhere);
  CHECK_THAT(error, Contains("cannot connect to unix:path=/nonexistent/bus"));
}

TEST_CASE("button: a short press toggles the unit, a long press stops it") {
  ButtonBench bench;
  REQUIRE(bench.manager.ready());
  std::string error;
  auto units = SystemdUnitControl::connect(bench.bus.address(), error);
  REQUIRE(units);
  ButtonService service(bench.opener, *units, bench.config, bench.clock,
                        [&](const std::string& line) { bench.log.push_back(line); });
  REQUIRE(service.open(error));

  bench.press(service, 200);  // short: inactive -> start
  CHECK(bench.manager.calls() == std::vector<std::string>{"StartUnit pipescand.service replace"});
  CHECK(bench.manager.state() == "active");
  bench.press(service, 300);  // short: active -> stop
  CHECK(bench.manager.calls().size() == 2);
  CHECK(bench.manager.calls().back() == "StopUnit pipescand.service replace");
  bench.manager.setState("failed");
  bench.press(service, 100);  // a failed daemon starts again
  CHECK(bench.manager.calls().back() == "StartUnit pipescand.service replace");
  bench.press(service, 2000);  // long: stop, and no toggle on release
  CHECK(bench.manager.calls().size() == 4);
  CHECK(bench.manager.calls().back() == "StopUnit pipescand.service replace");
  bench.press(service, 2000);  // long again while inactive: still only stop
  CHECK(bench.manager.calls().size() == 5);
  CHECK(bench.manager.calls().back() == "StopUnit pipescand.service replace");
  CHECK(service.counters().shortPresses == 3);
  CHECK(service.counters().longPresses == 2);
  CHECK(service.counters().errors == 0);
  REQUIRE_FALSE(bench.log.empty());
  CHECK_THAT(bench.log.front(), Contains("short press: starting pipescand.service"));

  // A glitch shorter than the debounce time does nothing.
  bench.gpio->setLevel(2, true, bench.clock.nowNs());
  bench.gpio->setLevel(2, false, bench.clock.nowNs() + 10 * kMs);
  for (int t = 0; t < 10; ++t) {
    bench.clock.advance(10 * kMs);
    service.step(std::chrono::nanoseconds(0));
  }
  CHECK(bench.manager.calls().size() == 5);
}

TEST_CASE("button: a refused call is logged and counted, a lost chip is retried") {
  ButtonBench bench;
  REQUIRE(bench.manager.ready());
  std::string error;
  auto units = SystemdUnitControl::connect(bench.bus.address(), error);
  REQUIRE(units);
  ButtonService service(bench.opener, *units, bench.config, bench.clock,
                        [&](const std::string& line) { bench.log.push_back(line); });
  REQUIRE(service.open(error));
  bench.manager.denyNextStart();
  bench.press(service, 150);
  CHECK(service.counters().errors == 1);
  CHECK_THAT(bench.log.back(), Contains("AccessDenied"));

  bench.gpio->unplug();
  CHECK_FALSE(service.step(std::chrono::nanoseconds(0)));
  CHECK(service.counters().gpioFaults == 1);
  CHECK_THAT(bench.log.back(), Contains("lost line 2 of gpiochip0"));
  bench.gpio->replug();
  bench.clock.advance(1'100 * kMs);  // past the first back-off
  CHECK(service.step(std::chrono::nanoseconds(0)));
  bench.press(service, 150);
  CHECK(bench.manager.calls().back() == "StartUnit pipescand.service replace");
}
