#include "pipescan/hardware/frame_set_assembler.h"

#include <algorithm>
#include <cmath>

namespace pipescan::hardware {

FrameSetAssembler::FrameSetAssembler(const FrameSetAssemblerOptions& options)
    : options_(options),
      toleranceNs_(static_cast<std::int64_t>(std::llround(options.pairToleranceMs * 1e6))) {
  options_.slotsPerStream = std::clamp(options_.slotsPerStream, 2, kMaxSlots);
}

bool FrameSetAssembler::uses(Stream stream) const {
  return stream != Stream::Colour || options_.colour;
}

int FrameSetAssembler::pending(Stream stream) const {
  return queues_[static_cast<int>(stream)].count;
}

std::uint64_t FrameSetAssembler::droppedTotal() const {
  std::uint64_t total = 0;
  for (const std::uint64_t count : dropped_) total += count;
  return total;
}

void FrameSetAssembler::reset() {
  for (Queue& queue : queues_) queue = Queue{};
  ready_ = false;
  handedOut_ = false;
}

int FrameSetAssembler::acquireSlot(Stream stream) {
  const int s = static_cast<int>(stream);
  Queue& queue = queues_[s];
  if (handedOut_) {
    // The set handed out last time has been consumed by now: free its slots.
    for (int t = 0; t < kStreamCount; ++t) {
      const int slot = handedSet_.slot[t];
      if (slot >= 0 && queues_[t].state[slot] == SlotState::InSet) {
        queues_[t].state[slot] = SlotState::Free;
      }
    }
    handedOut_ = false;
  }
  for (int slot = 0; slot < options_.slotsPerStream; ++slot) {
    if (queue.state[slot] == SlotState::Staging) queue.state[slot] = SlotState::Free;  // abandoned
  }
  for (int slot = 0; slot < options_.slotsPerStream; ++slot) {
    if (queue.state[slot] == SlotState::Free) {
      queue.state[slot] = SlotState::Staging;
      return slot;
    }
  }
  // Every slot waits for a partner (or is in the ready set): the oldest waited in vain.
  const int oldest = queue.order[0];
  dropHead(s, DropReason::Overflow);
  queue.state[oldest] = SlotState::Staging;
  return oldest;
}

void FrameSetAssembler::dropHead(int stream, DropReason reason) {
  Queue& queue = queues_[stream];
  const int slot = queue.order[0];
  std::copy(queue.order.begin() + 1, queue.order.begin() + queue.count, queue.order.begin());
  --queue.count;
  queue.state[slot] = SlotState::Free;
  ++dropped_[static_cast<int>(reason)];
  ++droppedFrom_[stream];
}

bool FrameSetAssembler::commit(Stream stream, int slot, std::int64_t timestampNs) {
  const int s = static_cast<int>(stream);
  Queue& queue = queues_[s];
  if (!uses(stream) || slot < 0 || slot >= options_.slotsPerStream ||
      queue.state[slot] != SlotState::Staging) {
    return ready_;  // programmer error; ignore the frame rather than corrupt the queues
  }
  if (queue.hasLast && timestampNs <= queue.lastNs) {
    while (queue.count > 0) dropHead(s, DropReason::ClockJump);
  }
  queue.hasLast = true;
  queue.lastNs = timestampNs;
  queue.state[slot] = SlotState::Pending;
  queue.timestampNs[slot] = timestampNs;
  queue.order[queue.count++] = slot;
  match();
  return ready_;
}

void FrameSetAssembler::match() {
  while (!ready_) {
    std::int64_t newestHead = 0;
    bool first = true;
    for (int s = 0; s < kStreamCount; ++s) {
      if (!uses(static_cast<Stream>(s))) continue;
      const Queue& queue = queues_[s];
      if (queue.count == 0) return;  // wait for this stream
      const std::int64_t head = queue.timestampNs[queue.order[0]];
      newestHead = first ? head : std::max(newestHead, head);
      first = false;
    }
    bool droppedAny = false;
    for (int s = 0; s < kStreamCount; ++s) {
      if (!uses(static_cast<Stream>(s))) continue;
      const Queue& queue = queues_[s];
      if (queue.timestampNs[queue.order[0]] < newestHead - toleranceNs_) {
        dropHead(s, DropReason::Unpaired);
        droppedAny = true;
      }
    }
    if (droppedAny) continue;
    // All oldest frames lie within [newestHead - tolerance, newestHead]: one instant.
    readySet_ = AssembledSet{};
    for (int s = 0; s < kStreamCount; ++s) {
      if (!uses(static_cast<Stream>(s))) continue;
      Queue& queue = queues_[s];
      const int slot = queue.order[0];
      std::copy(queue.order.begin() + 1, queue.order.begin() + queue.count, queue.order.begin());
      --queue.count;
      queue.state[slot] = SlotState::InSet;
      readySet_.slot[s] = slot;
    }
    readySet_.timestampNs = queues_[0].timestampNs[readySet_.slot[0]];
    ready_ = true;
  }
}

bool FrameSetAssembler::takeSet(AssembledSet& set) {
  if (!ready_) return false;
  if (handedOut_) {
    for (int t = 0; t < kStreamCount; ++t) {
      const int slot = handedSet_.slot[t];
      if (slot >= 0 && queues_[t].state[slot] == SlotState::InSet) {
        queues_[t].state[slot] = SlotState::Free;
      }
    }
  }
  set = readySet_;
  handedSet_ = readySet_;
  handedOut_ = true;
  ready_ = false;
  ++setsAssembled_;
  match();  // frames still pending may form the next set already
  return true;
}

}  // namespace pipescan::hardware
