#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <thread>

#include "pipescan/pipeline/index_queue.h"

using pipescan::pipeline::IndexQueue;
using namespace std::chrono_literals;

TEST_CASE("IndexQueue holds exactly its capacity, in order, and refuses more") {
  IndexQueue queue(4);
  std::uint32_t index = 99;
  CHECK(queue.capacity() == 4);
  CHECK(queue.size() == 0);
  CHECK_FALSE(queue.full());
  CHECK_FALSE(queue.pop(index));
  CHECK(index == 99);  // untouched when empty
  for (std::uint32_t i = 0; i < 4; ++i) REQUIRE(queue.push(i));
  CHECK(queue.full());
  CHECK(queue.size() == 4);
  CHECK_FALSE(queue.push(7));  // full: nothing pushed
  for (std::uint32_t i = 0; i < 4; ++i) {
    REQUIRE(queue.pop(index));
    CHECK(index == i);
  }
  CHECK_FALSE(queue.pop(index));
  // Around the ring many times: still first in, first out.
  std::uint32_t next = 0;
  std::uint32_t expected = 0;
  for (int lap = 0; lap < 50; ++lap) {
    for (int i = 0; i < 3; ++i) REQUIRE(queue.push(next++));
    for (int i = 0; i < 3; ++i) {
      REQUIRE(queue.pop(index));
      REQUIRE(index == expected++);
    }
  }
  CHECK(queue.size() == 0);
}

TEST_CASE("IndexQueue moves millions of indices between two threads, none lost or reordered") {
  // As rigtorp/SPSCQueue's fuzz test: a checksum of everything pushed against everything
  // popped, here with the order checked too (the queue is FIFO).
  constexpr std::uint32_t kItems = 4'000'000;
  IndexQueue queue(1024);
  std::uint64_t pushedSum = 0;
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kItems; ++i) {
      const std::uint32_t index = i * 2654435761u;  // spread over the 32 bits
      while (!queue.push(index)) std::this_thread::yield();
      pushedSum += index;
    }
  });
  std::uint64_t poppedSum = 0;
  std::uint32_t popped = 0;
  std::uint32_t outOfOrder = 0;
  std::uint32_t index = 0;
  while (popped < kItems) {
    if (!queue.pop(index)) {
      std::this_thread::yield();
      continue;
    }
    if (index != popped * 2654435761u) ++outOfOrder;
    poppedSum += index;
    ++popped;
  }
  producer.join();
  CHECK(outOfOrder == 0);
  CHECK(poppedSum == pushedSum);
  CHECK(queue.size() == 0);
}

TEST_CASE("A consumer sleeping on an empty IndexQueue wakes for every push") {
  constexpr std::uint32_t kItems = 100'000;
  IndexQueue queue(8);
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kItems; ++i) {
      while (!queue.push(i)) std::this_thread::yield();
      if (i % 1000 == 0) std::this_thread::sleep_for(100us);  // let the consumer fall asleep
    }
    queue.close();
  });
  std::uint32_t expected = 0;
  int timeouts = 0;
  for (;;) {
    const std::uint32_t generation = queue.generation();
    std::uint32_t index = 0;
    if (queue.pop(index)) {
      REQUIRE(index == expected++);
      continue;
    }
    if (queue.closed()) {
      if (!queue.pop(index)) break;  // closed and empty: every item was had
      REQUIRE(index == expected++);
      continue;
    }
    if (!queue.waitFor(generation, 10s)) ++timeouts;
  }
  producer.join();
  CHECK(expected == kItems);
  CHECK(timeouts == 0);
}
