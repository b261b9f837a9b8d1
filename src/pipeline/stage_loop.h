#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/stage_table.h"
#include "pipescan/service/stage_heartbeat.h"

namespace pipescan::pipeline {

/// The per-item hook of PipelineOptions (fault injection in tests of the daemon): called with
/// the stage's name once per item, on the stage's thread. May block.
struct ItemHook {
  void (*call)(const char* stage, void* context) = nullptr;
  void* context = nullptr;
};

/// What every stage thread has in common: its row of the stage table, its heartbeat (the one
/// record of its counters, beaten by the stage itself), the per-item hook and the way it takes
/// its input. Each stage derives from it and implements run(), its loop.
///
/// Thread-safety: run() and the protected helpers on the stage's own thread; info(),
/// heartbeat() and ended() on any thread.
class StageLoop {
 public:
  StageLoop(StageId id, ItemHook hook) : id_(id), hook_(hook) {}
  virtual ~StageLoop() = default;
  StageLoop(const StageLoop&) = delete;
  StageLoop& operator=(const StageLoop&) = delete;

  /// The stage thread's body: runs the loop until the stage ends, then marks it ended.
  void runThread();

  const StageInfo& info() const { return stageInfo(id_); }
  StageId id() const { return id_; }
  /// The stage's counters, as the supervisor and the snapshots read them.
  const service::StageHeartbeat& heartbeat() const { return heartbeat_; }
  /// The loop has returned (the stage has ended: its input closed, or stop).
  bool ended() const { return ended_.load(std::memory_order_acquire); }

 protected:
  /// What next() found.
  enum class Input : std::uint8_t { Item, Idle, Closed };

  /// The loop; returns when the stage has ended.
  virtual void run() = 0;

  /// Pops the next index from `input` into `slot`. Empty: publishes "nothing waiting", waits
  /// up to `wait` once, and tries again (Idle if still empty). Closed: its producer has ended
  /// and every item was taken. On Item the heartbeat shows the items waiting, this one
  /// included.
  Input next(IndexQueue& input, std::uint32_t& slot, std::chrono::nanoseconds wait);
  /// next() until an item comes (true) or the input is closed (false).
  bool nextItem(IndexQueue& input, std::uint32_t& slot);
  /// Starts work on an item: returns CLOCK_MONOTONIC now and runs the hook.
  std::int64_t beginItem();
  /// Runs the per-item hook (part of beginItem()).
  void runItemHook();
  /// Ends it: busy time, progress and what is still waiting go into the heartbeat.
  void endItem(std::int64_t startNs, std::uint32_t stillWaiting);

  service::StageHeartbeat heartbeat_;

 private:
  const StageId id_;
  const ItemHook hook_;
  std::atomic<bool> ended_{false};
};

/// How long an idle stage sleeps between looks at its input and its stop conditions.
inline constexpr std::chrono::milliseconds kStageIdleWait{20};

}  // namespace pipescan::pipeline
