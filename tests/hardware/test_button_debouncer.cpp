// ButtonDebouncer: press and release after debounceMs stable, bounce ignored, long press once.
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/hardware/button_debouncer.h"

using pipescan::hardware::ButtonDebouncer;
using pipescan::hardware::ButtonEvent;
using Kind = ButtonEvent::Kind;

namespace {

constexpr std::int64_t kMs = 1'000'000;

std::vector<ButtonEvent> drain(ButtonDebouncer& debouncer) {
  std::vector<ButtonEvent> events;
  ButtonEvent event;
  while (debouncer.nextEvent(event)) events.push_back(event);
  return events;
}

}  // namespace

TEST_CASE("debouncer reports a bouncy short press once, after it is stable") {
  ButtonDebouncer debouncer(30, 1500);
  debouncer.edge(true, 100 * kMs);
  debouncer.edge(false, 102 * kMs);  // contact bounce
  debouncer.edge(true, 103 * kMs);
  debouncer.advance(120 * kMs);
  CHECK(drain(debouncer).empty());  // not yet stable for 30 ms
  CHECK(debouncer.nextDeadlineNs() == 133 * kMs);
  debouncer.advance(133 * kMs);
  auto events = drain(debouncer);
  REQUIRE(events.size() == 1);
  CHECK(events[0].kind == Kind::Pressed);
  CHECK(events[0].timestampNs == 133 * kMs);
  debouncer.edge(false, 400 * kMs);
  debouncer.edge(true, 401 * kMs);
  debouncer.edge(false, 405 * kMs);
  debouncer.advance(500 * kMs);
  events = drain(debouncer);
  REQUIRE(events.size() == 2);
  CHECK(events[0].kind == Kind::Released);
  CHECK(events[0].timestampNs == 435 * kMs);
  CHECK(events[1].kind == Kind::ShortPress);
}

TEST_CASE("debouncer ignores a glitch shorter than the debounce time") {
  ButtonDebouncer debouncer(30, 1500);
  debouncer.edge(true, 10 * kMs);
  debouncer.edge(false, 25 * kMs);
  debouncer.advance(1000 * kMs);
  CHECK(drain(debouncer).empty());
  CHECK_FALSE(debouncer.pressed());
}

TEST_CASE("debouncer fires a long press once while held and no short press on release") {
  ButtonDebouncer debouncer(30, 1500);
  debouncer.edge(true, 0);
  debouncer.advance(40 * kMs);
  REQUIRE(drain(debouncer).size() == 1);
  CHECK(debouncer.nextDeadlineNs() == 1500 * kMs);
  debouncer.advance(1499 * kMs);
  CHECK(drain(debouncer).empty());
  debouncer.advance(1500 * kMs);
  auto events = drain(debouncer);
  REQUIRE(events.size() == 1);
  CHECK(events[0].kind == Kind::LongPress);
  debouncer.advance(5000 * kMs);
  CHECK(drain(debouncer).empty());
  debouncer.edge(false, 6000 * kMs);
  debouncer.advance(6100 * kMs);
  events = drain(debouncer);
  REQUIRE(events.size() == 1);
  CHECK(events[0].kind == Kind::Released);
}

TEST_CASE("debouncer: a button held at start is no press until released and pressed again") {
  ButtonDebouncer debouncer(30, 1500, true, 0);
  debouncer.advance(10'000 * kMs);
  CHECK(drain(debouncer).empty());
  debouncer.edge(false, 10'000 * kMs);
  debouncer.advance(10'100 * kMs);
  auto events = drain(debouncer);
  REQUIRE(events.size() == 1);
  CHECK(events[0].kind == Kind::Released);
}
