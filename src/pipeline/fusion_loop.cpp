#include "pipeline/fusion_loop.h"

#include "pipeline/invariant.h"
#include "pipescan/common/monotonic_clock.h"

namespace pipescan::pipeline {

FusionLoop::FusionLoop(const geometry::Rig& rig, const geometry::StereoRectification& rectification,
                       const profile::ScanCoreOptions& options, int rawEveryNth, const Pools& pools,
                       IndexQueue& input, IndexQueue& output, PlaneFeedback& planes, ItemHook hook)
    : StageLoop(StageId::Fusion, hook),
      fusion_(rig, rectification, options),
      distance_(rig, profile::DistanceFusionOptions{}),
      rawEveryNth_(rawEveryNth),
      pools_(pools),
      input_(input),
      output_(output),
      planes_(planes) {}

std::optional<geometry::Plane> FusionLoop::laserPlane() const {
  const std::lock_guard lock(planeMutex_);
  return plane_;
}

double FusionLoop::laserPlaneResidualMm() const {
  const std::lock_guard lock(planeMutex_);
  return planeResidualMm_;
}

std::uint32_t FusionLoop::takeRing() {
  if (const std::optional<std::uint32_t> ring = pools_.freeRings.take()) return *ring;
  heartbeat_.setWaiting(0);  // blocked on publish, which is the one to blame if it lasts
  std::optional<std::uint32_t> ring;
  while (!(ring = pools_.freeRings.take(kStageIdleWait))) {
  }
  heartbeat_.setWaiting(static_cast<std::uint32_t>(input_.size()) + 1);
  return *ring;
}

void FusionLoop::run() {
  std::uint64_t sequence = 0;
  std::uint32_t slot = 0;
  while (nextItem(input_, slot)) {
    const std::uint32_t ringSlot = takeRing();
    const std::int64_t startNs = beginItem();
    FrameSlot& frame = pools_.frames[slot];
    RingSlot& ring = pools_.rings[ringSlot];
    fusion_.fuse(frame.stereo, frame.frame.rgb, ring.ring);
    distance_.update(frame.frame, ring.ring);  // encoder + visual odometry, wheel slip
    const std::optional<geometry::Plane> plane = fusion_.laserPlane();
    planes_.record(plane);
    {
      const std::lock_guard lock(planeMutex_);
      plane_ = plane;
      planeResidualMm_ = fusion_.planeEstimator().rmsResidualMm();
    }
    ring.rawSlot = -1;
    if (rawEveryNth_ > 0 && frame.frame.index % rawEveryNth_ == 0) keepRawFrame(frame.frame, ring);
    ring.timing.sequence = sequence++;
    ring.timing.captureNs = frame.captureNs;
    ring.timing.measuredNs = monotonicNs();
    PIPESCAN_INVARIANT(pools_.freeFrames.give(pools_.frameReturner, slot),
                       "a return queue holds the whole frame pool");
    PIPESCAN_INVARIANT(output_.push(ringSlot), "publish's queue holds the whole ring pool");
    endItem(startNs, static_cast<std::uint32_t>(input_.size()));
  }
  output_.close();
}

void FusionLoop::keepRawFrame(const FrameSet& from, RingSlot& ring) {
  const std::optional<std::uint32_t> raw = pools_.freeRaws.take();
  if (!raw) {
    rawFramesSkipped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  FrameSet& to = pools_.raws[*raw];
  from.left.copyTo(to.left);  // into the buffers allocated at start
  from.right.copyTo(to.right);
  if (from.rgb.empty()) {
    to.rgb.release();
  } else {
    from.rgb.copyTo(to.rgb);
  }
  to.index = from.index;
  to.timestampNs = from.timestampNs;
  to.rgbTimestampNs = from.rgbTimestampNs;
  to.encoderCounts = from.encoderCounts;
  ring.rawSlot = static_cast<std::int32_t>(*raw);
}

}  // namespace pipescan::pipeline
