#include "pipeline/stage_loop.h"

#include "pipescan/common/monotonic_clock.h"

namespace pipescan::pipeline {

void StageLoop::runThread() {
  run();
  heartbeat_.setWaiting(0);  // ended: nothing waits for it any more
  ended_.store(true, std::memory_order_release);
}

StageLoop::Input StageLoop::next(IndexQueue& input, std::uint32_t& slot,
                                 std::chrono::nanoseconds wait) {
  bool waited = false;
  for (;;) {
    // The generation before the look, so that a push after the look ends the wait.
    const std::uint32_t generation = input.generation();
    bool popped = input.pop(slot);
    if (!popped && input.closed()) {
      // Everything pushed before close() is visible now: one more look decides.
      popped = input.pop(slot);
      if (!popped) return Input::Closed;
    }
    if (popped) {
      heartbeat_.setWaiting(static_cast<std::uint32_t>(input.size()) + 1);
      return Input::Item;
    }
    if (waited) return Input::Idle;
    heartbeat_.setWaiting(0);
    input.waitFor(generation, wait);
    waited = true;
  }
}

bool StageLoop::nextItem(IndexQueue& input, std::uint32_t& slot) {
  for (;;) {
    switch (next(input, slot, kStageIdleWait)) {
      case Input::Item:
        return true;
      case Input::Closed:
        return false;
      case Input::Idle:
        break;
    }
  }
}

std::int64_t StageLoop::beginItem() {
  const std::int64_t startNs = monotonicNs();
  runItemHook();
  return startNs;
}

void StageLoop::runItemHook() {
  if (hook_.call) hook_.call(info().name, hook_.context);
}

void StageLoop::endItem(std::int64_t startNs, std::uint32_t stillWaiting) {
  heartbeat_.finishItem(startNs, monotonicNs(), stillWaiting);
}

}  // namespace pipescan::pipeline
