#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pipescan/common/frame_set.h"
#include "pipescan/config/daemon_config.h"
#include "pipescan/pipeline/frame_source.h"
#include "pipescan/pipeline/index_queue.h"
#include "pipescan/pipeline/wake_event.h"
#include "pipescan/profile/fusion_stage.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/profile/stereo_stage.h"

namespace pipescan::pipeline {

/// When a ring was captured and measured, and its place in the stream.
struct RingTiming {
  std::uint64_t sequence = 0;   ///< Rings handed to the sink, from 0 (gaps: none; drops happen
                                ///< before measuring and show as frame index gaps).
  std::int64_t captureNs = 0;   ///< CLOCK_MONOTONIC when capture received the frame set.
  std::int64_t measuredNs = 0;  ///< ... when fusion finished the ring.
};

/// Where measured rings go: the daemon's tether publisher and recorder, or a test's collector.
/// Called on the publish thread only.
class RingSink {
 public:
  virtual ~RingSink() = default;
  /// Every measured ring, in capture order, with the raw frame set it came from when the
  /// pipeline keeps raw frames (PipelineOptions::rawEveryNth; else null). Must not block for
  /// long: the fusion stage waits for free ring slots when this falls behind.
  virtual void publishRing(const profile::RingScan& ring, const RingTiming& timing,
                           const FrameSet* rawFrame) = 0;
  /// About every PipelineOptions::tickInterval, with or without rings (status, marks, flushing).
  virtual void tick() = 0;
  /// Once, after the last ring, before the publish thread ends (flush and close files).
  virtual void finish() = 0;
};

/// Counters of one pipeline stage, written by its thread, readable from any thread.
struct StageCounters {
  std::atomic<std::uint64_t> processed{0};      ///< Items finished.
  std::atomic<std::uint64_t> dropped{0};        ///< Items dropped here (by the drop policy).
  std::atomic<std::int64_t> busyNs{0};          ///< Time spent working, total.
  std::atomic<std::int64_t> lastProgressNs{0};  ///< CLOCK_MONOTONIC of the last finished item.
};

/// A copy of one stage's counters.
struct StageSnapshot {
  std::string name;
  std::uint64_t processed = 0;
  std::uint64_t dropped = 0;
  std::int64_t busyNs = 0;
  std::int64_t lastProgressNs = 0;
  std::size_t queueDepth = 0;  ///< Items waiting in the stage's input queue.
  std::size_t queueCapacity = 0;
  bool workWaiting = false;  ///< Input waiting (or, for capture, frames expected).
};

/// The whole pipeline's state for status messages and the watchdog. Plain value type.
struct PipelineSnapshot {
  std::vector<StageSnapshot> stages;  ///< capture, stereo, fusion, publish.
  SourceHealth source;
  std::string sourceDescription;
  bool measuring = false;
  bool sourceEnded = false;
  bool finished = false;                      ///< Every stage has ended (source end or stop).
  std::uint64_t framesCaptured = 0;           ///< Frame sets the source delivered.
  std::uint64_t rawFramesSkipped = 0;         ///< Raw sets not kept (both raw slots busy).
  std::optional<geometry::Plane> laserPlane;  ///< As fusion has it now.
  double laserPlaneResidualMm = 0.0;
};

/// Everything the pipeline is configured with, fixed at start.
struct PipelineOptions {
  profile::ScanCoreOptions scan;
  config::PipelineConfig pipeline;
  config::ThreadsConfig threads;
  std::chrono::milliseconds tickInterval{50};
  bool startMeasuring = true;
  /// Hand every Nth frame set (by frame index) to the sink with its ring, for the recorder;
  /// 0: none. Fusion copies it into one of two raw slots; when both are busy it is skipped
  /// (counted), never waited for.
  int rawEveryNth = 0;
  /// Called by each stage thread once per item with its name ("capture", "stereo", "fusion",
  /// "publish"): the hook for fault injection in tests of the daemon (may block). Null: none.
  void (*itemHook)(const char* stage, void* context) = nullptr;
  void* itemHookContext = nullptr;
};

/// pipescand's measuring pipeline: pinned threads with one job each, connected by SPSC queues of
/// slot indices into pools allocated at start (no image copies between stages, no heap
/// allocation per frame):
///
///   capture --frames--> stereo (+ workers) --frames--> fusion --rings--> publish (sink)
///      ^-------- free frame slots (from stereo's drops and from fusion) ----'      |
///                              free ring slots <-----------------------------------'
///
/// capture reads the source into a free frame slot; stereo runs the StereoStage (with
/// stereo_workers threads, worker 0 tracks the right image while stereo tracks the left, and
/// all share the rows' triangulation); fusion runs the FusionStage and colours the ring; publish
/// hands the ring to the sink. The laser plane that predicts frame k's disparities is fusion's
/// after frame k-2 (profile::kPredictionPlaneLag), exactly as in profile::ScanCore, so the
/// pipeline's rings equal `pipescan process`'s on the same frames.
///
/// Capture never waits for a real-time source's sake: when stereo lags and its queue is full,
/// drop-newest discards the frame just captured; drop-oldest keeps it (at most one held back)
/// and makes stereo skip the oldest waiting frame, so the freshest frames get measured. Each
/// drop is counted at the stage that made it; frame indices show the gaps. A source that is not
/// real-time is waited for instead (nothing dropped).
class Pipeline {
 public:
  /// Allocates every pool and the scan core's stages. Throws InputError for bad options.
  Pipeline(FrameSource& source, RingSink& sink, const PipelineOptions& options);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// Starts the threads; returns the thread placement warnings (empty when all applied).
  std::vector<std::string> start();
  /// Starts or pauses measuring (the source is not read while paused).
  void setMeasuring(bool measuring);
  /// Stops capturing; the frames already captured are measured and published, then every
  /// thread ends (finished() turns true).
  void requestStop();
  /// Every stage has ended.
  bool finished() const { return publishDone_.load(std::memory_order_acquire); }
  /// Waits for every thread to end (call after requestStop, or when the source ends).
  void join();

  PipelineSnapshot snapshot() const;
  /// The thread table: name, placement asked, for the start-up log.
  std::vector<std::pair<std::string, std::string>> threadTable() const;
  const geometry::Rig& rig() const { return source_.rig(); }
  int rayCount() const { return options_.scan.rayCount; }

 private:
  void captureLoop();
  void stereoLoop();
  void stereoWorkerLoop(int worker);
  void fusionLoop();
  void publishLoop();
  // What the stereo workers are asked to do for the current frame.
  enum class JobKind : std::uint8_t { TrackRight, Triangulate };
  bool takeFreeFrame(std::uint32_t& slot);
  void triangulateShared(std::uint32_t slot);
  void keepRawFrame(std::uint32_t slot, std::uint32_t ringSlot);
  // Posts `kind` on `slot` to every worker, runs `own` on this thread, waits for the workers.
  template <typename Own>
  void runWorkers(JobKind kind, std::uint32_t slot, Own&& own);
  std::string place(const std::string& name, const config::ThreadConfig& placement);

  FrameSource& source_;
  const std::string sourceDescription_;
  RingSink& sink_;
  PipelineOptions options_;

  profile::StereoStage stereo_;
  profile::FusionStage fusion_;

  std::vector<FrameSet> frames_;                    // frame pool
  std::vector<std::int64_t> captureNs_;             // per frame slot
  std::vector<profile::StereoFrame> stereoFrames_;  // one per frame slot
  std::vector<profile::RingScan> rings_;            // ring pool
  std::vector<RingTiming> ringTimings_;             // per ring slot
  std::vector<std::int32_t> ringRawSlot_;           // per ring slot: its raw frame slot, or -1
  std::vector<FrameSet> rawFrames_;                 // raw frame sets kept for the sink
  IndexQueue rawReturn_;                            // publish -> fusion (raw slots done)
  std::vector<std::uint32_t> freeRaw_;              // fusion's own free list
  std::atomic<std::uint64_t> rawFramesSkipped_{0};
  FrameSet scratch_;  // what capture reads when no slot is free

  IndexQueue frameQueue_;                  // capture -> stereo
  IndexQueue stereoReturn_;                // stereo -> capture (frames stereo dropped)
  IndexQueue fusionQueue_;                 // stereo -> fusion
  IndexQueue frameReturn_;                 // fusion -> capture (frames done)
  IndexQueue ringQueue_;                   // fusion -> publish
  IndexQueue ringReturn_;                  // publish -> fusion (rings done)
  std::vector<std::uint32_t> freeFrames_;  // capture's own free list
  std::vector<std::uint32_t> freeRings_;   // fusion's own free list

  // The prediction plane history, written by fusion, read by stereo.
  profile::PredictionPlaneHistory planes_;
  std::atomic<std::int64_t> framesFused_{0};
  WakeEvent fusedEvent_;

  // Stereo workers.
  std::atomic<std::uint32_t> jobGeneration_{0};
  std::atomic<std::uint32_t> jobSlot_{0};
  std::atomic<JobKind> jobKind_{JobKind::Triangulate};
  std::atomic<int> jobsDone_{0};
  WakeEvent jobEvent_;
  WakeEvent jobsDoneEvent_;

  std::atomic<bool> measuring_{true};
  std::atomic<bool> stopRequested_{false};
  std::atomic<bool> captureDone_{false};
  std::atomic<bool> sourceEnded_{false};
  std::atomic<bool> stereoDone_{false};
  std::atomic<bool> fusionDone_{false};
  std::atomic<bool> publishDone_{false};
  std::atomic<bool> skipOldest_{false};  // capture holds a frame back (drop-oldest)
  std::atomic<std::uint64_t> framesCaptured_{0};

  StageCounters captureCounters_;
  StageCounters stereoCounters_;
  StageCounters fusionCounters_;
  StageCounters publishCounters_;

  mutable std::mutex sharedMutex_;  // guards the copies below (off the per-item path)
  SourceHealth sourceHealth_;
  std::optional<geometry::Plane> sharedPlane_;
  double sharedPlaneResidualMm_ = 0.0;

  std::mutex warningsMutex_;
  std::vector<std::string> warnings_;
  std::vector<std::thread> threads_;
  bool started_ = false;
};

}  // namespace pipescan::pipeline
