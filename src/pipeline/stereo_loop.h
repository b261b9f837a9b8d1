#pragma once

#include <cstdint>
#include <vector>

#include "pipeline/frame_queue.h"
#include "pipeline/plane_feedback.h"
#include "pipeline/pool_slots.h"
#include "pipeline/stage_loop.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/pipeline/fork_join.h"
#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/slot_pool.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/profile/stereo_stage.h"

namespace pipescan::pipeline {

/// The stereo stage: runs profile::StereoStage on each frame set from capture, with the plane
/// fusion had kPredictionPlaneLag frames before (PlaneFeedback), and queues it for fusion. With
/// `workers` helper threads (pipeline.stereo_workers, each in serveWorker()), worker 0 tracks
/// the right image while this thread tracks the left, and every thread triangulates its share
/// of the rays (ForkJoin). Drops the oldest frame when capture asks (drop-oldest) and gives its
/// slot back.
///
/// Thread-safety: run() on the stereo thread, serveWorker(w) on worker w's thread;
/// rectification() on any thread (fixed at construction).
class StereoLoop final : public StageLoop {
 public:
  /// Gives dropped slots back to `freeFrames` as `returner`.
  StereoLoop(const geometry::Rig& rig, const profile::ScanCoreOptions& options, int workers,
             std::vector<FrameSlot>& frames, FrameQueue& input, IndexQueue& output,
             SlotPool& freeFrames, SlotPool::Returner returner, const PlaneFeedback& planes,
             ItemHook hook);

  /// Worker `worker` (0 .. workers - 1): serves the stereo thread's jobs until it ends.
  void serveWorker(int worker);
  const geometry::StereoRectification& rectification() const { return stereo_.rectification(); }

 private:
  // What the workers are asked to do for the frame in `slot`.
  struct Job {
    enum class Kind : std::uint8_t { TrackRight, Triangulate } kind;
    std::uint32_t slot;
  };

  void run() override;
  void measure(std::uint32_t slot, std::int64_t framesSeen);
  /// Helper `helper`'s share of `job`, on whichever thread takes it (the worker or stereo).
  void doShare(const Job& job, int helper);

  profile::StereoStage stereo_;
  const int rays_;
  const int share_;  // rays per thread when the workers triangulate
  std::vector<FrameSlot>& frames_;
  FrameQueue& input_;
  IndexQueue& output_;
  SlotPool& freeFrames_;
  const SlotPool::Returner returner_;
  const PlaneFeedback& planes_;
  ForkJoin<Job> workers_;
};

}  // namespace pipescan::pipeline
