#include "pipescan/pipeline/slot_pool.h"

#include <stdexcept>

namespace pipescan::pipeline {

SlotPool::SlotPool(std::size_t slots, std::size_t returners) : slots_(slots) {
  if (slots == 0 || returners == 0) {
    throw std::invalid_argument("SlotPool needs at least one slot and one returner");
  }
  free_.reserve(slots);
  for (std::size_t i = 0; i < slots; ++i) free_.push_back(static_cast<std::uint32_t>(i));
  returns_.reserve(returners);
  for (std::size_t r = 0; r < returners; ++r)
    returns_.push_back(std::make_unique<ReturnQueue>(slots));
}

void SlotPool::takeBackReturns() {
  std::uint32_t slot = 0;
  for (auto& queue : returns_) {
    // The free list was reserved for every slot: these push_backs never allocate.
    while (queue->pop(slot)) free_.push_back(slot);
  }
}

std::optional<std::uint32_t> SlotPool::take(std::chrono::nanoseconds wait) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline =
      wait > std::chrono::nanoseconds::zero() ? Clock::now() + wait : Clock::time_point{};
  for (;;) {
    // Read before looking, so that a give() after the look ends the wait below.
    const std::uint32_t generation = event_.generation();
    takeBackReturns();
    if (!free_.empty()) {
      const std::uint32_t slot = free_.back();
      free_.pop_back();
      return slot;
    }
    if (wait <= std::chrono::nanoseconds::zero()) return std::nullopt;
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return std::nullopt;
    event_.waitFor(generation, left);
  }
}

bool SlotPool::awaitFree(std::chrono::nanoseconds timeout) {
  if (const std::optional<std::uint32_t> slot = take(timeout)) {
    free_.push_back(*slot);  // where take() found it: reserved, never allocates
    return true;
  }
  return false;
}

bool SlotPool::putBack(std::uint32_t slot) noexcept {
  if (slot >= slots_ || free_.size() >= slots_) return false;
  free_.push_back(slot);
  return true;
}

bool SlotPool::give(Returner returner, std::uint32_t slot) noexcept {
  if (returner >= returns_.size() || slot >= slots_) return false;
  if (!returns_[returner]->push(slot)) return false;
  event_.notify();
  return true;
}

std::size_t SlotPool::freeCount() const {
  std::size_t count = free_.size();
  for (const auto& queue : returns_) count += queue->read_available();
  return count;
}

}  // namespace pipescan::pipeline
