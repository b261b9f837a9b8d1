// The wiring of the pipeline: the pools, the channels between the stages and the stage threads,
// built from kStages. Each stage's loop is in its own file (capture_loop.cpp, ...).
#include "pipescan/pipeline/pipeline.h"

#include <array>
#include <atomic>
#include <cstdlib>
#include <exception>

#include "pipeline/capture_loop.h"
#include "pipeline/frame_queue.h"
#include "pipeline/fusion_loop.h"
#include "pipeline/invariant.h"
#include "pipeline/plane_feedback.h"
#include "pipeline/pool_slots.h"
#include "pipeline/publish_loop.h"
#include "pipeline/stereo_loop.h"
#include "pipescan/common/input_error.h"
#include "pipescan/common/log.h"
#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/slot_pool.h"
#include "pipescan/pipeline/thread_placement.h"
#include "pipescan/profile/scan_core.h"

namespace pipescan::pipeline {

namespace {

// The frame pool's returners (its owner is capture).
constexpr SlotPool::Returner kFramesFromFusion = 0;
constexpr SlotPool::Returner kFramesFromStereo = 1;
// Raw frame sets kept for the sink: one being recorded, one being filled.
constexpr std::size_t kRawSlots = 2;

// Frame buffers get their sizes from the first frames each slot receives; the rig says what
// they will be, so allocate them now and keep the per-frame path free of allocation.
void allocateImages(const geometry::Rig& rig, FrameSet& frame) {
  frame.left.create(rig.left.heightPx, rig.left.widthPx, CV_8UC1);
  frame.right.create(rig.right.heightPx, rig.right.widthPx, CV_8UC1);
  frame.rgb.create(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3);
}

}  // namespace

// Members in the order they are built: pools, channels (each named producer -> consumer),
// stages. The stages hold references to the pools and channels only.
struct Pipeline::Wiring {
  Wiring(source::FrameSource& source, RingSink& sink, const PipelineOptions& options);

  const std::string sourceDescription;

  std::vector<FrameSlot> frames;  // frame pool
  std::vector<RingSlot> rings;    // ring pool
  std::vector<FrameSet> raws;     // raw frame sets kept for the sink
  SlotPool freeFrames;            // owner capture; returned by fusion and by stereo's drops
  SlotPool freeRings;             // owner fusion; returned by publish
  SlotPool freeRaws;              // owner fusion; returned by publish

  FrameQueue frameQueue;   // capture -> stereo (pipeline.queue_depth; drops when full)
  IndexQueue fusionQueue;  // stereo -> fusion (holds the frame pool: never full)
  IndexQueue ringQueue;    // fusion -> publish (holds the ring pool: never full)
  PlaneFeedback planes;    // fusion -> stereo: the laser plane that predicts each frame

  CaptureLoop capture;
  StereoLoop stereo;
  FusionLoop fusion;
  PublishLoop publish;

  std::array<StageLoop*, kStageCount> stages;         // by StageId
  std::array<const IndexQueue*, kStageCount> inputs;  // each stage's input (capture: none)
};

Pipeline::Wiring::Wiring(source::FrameSource& source, RingSink& sink,
                         const PipelineOptions& options)
    : sourceDescription(source.description()),
      frames(static_cast<std::size_t>(options.pipeline.framePool)),
      rings(static_cast<std::size_t>(options.pipeline.ringPool)),
      raws(kRawSlots),
      freeFrames(frames.size(), 2),
      freeRings(rings.size(), 1),
      freeRaws(raws.size(), 1),
      frameQueue(static_cast<std::size_t>(options.pipeline.queueDepth)),
      fusionQueue(frames.size()),
      ringQueue(rings.size()),
      planes(profile::fixedLaserPlane(source.rig(), options.scan)),
      capture(source, frames, freeFrames, frameQueue, options.pipeline.drop, options.startMeasuring,
              {options.itemHook, options.itemHookContext}),
      stereo(source.rig(), options.scan, options.pipeline.stereoWorkers, frames, frameQueue,
             fusionQueue, freeFrames, kFramesFromStereo, planes,
             {options.itemHook, options.itemHookContext}),
      fusion(source.rig(), stereo.rectification(), options.scan, options.rawEveryNth,
             {frames, freeFrames, kFramesFromFusion, rings, freeRings, raws, freeRaws}, fusionQueue,
             ringQueue, planes, {options.itemHook, options.itemHookContext}),
      publish(sink, options.tickInterval, rings, freeRings, raws, freeRaws, ringQueue,
              {options.itemHook, options.itemHookContext}),
      stages{&capture, &stereo, &fusion, &publish},
      inputs{nullptr, &frameQueue, &fusionQueue, &ringQueue} {
  for (const StageInfo& info : kStages) {
    PIPESCAN_INVARIANT(stages[static_cast<std::size_t>(info.id)]->id() == info.id,
                       "stages are listed in kStages order");
  }
  const auto rays = static_cast<std::size_t>(options.scan.rayCount);
  const geometry::Rig& rig = source.rig();
  for (FrameSlot& slot : frames) {
    slot.stereo.rays.assign(rays, profile::RayDepth{});
    allocateImages(rig, slot.frame);
  }
  for (RingSlot& slot : rings) slot.ring.points.assign(rays, profile::RingPoint{});
  if (options.rawEveryNth > 0) {
    for (FrameSet& raw : raws) allocateImages(rig, raw);
  }
}

Pipeline::Pipeline(source::FrameSource& source, RingSink& sink, const PipelineOptions& options)
    : source_(source),
      options_(options),
      wiring_(std::make_unique<Wiring>(source, sink, options_)) {
  warnings_.reserve(16);
}

Pipeline::~Pipeline() {
  requestStop();
  join();
}

void Pipeline::place(const std::string& name, const ThreadPlacement& placement) {
  std::string warning = applyThreadPlacement(name, placement);
  if (!warning.empty()) {
    const std::lock_guard lock(warningsMutex_);
    warnings_.push_back(std::move(warning));
  }
}

std::vector<std::pair<std::string, std::string>> Pipeline::threadTable() const {
  std::vector<std::pair<std::string, std::string>> table;
  for (const StageInfo& stage : kStages) {
    table.emplace_back(stage.name, describePlacement(options_.threads.*stage.placement));
    if (stage.id != kStereoWorkers.stage) continue;
    for (int w = 0; w < options_.pipeline.stereoWorkers; ++w) {
      table.emplace_back(kStereoWorkers.name + std::to_string(w),
                         describePlacement(options_.threads.*kStereoWorkers.placement));
    }
  }
  return table;
}

std::vector<std::string> Pipeline::start() {
  if (started_) return {};
  started_ = true;
  std::atomic<int> placed{0};
  const int workers = options_.pipeline.stereoWorkers;
  auto spawn = [&](auto body, std::string name, const ThreadPlacement& placement) {
    threads_.emplace_back([this, body, name, placement, &placed] {
      place(name, placement);
      placed.fetch_add(1);
      try {
        body();
      } catch (const std::exception& error) {
        // A stage that cannot go on leaves the others waiting for it: say which and why, and
        // end the process (systemd's Restart=on-failure starts a fresh one).
        PIPESCAN_LOG(Pipeline, Error, "thread %s failed: %s", name.c_str(), error.what());
        std::abort();
      }
    });
  };
  // Downstream first: every consumer is running before its producer starts.
  for (auto stage = kStages.rbegin(); stage != kStages.rend(); ++stage) {
    if (stage->id == kStereoWorkers.stage) {
      for (int w = 0; w < workers; ++w) {
        spawn([this, w] { wiring_->stereo.serveWorker(w); },
              kStereoWorkers.threadName + std::to_string(w),
              options_.threads.*kStereoWorkers.placement);
      }
    }
    StageLoop* loop = wiring_->stages[static_cast<std::size_t>(stage->id)];
    spawn([loop] { loop->runThread(); }, stage->threadName, options_.threads.*stage->placement);
  }
  const int threadCount = static_cast<int>(kStageCount) + workers;
  while (placed.load() < threadCount) std::this_thread::yield();
  const std::lock_guard lock(warningsMutex_);
  return warnings_;
}

void Pipeline::setMeasuring(bool measuring) {
  wiring_->capture.setMeasuring(measuring);
}

void Pipeline::requestStop() {
  wiring_->capture.requestStop();
}

bool Pipeline::finished() const {
  for (const StageLoop* stage : wiring_->stages) {
    if (!stage->ended()) return false;
  }
  return true;
}

void Pipeline::join() {
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

const service::StageHeartbeat& Pipeline::heartbeat(StageId id) const {
  return wiring_->stages[static_cast<std::size_t>(id)]->heartbeat();
}

PipelineSnapshot Pipeline::snapshot() const {
  const Wiring& wiring = *wiring_;
  PipelineSnapshot snapshot;
  snapshot.stages.reserve(kStageCount);
  for (const StageInfo& info : kStages) {
    const auto index = static_cast<std::size_t>(info.id);
    StageSnapshot& stage = snapshot.stages.emplace_back();
    static_cast<service::StageProgress&>(stage) = wiring.stages[index]->heartbeat().read();
    stage.id = info.id;
    stage.name = info.name;
    if (const IndexQueue* input = wiring.inputs[index]) {
      stage.queueDepth = input->size();
      stage.queueCapacity = input->capacity();
    }
  }
  snapshot.measuring = wiring.capture.measuring();
  snapshot.sourceEnded = wiring.capture.sourceEnded();
  snapshot.finished = finished();
  snapshot.framesCaptured = wiring.capture.framesCaptured();
  snapshot.rawFramesSkipped = wiring.fusion.rawFramesSkipped();
  snapshot.sourceDescription = wiring.sourceDescription;
  snapshot.source = wiring.capture.health();
  snapshot.laserPlane = wiring.fusion.laserPlane();
  snapshot.laserPlaneResidualMm = wiring.fusion.laserPlaneResidualMm();
  return snapshot;
}

}  // namespace pipescan::pipeline
