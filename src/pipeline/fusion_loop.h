#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "pipeline/plane_feedback.h"
#include "pipeline/pool_slots.h"
#include "pipeline/stage_loop.h"
#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/slot_pool.h"
#include "pipescan/profile/distance_fusion.h"
#include "pipescan/profile/fusion_stage.h"
#include "pipescan/profile/scan_core_options.h"

namespace pipescan::pipeline {

/// The fusion stage: runs profile::FusionStage (laser plane, fusion, cross-section, colour) on
/// each stereo frame into a free ring slot, records its plane for stereo (PlaneFeedback), keeps
/// every rawEveryNth frame set in the raw pool for the sink, gives the frame slot back to
/// capture and queues the ring for publish. Waits for a free ring when publish lags (the sink
/// never blocks for long); a raw frame set with both raw slots busy is skipped and counted.
///
/// Thread-safety: run() on the fusion thread; laserPlane(), laserPlaneResidualMm() and
/// rawFramesSkipped() on any thread.
class FusionLoop final : public StageLoop {
 public:
  /// The pools it owns: `freeRings`, `freeRaws`; gives frame slots back to `freeFrames` as
  /// `frameReturner`.
  struct Pools {
    std::vector<FrameSlot>& frames;
    SlotPool& freeFrames;
    SlotPool::Returner frameReturner;
    std::vector<RingSlot>& rings;
    SlotPool& freeRings;
    std::vector<FrameSet>& raws;
    SlotPool& freeRaws;
  };

  FusionLoop(const geometry::Rig& rig, const geometry::StereoRectification& rectification,
             const profile::ScanCoreOptions& options, int rawEveryNth, const Pools& pools,
             IndexQueue& input, IndexQueue& output, PlaneFeedback& planes, ItemHook hook);

  /// The laser plane fusion has now, and its robust RMS residual (mm).
  std::optional<geometry::Plane> laserPlane() const;
  double laserPlaneResidualMm() const;
  /// Raw frame sets not kept because both raw slots were busy.
  std::uint64_t rawFramesSkipped() const {
    return rawFramesSkipped_.load(std::memory_order_relaxed);
  }

 private:
  void run() override;
  std::uint32_t takeRing();
  void keepRawFrame(const FrameSet& from, RingSlot& ring);

  profile::FusionStage fusion_;
  profile::DistanceFusion distance_;  // after fusion_, as pipescan process runs it
  const int rawEveryNth_;
  Pools pools_;
  IndexQueue& input_;
  IndexQueue& output_;
  PlaneFeedback& planes_;
  std::atomic<std::uint64_t> rawFramesSkipped_{0};

  mutable std::mutex planeMutex_;  // guards the copies below (written once per ring)
  std::optional<geometry::Plane> plane_;
  double planeResidualMm_ = 0.0;
};

}  // namespace pipescan::pipeline
