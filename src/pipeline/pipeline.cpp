#include "pipescan/pipeline/pipeline.h"
#include "pipescan/pipeline/monotonic_clock.h"

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "pipescan/common/input_error.h"
#include "pipescan/pipeline/thread_placement.h"

namespace pipescan::pipeline {

namespace {

constexpr auto kIdleWait = std::chrono::milliseconds(20);
constexpr auto kSourceTimeout = std::chrono::milliseconds(50);

// Adds the time from `startNs` to now to `counters`' busy time and marks progress.
void finishItem(StageCounters& counters, std::int64_t startNs) {
  const std::int64_t now = monotonicNs();
  counters.busyNs.fetch_add(now - startNs, std::memory_order_relaxed);
  counters.processed.fetch_add(1, std::memory_order_relaxed);
  counters.lastProgressNs.store(now, std::memory_order_relaxed);
}

std::size_t checkedCount(int value, int min, const char* key) {
  if (value < min) {
    throw InputError(std::string("pipeline option ") + key + " must be >= " + std::to_string(min) +
                     ", got " + std::to_string(value));
  }
  return static_cast<std::size_t>(value);
}

}  // namespace

Pipeline::Pipeline(FrameSource& source, RingSink& sink, const PipelineOptions& options)
    : source_(source),
      sourceDescription_(source.description()),
      sink_(sink),
      options_(options),
      stereo_(source.rig(), options.scan),
      fusion_(source.rig(), stereo_.rectification(), options.scan),
      frames_(checkedCount(options.pipeline.framePool, 3, "frame_pool")),
      captureNs_(frames_.size(), 0),
      stereoFrames_(frames_.size()),
      rings_(checkedCount(options.pipeline.ringPool, 3, "ring_pool")),
      ringTimings_(rings_.size()),
      ringRawSlot_(rings_.size(), -1),
      rawFrames_(options.rawEveryNth > 0 ? 2 : 0),
      rawReturn_(2),
      frameQueue_(checkedCount(options.pipeline.queueDepth, 1, "queue_depth")),
      stereoReturn_(frames_.size()),
      fusionQueue_(frames_.size()),
      frameReturn_(frames_.size()),
      ringQueue_(rings_.size()),
      ringReturn_(rings_.size()),
      planes_(profile::fixedLaserPlane(source.rig(), options.scan)),
      measuring_(options.startMeasuring) {
  if (options.pipeline.framePool < options.pipeline.queueDepth + 5) {
    throw InputError("pipeline option frame_pool must be at least queue_depth + 5 = " +
                     std::to_string(options.pipeline.queueDepth + 5) + ", got " +
                     std::to_string(options.pipeline.framePool));
  }
  if (options.pipeline.stereoWorkers < 0 || options.pipeline.stereoWorkers > 3) {
    throw InputError("pipeline option stereo_workers must be 0..3, got " +
                     std::to_string(options.pipeline.stereoWorkers));
  }
  const auto rays = static_cast<std::size_t>(options.scan.rayCount);
  for (auto& frame : stereoFrames_) frame.rays.assign(rays, profile::RayDepth{});
  for (auto& ring : rings_) ring.points.assign(rays, profile::RingPoint{});
  freeFrames_.reserve(frames_.size());
  for (std::uint32_t i = 0; i < frames_.size(); ++i) freeFrames_.push_back(i);
  for (std::uint32_t i = 0; i < rawFrames_.size(); ++i) freeRaw_.push_back(i);
  if (options.rawEveryNth < 0) {
    throw InputError("pipeline option raw_every_nth must be >= 0, got " +
                     std::to_string(options.rawEveryNth));
  }
  freeRings_.reserve(rings_.size());
  for (std::uint32_t i = 0; i < rings_.size(); ++i) freeRings_.push_back(i);
  // Frame buffers get their sizes from the first frames each slot receives; the rig says what
  // they will be, so allocate them now and keep the per-frame path free of allocation.
  const geometry::Rig& rig = source.rig();
  for (auto* pool : {&frames_, &rawFrames_}) {
    for (auto& frame : *pool) {
      frame.left.create(rig.left.heightPx, rig.left.widthPx, CV_8UC1);
      frame.right.create(rig.right.heightPx, rig.right.widthPx, CV_8UC1);
      frame.rgb.create(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3);
    }
  }
  warnings_.reserve(16);
}

Pipeline::~Pipeline() {
  requestStop();
  join();
}

std::string Pipeline::place(const std::string& name, const config::ThreadConfig& placement) {
  std::string warning = applyThreadPlacement(name, placement);
  if (!warning.empty()) {
    const std::lock_guard lock(warningsMutex_);
    warnings_.push_back(warning);
  }
  return warning;
}

std::vector<std::pair<std::string, std::string>> Pipeline::threadTable() const {
  std::vector<std::pair<std::string, std::string>> table;
  table.emplace_back("capture", describePlacement(options_.threads.capture));
  table.emplace_back("stereo", describePlacement(options_.threads.stereo));
  for (int w = 0; w < options_.pipeline.stereoWorkers; ++w) {
    table.emplace_back("stereo-w" + std::to_string(w),
                       describePlacement(options_.threads.stereoWorker));
  }
  table.emplace_back("fusion", describePlacement(options_.threads.fusion));
  table.emplace_back("publish", describePlacement(options_.threads.publish));
  return table;
}

std::vector<std::string> Pipeline::start() {
  if (started_) return {};
  started_ = true;
  std::atomic<int> placed{0};
  const int threadCount = 4 + options_.pipeline.stereoWorkers;
  auto spawn = [&](auto&& body, std::string name, config::ThreadConfig placement) {
    threads_.emplace_back([this, body, name, placement, &placed] {
      place(name, placement);
      placed.fetch_add(1);
      try {
        body();
      } catch (const std::exception& error) {
        // A stage that cannot go on leaves the others waiting for it: say which and why, and
        // end the process (systemd's Restart=on-failure starts a fresh one).
        std::fprintf(stderr, "pipescand: thread %s failed: %s\n", name.c_str(), error.what());
        std::abort();
      }
    });
  };
  spawn([this] { publishLoop(); }, "ps-publish", options_.threads.publish);
  spawn([this] { fusionLoop(); }, "ps-fusion", options_.threads.fusion);
  for (int w = 0; w < options_.pipeline.stereoWorkers; ++w) {
    spawn([this, w] { stereoWorkerLoop(w); }, "ps-stereo-w" + std::to_string(w),
          options_.threads.stereoWorker);
  }
  spawn([this] { stereoLoop(); }, "ps-stereo", options_.threads.stereo);
  spawn([this] { captureLoop(); }, "ps-capture", options_.threads.capture);
  while (placed.load() < threadCount) std::this_thread::yield();
  const std::lock_guard lock(warningsMutex_);
  return warnings_;
}

void Pipeline::setMeasuring(bool measuring) {
  measuring_.store(measuring, std::memory_order_release);
}

void Pipeline::requestStop() {
  stopRequested_.store(true, std::memory_order_release);
  frameQueue_.wake();
  frameReturn_.wake();
  stereoReturn_.wake();
}

void Pipeline::join() {
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

bool Pipeline::takeFreeFrame(std::uint32_t& slot) {
  std::uint32_t returned = 0;
  while (frameReturn_.pop(returned)) freeFrames_.push_back(returned);
  while (stereoReturn_.pop(returned)) freeFrames_.push_back(returned);
  if (freeFrames_.empty()) return false;
  slot = freeFrames_.back();
  freeFrames_.pop_back();
  return true;
}

void Pipeline::captureLoop() {
  const bool realTime = source_.realTime();
  const bool dropOldest = options_.pipeline.drop == config::DropPolicy::DropOldest;
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::uint32_t pending = kNone;  // drop-oldest: captured, waiting for queue space
  std::int64_t lastHealthNs = 0;
  auto publishHealth = [&](bool force) {
    const std::int64_t now = monotonicNs();
    if (!force && now - lastHealthNs < 100'000'000) return;
    lastHealthNs = now;
    SourceHealth health = source_.health();
    const std::lock_guard lock(sharedMutex_);
    sourceHealth_ = std::move(health);
  };
  while (!stopRequested_.load(std::memory_order_acquire)) {
    publishHealth(false);
    if (pending != kNone && frameQueue_.push(pending)) {
      pending = kNone;
      skipOldest_.store(false, std::memory_order_release);
    }
    if (!measuring_.load(std::memory_order_acquire)) {
      std::this_thread::sleep_for(kIdleWait);
      continue;
    }
    std::uint32_t slot = 0;
    const auto returnGeneration = frameReturn_.generation();
    const bool haveSlot = takeFreeFrame(slot);
    if (!haveSlot && !realTime) {
      // Nothing is lost waiting for a recording: wait for the pipeline to free a slot.
      frameReturn_.waitFor(returnGeneration, kIdleWait);
      continue;
    }
    FrameSet& target = haveSlot ? frames_[slot] : scratch_;
    const SourceStatus status = source_.next(target, kSourceTimeout);
    if (status == SourceStatus::End) {
      if (haveSlot) freeFrames_.push_back(slot);
      sourceEnded_.store(true, std::memory_order_release);
      break;
    }
    if (status != SourceStatus::Frame) {
      if (haveSlot) freeFrames_.push_back(slot);
      continue;
    }
    const std::int64_t startNs = monotonicNs();
    framesCaptured_.fetch_add(1, std::memory_order_relaxed);
    if (options_.itemHook) options_.itemHook("capture", options_.itemHookContext);
    if (!haveSlot) {
      // Every slot is in use downstream: this frame cannot be kept.
      captureCounters_.dropped.fetch_add(1, std::memory_order_relaxed);
      finishItem(captureCounters_, startNs);
      continue;
    }
    captureNs_[slot] = startNs;
    if (!realTime) {
      // Stereo keeps consuming until capture is done, so this ends (also on stop).
      while (!frameQueue_.push(slot)) std::this_thread::sleep_for(std::chrono::microseconds(200));
    } else {
      // Stereo may have made room while the source was read: the held frame goes first.
      if (pending != kNone && frameQueue_.push(pending)) {
        pending = kNone;
        skipOldest_.store(false, std::memory_order_release);
      }
      if (pending != kNone) {
        // Still no room: the held frame is now the oldest not queued.
        freeFrames_.push_back(pending);
        captureCounters_.dropped.fetch_add(1, std::memory_order_relaxed);
        pending = slot;
      } else if (!frameQueue_.push(slot)) {
        if (dropOldest) {
          pending = slot;
          skipOldest_.store(true, std::memory_order_release);
        } else {
          freeFrames_.push_back(slot);
          captureCounters_.dropped.fetch_add(1, std::memory_order_relaxed);
        }
      }
    }
    finishItem(captureCounters_, startNs);
  }
  // Frames held back or waiting are still measured (stop drains the pipeline).
  if (pending != kNone) {
    skipOldest_.store(false, std::memory_order_release);
    while (!frameQueue_.push(pending)) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  publishHealth(true);
  captureDone_.store(true, std::memory_order_release);
  frameQueue_.wake();
}

template <typename Own>
void Pipeline::runWorkers(JobKind kind, std::uint32_t slot, Own&& own) {
  const int workers = options_.pipeline.stereoWorkers;
  jobKind_.store(kind, std::memory_order_relaxed);
  jobSlot_.store(slot, std::memory_order_relaxed);
  jobsDone_.store(0, std::memory_order_relaxed);
  jobGeneration_.fetch_add(1, std::memory_order_release);
  jobEvent_.notify();
  own();
  for (;;) {
    const auto generation = jobsDoneEvent_.generation();
    if (jobsDone_.load(std::memory_order_acquire) == workers) break;
    jobsDoneEvent_.waitFor(generation, std::chrono::milliseconds(100));
  }
}

void Pipeline::triangulateShared(std::uint32_t slot) {
  const int workers = options_.pipeline.stereoWorkers;
  const int rays = options_.scan.rayCount;
  profile::StereoFrame& frame = stereoFrames_[slot];
  if (workers == 0) {
    stereo_.triangulate(0, rays, frame);
    return;
  }
  // This thread takes the first share; worker w the share w + 1.
  const int share = (rays + workers) / (workers + 1);
  runWorkers(JobKind::Triangulate, slot, [&] { stereo_.triangulate(0, share, frame); });
}

void Pipeline::stereoWorkerLoop(int worker) {
  const int workers = options_.pipeline.stereoWorkers;
  const int rays = options_.scan.rayCount;
  const int share = (rays + workers) / (workers + 1);
  std::uint32_t seen = 0;
  while (!stereoDone_.load(std::memory_order_acquire)) {
    const auto generation = jobEvent_.generation();
    const std::uint32_t job = jobGeneration_.load(std::memory_order_acquire);
    if (job == seen) {
      jobEvent_.waitFor(generation, std::chrono::milliseconds(100));
      continue;
    }
    seen = job;
    const std::uint32_t slot = jobSlot_.load(std::memory_order_relaxed);
    if (jobKind_.load(std::memory_order_relaxed) == JobKind::TrackRight) {
      if (worker == 0) stereo_.trackRight(frames_[slot], stereoFrames_[slot]);
    } else {
      const int begin = share * (worker + 1);
      stereo_.triangulate(begin, std::min(rays, begin + share), stereoFrames_[slot]);
    }
    jobsDone_.fetch_add(1, std::memory_order_acq_rel);
    jobsDoneEvent_.notify();
  }
}

void Pipeline::stereoLoop() {
  std::int64_t framesSeen = 0;
  for (;;) {
    const auto generation = frameQueue_.generation();
    std::uint32_t slot = 0;
    if (!frameQueue_.pop(slot)) {
      if (captureDone_.load(std::memory_order_acquire) && frameQueue_.size() == 0) break;
      frameQueue_.waitFor(generation, kIdleWait);
      continue;
    }
    // drop-oldest: capture holds a newer frame back for want of room: skip this, the oldest.
    if (skipOldest_.exchange(false, std::memory_order_acq_rel)) {
      stereoCounters_.dropped.fetch_add(1, std::memory_order_relaxed);
      stereoReturn_.push(slot);
      continue;
    }
    // The plane that predicts this frame's disparities is fusion's after frame n - 2.
    while (framesFused_.load(std::memory_order_acquire) <
           framesSeen - profile::kPredictionPlaneLag + 1) {
      const auto fusedGeneration = fusedEvent_.generation();
      if (framesFused_.load(std::memory_order_acquire) >=
          framesSeen - profile::kPredictionPlaneLag + 1) {
        break;
      }
      fusedEvent_.waitFor(fusedGeneration, kIdleWait);
    }
    const std::int64_t startNs = monotonicNs();
    if (options_.itemHook) options_.itemHook("stereo", options_.itemHookContext);
    profile::StereoFrame& stereoFrame = stereoFrames_[slot];
    stereo_.startFrame(frames_[slot], planes_.forFrame(framesSeen), stereoFrame);
    if (options_.pipeline.stereoWorkers > 0) {
      // The right image is tracked by worker 0 while this thread tracks the left.
      runWorkers(JobKind::TrackRight, slot, [&] { stereo_.trackLeft(frames_[slot], stereoFrame); });
    } else {
      stereo_.trackLeft(frames_[slot], stereoFrame);
      stereo_.trackRight(frames_[slot], stereoFrame);
    }
    triangulateShared(slot);
    ++framesSeen;
    while (!fusionQueue_.push(slot)) std::this_thread::yield();  // sized to the pool: never full
    finishItem(stereoCounters_, startNs);
  }
  stereoDone_.store(true, std::memory_order_release);
  jobEvent_.notify();
  fusionQueue_.wake();
}

void Pipeline::fusionLoop() {
  std::int64_t framesFused = 0;
  for (;;) {
    const auto generation = fusionQueue_.generation();
    std::uint32_t slot = 0;
    if (!fusionQueue_.pop(slot)) {
      if (stereoDone_.load(std::memory_order_acquire) && fusionQueue_.size() == 0) break;
      fusionQueue_.waitFor(generation, kIdleWait);
      continue;
    }
    // A free ring slot: wait for the publisher if it lags (it never blocks for long).
    std::uint32_t ringSlot = 0;
    for (;;) {
      std::uint32_t returned = 0;
      while (ringReturn_.pop(returned)) freeRings_.push_back(returned);
      if (!freeRings_.empty()) break;
      const auto ringGeneration = ringReturn_.generation();
      if (ringReturn_.pop(returned)) {
        freeRings_.push_back(returned);
        break;
      }
      ringReturn_.waitFor(ringGeneration, kIdleWait);
    }
    ringSlot = freeRings_.back();
    freeRings_.pop_back();

    const std::int64_t startNs = monotonicNs();
    if (options_.itemHook) options_.itemHook("fusion", options_.itemHookContext);
    profile::RingScan& ring = rings_[ringSlot];
    fusion_.fuse(stereoFrames_[slot], frames_[slot].rgb, ring);
    const std::optional<geometry::Plane> plane = fusion_.laserPlane();
    planes_.record(framesFused, plane);
    ++framesFused;
    framesFused_.store(framesFused, std::memory_order_release);
    fusedEvent_.notify();
    {
      const std::lock_guard lock(sharedMutex_);
      sharedPlane_ = plane;
      sharedPlaneResidualMm_ = fusion_.planeEstimator().rmsResidualMm();
    }
    ringRawSlot_[ringSlot] = -1;
    if (options_.rawEveryNth > 0 && frames_[slot].index % options_.rawEveryNth == 0) {
      keepRawFrame(slot, ringSlot);
    }
    RingTiming& timing = ringTimings_[ringSlot];
    timing.sequence = static_cast<std::uint64_t>(framesFused - 1);
    timing.captureNs = captureNs_[slot];
    timing.measuredNs = monotonicNs();
    frameReturn_.push(slot);  // sized to the pool: never full
    while (!ringQueue_.push(ringSlot)) std::this_thread::yield();
    finishItem(fusionCounters_, startNs);
  }
  fusionDone_.store(true, std::memory_order_release);
  ringQueue_.wake();
}

void Pipeline::keepRawFrame(std::uint32_t slot, std::uint32_t ringSlot) {
  std::uint32_t returned = 0;
  while (rawReturn_.pop(returned)) freeRaw_.push_back(returned);
  if (freeRaw_.empty()) {
    rawFramesSkipped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::uint32_t raw = freeRaw_.back();
  freeRaw_.pop_back();
  const FrameSet& from = frames_[slot];
  FrameSet& to = rawFrames_[raw];
  from.left.copyTo(to.left);  // into the buffers allocated at start
  from.right.copyTo(to.right);
  if (from.rgb.empty()) {
    to.rgb.release();
  } else {
    from.rgb.copyTo(to.rgb);
  }
  to.index = from.index;
  to.timestampNs = from.timestampNs;
  to.encoderCounts = from.encoderCounts;
  ringRawSlot_[ringSlot] = static_cast<std::int32_t>(raw);
}

void Pipeline::publishLoop() {
  auto nextTick = std::chrono::steady_clock::now();
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= nextTick) {
      sink_.tick();
      nextTick = now + options_.tickInterval;
    }
    const auto generation = ringQueue_.generation();
    std::uint32_t slot = 0;
    if (!ringQueue_.pop(slot)) {
      if (fusionDone_.load(std::memory_order_acquire) && ringQueue_.size() == 0) break;
      ringQueue_.waitFor(generation, std::min<std::chrono::nanoseconds>(
                                         kIdleWait, nextTick - std::chrono::steady_clock::now()));
      continue;
    }
    const std::int64_t startNs = monotonicNs();
    if (options_.itemHook) options_.itemHook("publish", options_.itemHookContext);
    const std::int32_t raw = ringRawSlot_[slot];
    sink_.publishRing(rings_[slot], ringTimings_[slot],
                      raw >= 0 ? &rawFrames_[static_cast<std::size_t>(raw)] : nullptr);
    if (raw >= 0) rawReturn_.push(static_cast<std::uint32_t>(raw));
    ringReturn_.push(slot);
    finishItem(publishCounters_, startNs);
  }
  sink_.tick();
  sink_.finish();
  publishDone_.store(true, std::memory_order_release);
}

PipelineSnapshot Pipeline::snapshot() const {
  PipelineSnapshot snapshot;
  auto stage = [](const char* name, const StageCounters& counters, const IndexQueue* queue) {
    StageSnapshot s;
    s.name = name;
    s.processed = counters.processed.load(std::memory_order_relaxed);
    s.dropped = counters.dropped.load(std::memory_order_relaxed);
    s.busyNs = counters.busyNs.load(std::memory_order_relaxed);
    s.lastProgressNs = counters.lastProgressNs.load(std::memory_order_relaxed);
    if (queue) {
      s.queueDepth = queue->size();
      s.queueCapacity = queue->capacity();
      s.workWaiting = s.queueDepth > 0;
    }
    return s;
  };
  snapshot.stages.push_back(stage("capture", captureCounters_, nullptr));
  snapshot.stages.push_back(stage("stereo", stereoCounters_, &frameQueue_));
  snapshot.stages.push_back(stage("fusion", fusionCounters_, &fusionQueue_));
  snapshot.stages.push_back(stage("publish", publishCounters_, &ringQueue_));
  snapshot.measuring = measuring_.load(std::memory_order_acquire);
  snapshot.sourceEnded = sourceEnded_.load(std::memory_order_acquire);
  snapshot.finished = finished();
  // Capture has work whenever it is measuring a source that has not ended.
  snapshot.stages[0].workWaiting =
      snapshot.measuring && !snapshot.sourceEnded && !captureDone_.load(std::memory_order_acquire);
  snapshot.framesCaptured = framesCaptured_.load(std::memory_order_relaxed);
  snapshot.rawFramesSkipped = rawFramesSkipped_.load(std::memory_order_relaxed);
  snapshot.sourceDescription = sourceDescription_;
  const std::lock_guard lock(sharedMutex_);
  snapshot.source = sourceHealth_;
  snapshot.laserPlane = sharedPlane_;
  snapshot.laserPlaneResidualMm = sharedPlaneResidualMm_;
  return snapshot;
}

}  // namespace pipescan::pipeline
