#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include "pipescan/pipeline/wake_event.h"

using pipescan::pipeline::WakeEvent;
using namespace std::chrono_literals;

namespace {

using Clock = std::chrono::steady_clock;

// Long enough that only a lost wake-up (or a box frozen for seconds) reaches it.
constexpr auto kNeverReached = 10s;

// Waits until `event` has a thread inside waitFor(), so that the next notify() finds it.
void awaitWaiter(const WakeEvent& event) {
  const auto giveUp = Clock::now() + kNeverReached;
  while (event.waiters() == 0 && Clock::now() < giveUp) std::this_thread::yield();
  REQUIRE(event.waiters() == 1);
}

}  // namespace

TEST_CASE("A notify with nobody waiting makes no system call") {
  WakeEvent event;
  const std::uint32_t before = event.generation();
  for (int i = 0; i < 10000; ++i) event.notify();
  CHECK(event.generation() == before + 10000);
  CHECK(event.kernelWakes() == 0);
}

TEST_CASE("A waiting thread wakes up when notified, through one system call") {
  WakeEvent event;
  std::atomic<bool> woken{false};
  std::thread waiter([&] {
    const std::uint32_t generation = event.generation();
    woken = event.waitFor(generation, kNeverReached);
  });
  awaitWaiter(event);
  const auto notified = Clock::now();
  event.notify();
  waiter.join();
  CHECK(woken);
  CHECK(Clock::now() - notified < kNeverReached / 2);
  CHECK(event.kernelWakes() == 1);
  CHECK(event.waiters() == 0);
}

TEST_CASE("waitFor returns at once when notify came after the generation was read") {
  WakeEvent event;
  const std::uint32_t generation = event.generation();
  event.notify();
  const auto started = Clock::now();
  CHECK(event.waitFor(generation, kNeverReached));
  CHECK(Clock::now() - started < 1s);
  CHECK(event.kernelWakes() == 0);
}

TEST_CASE("waitFor without a notify times out after its timeout") {
  WakeEvent event;
  const auto started = Clock::now();
  CHECK_FALSE(event.waitFor(event.generation(), 30ms));
  CHECK(Clock::now() - started >= 30ms);
  CHECK_FALSE(event.waitFor(event.generation(), 0ms));
}

TEST_CASE("Every waiter wakes up on one notify") {
  WakeEvent event;
  const std::uint32_t generation = event.generation();
  std::atomic<int> woken{0};
  std::thread first([&] { woken += event.waitFor(generation, kNeverReached) ? 1 : 0; });
  std::thread second([&] { woken += event.waitFor(generation, kNeverReached) ? 1 : 0; });
  const auto giveUp = Clock::now() + kNeverReached;
  while (event.waiters() < 2 && Clock::now() < giveUp) std::this_thread::yield();
  event.notify();
  first.join();
  second.join();
  CHECK(woken == 2);
}

TEST_CASE("Two threads playing ping-pong through two events never lose a wake-up") {
  // Each side waits for the other's move with the generation protocol: read the generation,
  // check the condition, wait. A notify lost between the check and the sleep would leave a
  // side asleep until kNeverReached: the count of timed-out waits must stay 0.
  constexpr std::uint32_t kRounds = 100000;
  WakeEvent toPong;
  WakeEvent toPing;
  std::atomic<std::uint32_t> ball{0};  // even: ping's turn, odd: pong's
  std::atomic<int> timeouts{0};
  auto play = [&](WakeEvent& mine, WakeEvent& theirs, std::uint32_t parity) {
    for (std::uint32_t round = 0; round < kRounds; ++round) {
      for (;;) {
        const std::uint32_t generation = mine.generation();
        if (ball.load(std::memory_order_acquire) % 2 == parity) break;
        if (!mine.waitFor(generation, kNeverReached)) {
          ++timeouts;
          return;
        }
      }
      ball.fetch_add(1, std::memory_order_acq_rel);
      theirs.notify();
    }
  };
  std::thread pong([&] { play(toPong, toPing, 1); });
  play(toPing, toPong, 0);
  pong.join();
  CHECK(timeouts == 0);
  CHECK(ball == 2 * kRounds);
  // Only wake-ups of a sleeping side call into the kernel: at most one per move.
  CHECK(toPing.kernelWakes() + toPong.kernelWakes() <= 2 * kRounds);
}
