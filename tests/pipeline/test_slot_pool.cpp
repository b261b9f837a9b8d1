#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/slot_pool.h"

using pipescan::pipeline::IndexQueue;
using pipescan::pipeline::SlotPool;
using namespace std::chrono_literals;

TEST_CASE("SlotPool hands out every slot once, then none until one comes back") {
  SlotPool pool(3, 1);
  CHECK(pool.size() == 3);
  CHECK(pool.freeCount() == 3);
  std::vector<std::uint32_t> taken;
  for (int i = 0; i < 3; ++i) {
    const auto slot = pool.take();
    REQUIRE(slot);
    taken.push_back(*slot);
  }
  std::sort(taken.begin(), taken.end());
  CHECK(taken == std::vector<std::uint32_t>{0, 1, 2});
  CHECK_FALSE(pool.take());
  CHECK(pool.freeCount() == 0);

  REQUIRE(pool.give(0, 1));  // a returner's
  CHECK(pool.freeCount() == 1);
  CHECK(pool.take() == std::optional<std::uint32_t>(1));
  REQUIRE(pool.putBack(2));  // the owner's own
  CHECK(pool.take() == std::optional<std::uint32_t>(2));
  CHECK_FALSE(pool.take());
}

TEST_CASE("SlotPool refuses what only a programming error can give") {
  SlotPool pool(2, 2);
  CHECK_FALSE(pool.give(0, 2));  // no such slot
  CHECK_FALSE(pool.give(2, 0));  // no such returner
  CHECK_FALSE(pool.putBack(5));
  CHECK_FALSE(pool.putBack(0));  // every slot is free already
  REQUIRE(pool.take());
  REQUIRE(pool.take());
  REQUIRE(pool.give(1, 0));
  REQUIRE(pool.give(1, 1));
  CHECK_FALSE(pool.give(1, 0));  // given twice: its return queue is full
  CHECK(pool.freeCount() == 2);
  CHECK_THROWS_AS(SlotPool(0, 1), std::invalid_argument);
  CHECK_THROWS_AS(SlotPool(1, 0), std::invalid_argument);
}

TEST_CASE("SlotPool::take waits for a slot another thread gives back, and no longer") {
  SlotPool pool(1, 1);
  REQUIRE(pool.take() == std::optional<std::uint32_t>(0));
  const auto started = std::chrono::steady_clock::now();
  CHECK_FALSE(pool.take(30ms));
  CHECK(std::chrono::steady_clock::now() - started >= 30ms);

  std::thread returner([&] {
    std::this_thread::sleep_for(50ms);
    REQUIRE(pool.give(0, 0));
  });
  const auto waited = std::chrono::steady_clock::now();
  CHECK(pool.take(10s) == std::optional<std::uint32_t>(0));
  CHECK(std::chrono::steady_clock::now() - waited < 5s);  // woken, not timed out
  returner.join();
}

TEST_CASE("A SlotPool cycled through two returner threads never hands out a slot in use") {
  // The pipeline's frame pool in miniature: the owner takes slots and sends them downstream,
  // two threads give them back through their own return queues. A slot handed out while still
  // in use, or lost, would show in `inUse` or in the final count.
  constexpr std::uint32_t kSlots = 6;
  constexpr int kCycles = 200'000;
  SlotPool pool(kSlots, 2);
  std::array<std::atomic<bool>, kSlots> inUse{};
  std::array<IndexQueue, 2> downstream{IndexQueue(kSlots), IndexQueue(kSlots)};
  std::atomic<bool> done{false};
  std::atomic<int> doubleUse{0};
  std::atomic<int> refusedGives{0};
  auto returner = [&](std::size_t r) {
    std::uint32_t slot = 0;
    for (;;) {
      if (!downstream[r].pop(slot)) {
        if (done.load(std::memory_order_acquire) && downstream[r].size() == 0) return;
        std::this_thread::yield();
        continue;
      }
      inUse[slot].store(false, std::memory_order_release);
      if (!pool.give(r, slot)) ++refusedGives;
    }
  };
  std::thread first(returner, 0);
  std::thread second(returner, 1);
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    std::optional<std::uint32_t> slot;
    while (!(slot = pool.take(1ms))) {
    }
    if (inUse[*slot].exchange(true, std::memory_order_acq_rel)) ++doubleUse;
    // Every slot is either here, downstream or in a return queue: a queue sized to the pool
    // cannot be full.
    REQUIRE(downstream[static_cast<std::size_t>(cycle % 2)].push(*slot));
  }
  done.store(true, std::memory_order_release);
  first.join();
  second.join();
  CHECK(doubleUse == 0);
  CHECK(refusedGives == 0);
  CHECK(pool.freeCount() == kSlots);
}
