#include "pipeline/publish_loop.h"

#include <algorithm>

#include "pipeline/invariant.h"

namespace pipescan::pipeline {

PublishLoop::PublishLoop(RingSink& sink, std::chrono::milliseconds tickInterval,
                         std::vector<RingSlot>& rings, SlotPool& freeRings,
                         std::vector<FrameSet>& raws, SlotPool& freeRaws, IndexQueue& input,
                         ItemHook hook)
    : StageLoop(StageId::Publish, hook),
      sink_(sink),
      tickInterval_(tickInterval),
      rings_(rings),
      freeRings_(freeRings),
      raws_(raws),
      freeRaws_(freeRaws),
      input_(input) {}

void PublishLoop::run() {
  using Clock = std::chrono::steady_clock;
  auto nextTick = Clock::now();
  for (;;) {
    const auto now = Clock::now();
    if (now >= nextTick) {
      sink_.tick();
      nextTick = now + tickInterval_;
    }
    std::uint32_t slot = 0;
    const Input got = next(
        input_, slot, std::min<std::chrono::nanoseconds>(kStageIdleWait, nextTick - Clock::now()));
    if (got == Input::Closed) break;
    if (got == Input::Idle) continue;
    const std::int64_t startNs = beginItem();
    RingSlot& ring = rings_[slot];
    const std::int32_t raw = ring.rawSlot;
    sink_.publishRing(ring.ring, ring.timing,
                      raw >= 0 ? &raws_[static_cast<std::size_t>(raw)] : nullptr);
    if (raw >= 0) {
      PIPESCAN_INVARIANT(freeRaws_.give(0, static_cast<std::uint32_t>(raw)),
                         "the return queue holds the whole raw pool");
    }
    PIPESCAN_INVARIANT(freeRings_.give(0, slot), "the return queue holds the whole ring pool");
    endItem(startNs, static_cast<std::uint32_t>(input_.size()));
  }
  sink_.tick();
  sink_.finish();
}

}  // namespace pipescan::pipeline
