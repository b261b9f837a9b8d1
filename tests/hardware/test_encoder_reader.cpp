// EncoderReader on an emulated chip: edges with kernel timestamps decoded on its own thread,
// counts at a frame time, bounce and illegal transitions, a lost chip that comes back.
#include <chrono>
#include <memory>

#include <catch2/catch.hpp>

#include "emulated_gpio.h"
#include "manual_clock.h"
#include "pipescan/hardware/encoder_reader.h"
#include "quadrature_signal.h"

using namespace pipescan::hardware;
using namespace pipescan::hardware::testing;
using Catch::Matchers::Contains;

namespace {

struct Bench {
  Bench()
      : gpio(std::make_shared<EmulatedGpio>("gpiochip0", "pinctrl-emulated",
                                            std::vector<std::string>{"ENC_A", "ENC_B", "BTN"})) {
    opener.add(gpio);
    options.chip = "gpiochip0";
    options.lineA = 0;
    options.lineB = 1;
    options.retryInitialNs = 1'000'000;  // 1 ms on the manual clock
    options.mmPerCount = 0.05;
  }
  std::shared_ptr<EmulatedGpio> gpio;
  EmulatedGpioOpener opener;
  EncoderReaderOptions options;
  ManualClock clock;
};

}  // namespace

TEST_CASE("encoder reader decodes edges on its thread and interpolates at frame times") {
  Bench bench;
  EncoderReader reader(bench.opener, bench.options, bench.clock);
  reader.start();
  REQUIRE_FALSE(reader.health().faulted);
  CHECK_THAT(reader.health().state, Contains("counting"));
  driveQuadrature(*bench.gpio, 0, 1, 0, 100, 1'000'000'000, 2'000'000'000);  // 100 counts in 1 s
  REQUIRE(bench.gpio->waitUntilConsumed());
  CHECK(reader.health().counts == 100);
  CHECK(reader.countsAt(1'500'000'000).counts == Approx(50.0));
  CHECK(reader.countsAt(1'505'000'000).counts == Approx(50.5));
  CHECK(reader.countsAt(3'000'000'000).counts == Approx(100.0));
  CHECK(reader.distanceMmAt(1'500'000'000) == Approx(2.5));                   // 50 counts x 0.05 mm
  driveQuadrature(*bench.gpio, 0, 1, 100, 60, 2'000'000'000, 2'400'000'000);  // and back 40
  REQUIRE(bench.gpio->waitUntilConsumed());
  CHECK(reader.health().counts == 60);
  CHECK(reader.countsAt(2'200'000'000).counts == Approx(80.0));
  CHECK(reader.health().illegalTransitions == 0);
  reader.stop();
}

TEST_CASE("encoder reader merges the two lines' events by timestamp") {
  Bench bench;
  EncoderReader reader(bench.opener, bench.options, bench.clock);
  REQUIRE(reader.open());
  // One read returns them in line order (A's queue, then B's): the merge restores time order.
  bench.gpio->pushEvent({0, true, 1'000});   // 00 -> 10
  bench.gpio->pushEvent({0, false, 3'000});  // 11 -> 01
  bench.gpio->pushEvent({1, true, 2'000});   // 10 -> 11
  bench.gpio->pushEvent({1, false, 4'000});  // 01 -> 00
  REQUIRE(reader.pollOnce(std::chrono::milliseconds(10)) == 4);
  CHECK(reader.health().counts == 4);
  CHECK(reader.health().illegalTransitions == 0);
}

TEST_CASE("encoder reader: bounce cancels, a missed edge is counted as illegal") {
  Bench bench;
  EncoderReader reader(bench.opener, bench.options, bench.clock);
  REQUIRE(reader.open());
  bench.gpio->pushEvent({0, true, 1'000});
  bench.gpio->pushEvent({0, false, 1'050});  // bounce
  bench.gpio->pushEvent({0, true, 1'100});
  REQUIRE(reader.pollOnce(std::chrono::milliseconds(10)) == 3);
  CHECK(reader.health().counts == 1);
  CHECK(reader.health().illegalTransitions == 0);
  bench.gpio->pushEvent({0, true, 2'000});  // A rises while high: a falling edge was missed
  REQUIRE(reader.pollOnce(std::chrono::milliseconds(10)) == 1);
  CHECK(reader.health().illegalTransitions == 1);
  CHECK(reader.health().counts == 1);
}

TEST_CASE("encoder reader reports a busy line and a lost chip, and recovers") {
  Bench bench;
  bench.gpio->holdLine(1, "other-program");
  EncoderReader busy(bench.opener, bench.options, bench.clock);
  CHECK_FALSE(busy.open());
  CHECK(busy.health().faulted);
  CHECK_THAT(busy.health().state, Contains("busy") && Contains("other-program"));

  Bench fresh;
  EncoderReader reader(fresh.opener, fresh.options, fresh.clock);
  REQUIRE(reader.open());
  driveQuadrature(*fresh.gpio, 0, 1, 0, 10, 1'000, 10'000);
  REQUIRE(reader.pollOnce(std::chrono::milliseconds(10)) == 10);
  fresh.gpio->unplug();
  CHECK(reader.pollOnce(std::chrono::milliseconds(10)) == -1);
  CHECK(reader.health().faulted);
  CHECK_THAT(reader.health().state, Contains("reconnecting: lost gpiochip0 (ENODEV)"));
  CHECK(reader.health().faults == 1);
  fresh.clock.advance(2'000'000);
  CHECK(reader.pollOnce(std::chrono::milliseconds(1)) == -1);  // still gone: ENOENT
  fresh.gpio->replug();
  fresh.clock.advance(10'000'000);
  CHECK(reader.pollOnce(std::chrono::milliseconds(1)) == 0);  // reopened, no edges yet
  CHECK_FALSE(reader.health().faulted);
  CHECK(reader.health().reconnects == 1);
  CHECK(reader.health().counts == 10);  // carries on from where it stopped
}
