#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "pipescan/service/shutdown_signals.h"

using pipescan::service::ShutdownSignals;
using namespace std::chrono_literals;

namespace {

bool blockedHere(int signal) {
  sigset_t mask;
  pthread_sigmask(SIG_BLOCK, nullptr, &mask);
  return sigismember(&mask, signal) == 1;
}

bool pending(int signal) {
  sigset_t set;
  sigpending(&set);
  return sigismember(&set, signal) == 1;
}

}  // namespace

TEST_CASE("ShutdownSignals returns SIGTERM and SIGINT sent to the thread or the process",
          "[service]") {
  ShutdownSignals signals;
  CHECK_FALSE(signals.wait(0s));
  CHECK_FALSE(signals.received());

  REQUIRE(::raise(SIGTERM) == 0);  // thread-directed
  CHECK(signals.wait(5s) == SIGTERM);
  REQUIRE(::kill(::getpid(), SIGINT) == 0);  // process-directed, like systemctl stop's SIGTERM
  CHECK(signals.wait(5s) == SIGINT);
  CHECK(signals.received() == SIGTERM);  // the first one
  CHECK_FALSE(signals.wait(0s));
}

TEST_CASE("ShutdownSignals times out when no signal comes", "[service]") {
  ShutdownSignals signals;
  const auto start = std::chrono::steady_clock::now();
  CHECK_FALSE(signals.wait(50ms));
  CHECK(std::chrono::steady_clock::now() - start >= 50ms);
}

TEST_CASE("Threads started after ShutdownSignals leave the signals to the main loop", "[service]") {
  ShutdownSignals signals;
  REQUIRE(blockedHere(SIGTERM));
  bool workerBlocksTerm = false;
  bool workerBlocksInt = false;
  std::thread worker([&] {
    workerBlocksTerm = blockedHere(SIGTERM);
    workerBlocksInt = blockedHere(SIGINT);
  });
  worker.join();
  CHECK(workerBlocksTerm);
  CHECK(workerBlocksInt);

  // With a stage thread alive, the process-directed signal still reaches wait().
  std::thread stage([] { std::this_thread::sleep_for(100ms); });
  REQUIRE(::kill(::getpid(), SIGTERM) == 0);
  CHECK(signals.wait(5s) == SIGTERM);
  stage.join();
}

TEST_CASE("ShutdownSignals discards what is pending and restores the mask", "[service]") {
  REQUIRE_FALSE(blockedHere(SIGTERM));  // Catch2 runs tests with the signals unblocked
  {
    ShutdownSignals signals;
    REQUIRE(::raise(SIGTERM) == 0);
    REQUIRE(pending(SIGTERM));
  }
  CHECK_FALSE(pending(SIGTERM));  // and the process is still alive to check it
  CHECK_FALSE(blockedHere(SIGTERM));
  CHECK_FALSE(blockedHere(SIGINT));
}
