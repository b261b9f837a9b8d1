#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "pipeline/pool_slots.h"
#include "pipeline/stage_loop.h"
#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/ring_sink.h"
#include "pipescan/pipeline/slot_pool.h"

namespace pipescan::pipeline {

/// The publish stage: hands each ring from fusion (with its raw frame set, if kept) to the
/// sink, gives the ring and raw slots back to fusion, and ticks the sink about every
/// `tickInterval` with or without rings. After the last ring it ticks once more and finishes
/// the sink.
///
/// Thread-safety: run() on the publish thread (the only thread that calls the sink).
class PublishLoop final : public StageLoop {
 public:
  /// Gives ring slots back to `freeRings` and raw slots to `freeRaws` (returner 0 of each).
  PublishLoop(RingSink& sink, std::chrono::milliseconds tickInterval, std::vector<RingSlot>& rings,
              SlotPool& freeRings, std::vector<FrameSet>& raws, SlotPool& freeRaws,
              IndexQueue& input, ItemHook hook);

 private:
  void run() override;

  RingSink& sink_;
  const std::chrono::milliseconds tickInterval_;
  std::vector<RingSlot>& rings_;
  SlotPool& freeRings_;
  std::vector<FrameSet>& raws_;
  SlotPool& freeRaws_;
  IndexQueue& input_;
};

}  // namespace pipescan::pipeline
