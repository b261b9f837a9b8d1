// FrameSetAssembler with hand-made timestamp sequences: sets are formed only from frames of one
// instant; every other frame is dropped and counted by reason.
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/hardware/frame_set_assembler.h"

using namespace pipescan::hardware;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriod = 33'333'333;  // 30 fps
constexpr std::int64_t kBase = 5'000'000'000;

struct Harness {
  explicit Harness(FrameSetAssemblerOptions options) : assembler(options) {}
  /// Pushes one frame; collects the set that becomes ready (timestamps of its frames).
  void push(Stream stream, std::int64_t timestampNs) {
    const int slot = assembler.acquireSlot(stream);
    slotTime[static_cast<int>(stream)][slot] = timestampNs;
    if (assembler.commit(stream, slot, timestampNs)) collect();
  }
  void collect() {
    AssembledSet set;
    while (assembler.takeSet(set)) {
      std::vector<std::int64_t> times;
      for (int s = 0; s < kStreamCount; ++s) {
        times.push_back(set.slot[s] < 0 ? -1 : slotTime[s][set.slot[s]]);
      }
      CHECK(set.timestampNs == times[0]);
      sets.push_back(times);
    }
  }
  FrameSetAssembler assembler;
  std::int64_t slotTime[kStreamCount][8] = {};
  std::vector<std::vector<std::int64_t>> sets;
};

/// Every set's frames lie within the tolerance of each other.
void requireConsistent(const Harness& harness, double toleranceMs) {
  for (const auto& set : harness.sets) {
    std::int64_t low = set[0], high = set[0];
    for (std::int64_t t : set) {
      if (t < 0) continue;
      low = std::min(low, t);
      high = std::max(high, t);
    }
    REQUIRE(high - low <= static_cast<std::int64_t>(toleranceMs * kMs));
  }
}

}  // namespace

TEST_CASE("assembler pairs left and right frames with jitter inside the tolerance") {
  Harness harness({2.0, false, 4});
  for (int k = 0; k < 100; ++k) {
    const std::int64_t t = kBase + k * kPeriod;
    const std::int64_t jitter = ((k * 7919) % 13 - 6) * 250'000;  // -1.5 .. +1.5 ms
    if (k % 2 == 0) {
      harness.push(Stream::Left, t);
      harness.push(Stream::Right, t + jitter);
    } else {  // the right camera's buffer is dequeued first: order must not matter
      harness.push(Stream::Right, t + jitter);
      harness.push(Stream::Left, t);
    }
  }
  REQUIRE(harness.sets.size() == 100);
  CHECK(harness.assembler.droppedTotal() == 0);
  requireConsistent(harness, 2.0);
  for (int k = 0; k < 100; ++k) CHECK(harness.sets[k][0] == kBase + k * kPeriod);
}

TEST_CASE("assembler drops the frames whose partner the other camera lost, never mismatching") {
  Harness harness({2.0, false, 4});
  for (int k = 0; k < 60; ++k) {
    const std::int64_t t = kBase + k * kPeriod;
    harness.push(Stream::Left, t);
    if (k % 10 != 3) harness.push(Stream::Right, t + 300'000);  // right drops every 10th
  }
  harness.assembler.acquireSlot(Stream::Left);  // flushes nothing: just keeps the API honest
  CHECK(harness.sets.size() == 54);
  requireConsistent(harness, 2.0);
  // Each lost right frame costs exactly its left partner, as Unpaired.
  CHECK(harness.assembler.dropped(DropReason::Unpaired) == 6);
  CHECK(harness.assembler.droppedFrom(Stream::Left) == 6);
  CHECK(harness.assembler.droppedFrom(Stream::Right) == 0);
}

TEST_CASE("assembler waits for a camera whose frames arrive a full period late") {
  Harness harness({2.0, false, 4});
  // The right camera's frame of instant k is dequeued after the left's frame of instant k+1.
  harness.push(Stream::Left, kBase);
  for (int k = 1; k < 50; ++k) {
    harness.push(Stream::Left, kBase + k * kPeriod);
    harness.push(Stream::Right, kBase + (k - 1) * kPeriod + 500'000);
  }
  CHECK(harness.sets.size() == 49);
  CHECK(harness.assembler.droppedTotal() == 0);
  requireConsistent(harness, 2.0);
}

TEST_CASE("assembler drops by overflow when a camera stops delivering") {
  Harness harness({2.0, false, 3});
  for (int k = 0; k < 10; ++k) harness.push(Stream::Left, kBase + k * kPeriod);
  CHECK(harness.sets.empty());
  // Three slots: the first seven frames were pushed out while waiting for a right frame.
  CHECK(harness.assembler.dropped(DropReason::Overflow) == 7);
  CHECK(harness.assembler.pending(Stream::Left) == 3);
  // The right camera comes back with the newest instant: the set forms, older lefts drop.
  harness.push(Stream::Right, kBase + 9 * kPeriod + 100'000);
  REQUIRE(harness.sets.size() == 1);
  CHECK(harness.sets[0][0] == kBase + 9 * kPeriod);
  CHECK(harness.assembler.dropped(DropReason::Unpaired) == 2);
}

TEST_CASE("assembler rejects a pair outside the tolerance") {
  Harness harness({2.0, false, 4});
  harness.push(Stream::Left, kBase);
  harness.push(Stream::Right, kBase + 2 * kMs + 1);  // just beyond 2 ms
  CHECK(harness.sets.empty());
  CHECK(harness.assembler.dropped(DropReason::Unpaired) == 1);
  CHECK(harness.assembler.droppedFrom(Stream::Left) == 1);
  harness.push(Stream::Left, kBase + kPeriod);
  harness.push(Stream::Right, kBase + kPeriod + 2 * kMs);  // exactly at the tolerance
  CHECK(harness.sets.size() == 1);
}

TEST_CASE("assembler needs the colour frame when colour is configured") {
  Harness harness({2.0, true, 4});
  for (int k = 0; k < 30; ++k) {
    const std::int64_t t = kBase + k * kPeriod;
    harness.push(Stream::Left, t);
    harness.push(Stream::Right, t + 200'000);
    if (k != 7 && k != 8) harness.push(Stream::Colour, t + 900'000);  // colour misses two
  }
  CHECK(harness.sets.size() == 28);
  requireConsistent(harness, 2.0);
  for (const auto& set : harness.sets) CHECK(set[2] >= 0);
  CHECK(harness.assembler.droppedFrom(Stream::Left) == 2);
  CHECK(harness.assembler.droppedFrom(Stream::Right) == 2);
  CHECK(harness.assembler.droppedFrom(Stream::Colour) == 0);
}

TEST_CASE("assembler survives clock jumps without mismatching") {
  Harness harness({2.0, false, 4});
  for (int k = 0; k < 10; ++k) {
    harness.push(Stream::Left, kBase + k * kPeriod);
    harness.push(Stream::Right, kBase + k * kPeriod + 100'000);
  }
  REQUIRE(harness.sets.size() == 10);
  // Both cameras restart their clocks (e.g. a USB reset): timestamps jump back by 4 s, the left
  // camera first, then a frame later the right.
  const std::int64_t back = kBase - 4'000'000'000;
  harness.push(Stream::Left, back);  // backwards: its pending frames go (none)
  harness.push(Stream::Right, kBase + 10 * kPeriod + 100'000);  // right still on the old clock
  harness.push(Stream::Left, back + kPeriod);
  harness.push(Stream::Right, back + kPeriod + 100'000);  // right jumps now
  for (int k = 2; k < 10; ++k) {
    harness.push(Stream::Left, back + k * kPeriod);
    harness.push(Stream::Right, back + k * kPeriod + 100'000);
  }
  requireConsistent(harness, 2.0);
  // 10 before, 8 after: the instants "back" and "back + 1" met the right camera's stale
  // old-clock frame and were dropped rather than paired with it.
  CHECK(harness.sets.size() == 18);
  CHECK(harness.assembler.dropped(DropReason::ClockJump) +
            harness.assembler.dropped(DropReason::Unpaired) >=
        2);
  // A forward jump of one camera's clock alone: nothing pairs and nothing is mismatched.
  const std::size_t before = harness.sets.size();
  for (int k = 10; k < 20; ++k) {
    harness.push(Stream::Left, back + k * kPeriod);
    harness.push(Stream::Right, back + k * kPeriod + 60'000'000'000);
  }
  CHECK(harness.sets.size() == before);
  CHECK(harness.assembler.droppedFrom(Stream::Left) >= 10);
}

TEST_CASE("assembler reset forgets pending frames uncounted") {
  Harness harness({2.0, false, 4});
  harness.push(Stream::Left, kBase);
  harness.push(Stream::Left, kBase + kPeriod);
  harness.assembler.reset();
  CHECK(harness.assembler.pending(Stream::Left) == 0);
  CHECK(harness.assembler.droppedTotal() == 0);
  harness.push(Stream::Left, kBase);  // the same timestamps again are no clock jump now
  harness.push(Stream::Right, kBase);
  CHECK(harness.sets.size() == 1);
}
