#include "pipeline/stereo_loop.h"

#include <algorithm>

#include "pipeline/invariant.h"

namespace pipescan::pipeline {

StereoLoop::StereoLoop(const geometry::Rig& rig, const profile::ScanCoreOptions& options,
                       int workers, std::vector<FrameSlot>& frames, FrameQueue& input,
                       IndexQueue& output, SlotPool& freeFrames, SlotPool::Returner returner,
                       const PlaneFeedback& planes, ItemHook hook)
    : StageLoop(StageId::Stereo, hook),
      stereo_(rig, options),
      rays_(options.rayCount),
      // This thread takes the first share; worker w the share w + 1.
      share_((options.rayCount + workers) / (workers + 1)),
      frames_(frames),
      input_(input),
      output_(output),
      freeFrames_(freeFrames),
      returner_(returner),
      planes_(planes),
      workers_(workers) {}

void StereoLoop::run() {
  std::int64_t framesSeen = 0;
  std::uint32_t slot = 0;
  while (nextItem(input_, slot)) {
    if (input_.takeSkipRequest()) {
      // drop-oldest: capture holds a newer frame back for want of room: this, the oldest, goes.
      heartbeat_.countDropped();
      PIPESCAN_INVARIANT(freeFrames_.give(returner_, slot),
                         "a return queue holds the whole frame pool");
      continue;
    }
    if (!planes_.ready(framesSeen)) {
      heartbeat_.setWaiting(0);  // blocked on fusion, which is the one to blame if it lasts
      planes_.await(framesSeen, kStageIdleWait);
      heartbeat_.setWaiting(static_cast<std::uint32_t>(input_.size()) + 1);
    }
    const std::int64_t startNs = beginItem();
    measure(slot, framesSeen);
    ++framesSeen;
    PIPESCAN_INVARIANT(output_.push(slot), "fusion's queue holds the whole frame pool");
    endItem(startNs, static_cast<std::uint32_t>(input_.size()));
  }
  workers_.stop();
  output_.close();
}

void StereoLoop::measure(std::uint32_t slot, std::int64_t framesSeen) {
  FrameSlot& frame = frames_[slot];
  stereo_.startFrame(frame.frame, planes_.forFrame(framesSeen), frame.stereo);
  if (workers_.helpers() > 0) {
    // The right image is tracked by worker 0 while this thread tracks the left. A worker that
    // has not started its share when this thread is done with its own gets it taken over, so
    // a late wake-up never makes the frame later than without workers.
    const auto share = [this](const Job& job, int helper) { doShare(job, helper); };
    workers_.run(
        {Job::Kind::TrackRight, slot}, [&] { stereo_.trackLeft(frame.frame, frame.stereo); },
        share);
    workers_.run(
        {Job::Kind::Triangulate, slot}, [&] { stereo_.triangulate(0, share_, frame.stereo); },
        share);
  } else {
    stereo_.trackLeft(frame.frame, frame.stereo);
    stereo_.trackRight(frame.frame, frame.stereo);
    stereo_.triangulate(0, rays_, frame.stereo);
  }
}

void StereoLoop::serveWorker(int worker) {
  workers_.serve(worker, [this](const Job& job, int helper) { doShare(job, helper); });
}

void StereoLoop::doShare(const Job& job, int helper) {
  FrameSlot& frame = frames_[job.slot];
  if (job.kind == Job::Kind::TrackRight) {
    if (helper == 0) stereo_.trackRight(frame.frame, frame.stereo);
    return;
  }
  const int begin = share_ * (helper + 1);
  stereo_.triangulate(begin, std::min(rays_, begin + share_), frame.stereo);
}

}  // namespace pipescan::pipeline
