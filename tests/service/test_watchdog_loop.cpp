// The daemon's supervision loop in miniature: a stage thread beats, an injected stall hangs it,
// the main loop stops petting the watchdog and names the stage; release() lets it stop.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "pipescan/service/service_notifier.h"
#include "pipescan/service/stage_supervisor.h"
#include "pipescan/service/stall_injector.h"
#include "service/scoped_environment.h"
#include "support/notify_socket.h"

using namespace pipescan::service;
using pipescan::testing::NotifySocket;
using pipescan::testing::ScopedEnvironment;
using namespace std::chrono_literals;

TEST_CASE("The watchdog is fed until an injected stall, then the stage is named", "[service]") {
  NotifySocket systemd;
  ScopedEnvironment socket("NOTIFY_SOCKET", systemd.path());
  ServiceNotifier notifier;
  StageSupervisor supervisor({200ms});
  StageHeartbeat& fusion = supervisor.registerStage("fusion");
  supervisor.registerStage("publish");  // idle all along: must not be blamed
  StallInjector injector;
  injector.arm({"fusion", 20ms}, StageSupervisor::Clock::now());

  std::thread stage([&] {
    for (;;) {
      fusion.setWaiting(2);  // a source that keeps delivering
      if (injector.maybeStall("fusion")) break;
      fusion.beat(2);
      std::this_thread::sleep_for(1ms);
    }
    fusion.setWaiting(0);
  });

  notifier.ready();
  std::optional<SupervisorVerdict> stalled;
  const auto giveUp = StageSupervisor::Clock::now() + 10s;  // only bounds a broken build
  while (!stalled && StageSupervisor::Clock::now() < giveUp) {
    SupervisorVerdict verdict = supervisor.check(StageSupervisor::Clock::now());
    if (verdict.healthy()) {
      notifier.watchdog();
    } else if (injector.stalledThreads() == 1) {
      // (Unhealthy without the injected stall means the box starved the stage thread for
      // 200 ms before the stall; it is not petted then either, and the loop goes on.)
      notifier.status(verdict.describe());
      stalled = std::move(verdict);
    }
    std::this_thread::sleep_for(10ms);
  }
  REQUIRE(stalled);
  REQUIRE(stalled->stalled.size() == 1);
  CHECK(stalled->stalled[0].stage == "fusion");
  CHECK(stalled->stalled[0].waiting == 2);
  CHECK(injector.stalledThreads() == 1);

  injector.release();  // shutdown: the hung stage lets go and the thread ends
  stage.join();
  notifier.stopping();

  REQUIRE(systemd.waitFor(
      [](const auto& messages) {
        return !messages.empty() && messages.back().has("STOPPING", "1");
      },
      5000ms));
  const auto messages = systemd.messages();
  CHECK(messages.front().has("READY", "1"));
  const auto& status = messages[messages.size() - 2];
  CHECK(status.value("STATUS").value_or("").find("stage 'fusion' made no progress for") == 0);
  for (std::size_t i = 1; i + 2 < messages.size(); ++i) {
    CHECK(messages[i].has("WATCHDOG", "1"));  // pets only before the stall was seen
  }
}
