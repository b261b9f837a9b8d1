#include <catch2/catch.hpp>
#include <chrono>
#include <future>
#include <thread>

#include "pipescan/common/input_error.h"
#include "pipescan/service/stall_injector.h"
#include "service/scoped_environment.h"

using pipescan::InputError;
using pipescan::service::parseStallFault;
using pipescan::service::StallFault;
using pipescan::service::StallInjector;
using pipescan::testing::ScopedEnvironment;
using namespace std::chrono_literals;

namespace {

// Waits (bounded) for `threads` stage threads to block in maybeStall.
bool waitForStalled(const StallInjector& injector, int threads) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (injector.stalledThreads() != threads) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

}  // namespace

TEST_CASE("parseStallFault reads STAGE@SECONDS", "[service]") {
  const StallFault fusion = parseStallFault("fusion@2.0", "PIPESCAN_FAULT_STALL");
  CHECK(fusion.stage == "fusion");
  CHECK(fusion.after == 2s);
  CHECK(parseStallFault("capture@0", "X").after == 0s);
  CHECK(parseStallFault("ring_fit-2@0.25", "X").after == 250ms);
  CHECK(parseStallFault("ring_fit-2@0.25", "X").stage == "ring_fit-2");
}

TEST_CASE("parseStallFault names the variable, the value and the form it expects", "[service]") {
  for (const char* bad : {"fusion", "@2", "fusion@", "fusion@-1", "fusion@abc", "fus ion@1",
                          "fusion@nan", "fusion@inf", "fusion@2s", "fusion@2@3"}) {
    INFO(bad);
    CHECK_THROWS_AS(parseStallFault(bad, "PIPESCAN_FAULT_STALL"), InputError);
    CHECK_THROWS_WITH(parseStallFault(bad, "PIPESCAN_FAULT_STALL"),
                      Catch::StartsWith(std::string("PIPESCAN_FAULT_STALL='") + bad + "'") &&
                          Catch::Contains("STAGE@SECONDS"));
  }
}

TEST_CASE("An unarmed injector never stalls", "[service]") {
  StallInjector injector;
  CHECK_FALSE(injector.armed());
  CHECK_FALSE(injector.maybeStall("fusion"));
  CHECK(injector.stalledThreads() == 0);
}

TEST_CASE("An armed injector stalls only its stage, only after its delay", "[service]") {
  StallInjector injector;
  SECTION("before the delay") {
    injector.arm({"fusion", 1h}, std::chrono::steady_clock::now());
    CHECK(injector.armed());
    CHECK_FALSE(injector.maybeStall("fusion"));
  }
  SECTION("after the delay, other stages go on") {
    injector.arm({"fusion", 2s}, std::chrono::steady_clock::now() - 3s);
    CHECK_FALSE(injector.maybeStall("capture"));
    CHECK_FALSE(injector.maybeStall("fusio"));
  }
}

TEST_CASE("A stalled stage blocks until release() and is not stalled again", "[service]") {
  StallInjector injector;
  injector.arm({"fusion", 0s}, std::chrono::steady_clock::now());
  auto first = std::async(std::launch::async, [&] { return injector.maybeStall("fusion"); });
  auto second = std::async(std::launch::async, [&] { return injector.maybeStall("fusion"); });
  REQUIRE(waitForStalled(injector, 2));
  CHECK(first.wait_for(0s) == std::future_status::timeout);  // still blocked

  injector.release();
  CHECK(first.get());  // woke and says it stalled
  CHECK(second.get());
  CHECK(injector.stalledThreads() == 0);
  CHECK_FALSE(injector.armed());
  CHECK_FALSE(injector.maybeStall("fusion"));  // shutdown: never again
}

TEST_CASE("StallInjector arms from PIPESCAN_FAULT_STALL", "[service]") {
  StallInjector injector;
  SECTION("unset or empty: unarmed") {
    ScopedEnvironment fault("PIPESCAN_FAULT_STALL", std::nullopt);
    CHECK_FALSE(injector.armFromEnvironment(std::chrono::steady_clock::now()));
    ScopedEnvironment empty("PIPESCAN_FAULT_STALL", "");
    CHECK_FALSE(injector.armFromEnvironment(std::chrono::steady_clock::now()));
    CHECK_FALSE(injector.armed());
  }
  SECTION("set: armed for that stage") {
    ScopedEnvironment fault("PIPESCAN_FAULT_STALL", "stereo@1.5");
    CHECK(injector.armFromEnvironment(std::chrono::steady_clock::now()));
    REQUIRE(injector.fault());
    CHECK(injector.fault()->stage == "stereo");
    CHECK(injector.fault()->after == 1500ms);
    CHECK_NOTHROW(injector.validateStage({"capture", "stereo", "fusion"}));
    CHECK_THROWS_WITH(injector.validateStage({"capture", "fusion"}),
                      "PIPESCAN_FAULT_STALL='stereo@1.5': there is no stage 'stereo'; the "
                      "stages are capture, fusion");
  }
  SECTION("malformed: InputError before anything starts") {
    ScopedEnvironment fault("PIPESCAN_FAULT_STALL", "stereo");
    CHECK_THROWS_AS(injector.armFromEnvironment(std::chrono::steady_clock::now()), InputError);
    CHECK_FALSE(injector.armed());
  }
}
