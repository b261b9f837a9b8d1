#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <string>

#include "pipescan/service/service_notifier.h"
#include "service/scoped_environment.h"
#include "support/notify_socket.h"
#include "support/temp_dir.h"

using pipescan::service::NotifyResult;
using pipescan::service::ServiceNotifier;
using pipescan::testing::NotifyMessage;
using pipescan::testing::NotifySocket;
using pipescan::testing::ScopedEnvironment;
using namespace std::chrono_literals;

namespace {

// Generous: a datagram on a loaded 2-core box arrives in microseconds; this only bounds a hang.
constexpr auto kArrivalTimeout = 5000ms;

}  // namespace

TEST_CASE("ServiceNotifier without NOTIFY_SOCKET does nothing and says so", "[service]") {
  ScopedEnvironment socket("NOTIFY_SOCKET", std::nullopt);
  ScopedEnvironment usec("WATCHDOG_USEC", std::nullopt);
  ServiceNotifier notifier;
  CHECK_FALSE(notifier.underSystemd());
  CHECK(notifier.describe().find("NOTIFY_SOCKET not set") != std::string::npos);
  CHECK(notifier.ready() == NotifyResult::NotUnderSystemd);
  CHECK(notifier.status("scanning") == NotifyResult::NotUnderSystemd);
  CHECK(notifier.watchdog() == NotifyResult::NotUnderSystemd);
  CHECK(notifier.extendTimeout(10s) == NotifyResult::NotUnderSystemd);
  CHECK(notifier.stopping() == NotifyResult::NotUnderSystemd);
  CHECK(notifier.failedSends() == 0);
  CHECK_FALSE(notifier.watchdogInterval());
  CHECK_FALSE(notifier.watchdogPetInterval());
}

TEST_CASE("ServiceNotifier sends READY, STATUS, WATCHDOG, EXTEND_TIMEOUT and STOPPING in order",
          "[service]") {
  NotifySocket systemd;
  ScopedEnvironment socket("NOTIFY_SOCKET", systemd.path());
  ServiceNotifier notifier;
  REQUIRE(notifier.underSystemd());
  CHECK(notifier.describe().find(systemd.path()) != std::string::npos);

  CHECK(notifier.extendTimeout(30s) == NotifyResult::Sent);
  CHECK(notifier.ready() == NotifyResult::Sent);
  CHECK(notifier.status("scanning at 31 fps\nring 12") == NotifyResult::Sent);
  CHECK(notifier.watchdog() == NotifyResult::Sent);
  CHECK(notifier.stopping() == NotifyResult::Sent);
  CHECK(notifier.failedSends() == 0);

  REQUIRE(
      systemd.waitFor([](const auto& messages) { return messages.size() >= 5; }, kArrivalTimeout));
  const auto messages = systemd.messages();
  REQUIRE(messages.size() == 5);
  CHECK(messages[0].text == "EXTEND_TIMEOUT_USEC=30000000");
  CHECK(messages[1].text == "READY=1");
  CHECK(messages[2].value("STATUS") == "scanning at 31 fps ring 12");  // one line, not two
  CHECK(messages[2].fields.size() == 1);
  CHECK(messages[3].has("WATCHDOG", "1"));
  CHECK(messages[4].has("STOPPING", "1"));
  for (const NotifyMessage& message : messages) {
    CHECK(message.senderPid == ::getpid());  // what NotifyAccess=main checks
  }
  for (std::size_t i = 1; i < messages.size(); ++i) {
    CHECK(messages[i - 1].receivedAt <= messages[i].receivedAt);
  }
}

TEST_CASE("ServiceNotifier reports a send to a vanished socket as failed", "[service]") {
  pipescan::testing::TempDir directory("pipescan-notify-gone");
  ScopedEnvironment socket("NOTIFY_SOCKET", (directory / "no-such-socket").string());
  ServiceNotifier notifier;
  REQUIRE(notifier.underSystemd());
  CHECK(notifier.ready() == NotifyResult::Failed);
  CHECK(notifier.watchdog() == NotifyResult::Failed);
  CHECK(notifier.failedSends() == 2);
  CHECK(notifier.lastErrno() == ENOENT);
}

TEST_CASE("ServiceNotifier reads the watchdog interval systemd sets", "[service]") {
  ScopedEnvironment socket("NOTIFY_SOCKET", std::nullopt);

  SECTION("WatchdogSec=5 for this process: pet every 2.5 s") {
    ScopedEnvironment usec("WATCHDOG_USEC", "5000000");
    ScopedEnvironment pid("WATCHDOG_PID", std::to_string(::getpid()));
    ServiceNotifier notifier;
    REQUIRE(notifier.watchdogInterval());
    CHECK(*notifier.watchdogInterval() == 5s);
    CHECK(*notifier.watchdogPetInterval() == 2500ms);
    CHECK(notifier.watchdogProblem().empty());
  }
  SECTION("no WATCHDOG_PID: the interval applies to whoever reads it") {
    ScopedEnvironment usec("WATCHDOG_USEC", "1000000");
    ScopedEnvironment pid("WATCHDOG_PID", std::nullopt);
    ServiceNotifier notifier;
    REQUIRE(notifier.watchdogInterval());
    CHECK(*notifier.watchdogInterval() == 1s);
  }
  SECTION("the watchdog belongs to another process (e.g. the parent that exec'd us)") {
    ScopedEnvironment usec("WATCHDOG_USEC", "5000000");
    ScopedEnvironment pid("WATCHDOG_PID", std::to_string(::getpid() + 1));
    ServiceNotifier notifier;
    CHECK_FALSE(notifier.watchdogInterval());
    CHECK(notifier.watchdogProblem().empty());
  }
  SECTION("no watchdog") {
    ScopedEnvironment usec("WATCHDOG_USEC", std::nullopt);
    ScopedEnvironment pid("WATCHDOG_PID", std::nullopt);
    ServiceNotifier notifier;
    CHECK_FALSE(notifier.watchdogInterval());
    CHECK(notifier.describe().find("NOTIFY_SOCKET not set") != std::string::npos);
  }
  SECTION("a malformed WATCHDOG_USEC is ignored and explained") {
    ScopedEnvironment usec("WATCHDOG_USEC", "five seconds");
    ScopedEnvironment pid("WATCHDOG_PID", std::to_string(::getpid()));
    ServiceNotifier notifier;
    CHECK_FALSE(notifier.watchdogInterval());
    CHECK(notifier.watchdogProblem().find("WATCHDOG_USEC='five seconds'") != std::string::npos);
  }
}

TEST_CASE("ServiceNotifier describes the watchdog under systemd", "[service]") {
  NotifySocket systemd;
  ScopedEnvironment socket("NOTIFY_SOCKET", systemd.path());
  ScopedEnvironment usec("WATCHDOG_USEC", "5000000");
  ScopedEnvironment pid("WATCHDOG_PID", std::to_string(::getpid()));
  ServiceNotifier notifier;
  CHECK(notifier.describe() == "systemd notifications to " + systemd.path() +
                                   ", watchdog every 5.000 s (pet every 2.500 s)");
}
