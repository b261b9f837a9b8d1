#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/plane.h"
#include "pipescan/pipeline/ring_sink.h"
#include "pipescan/pipeline/stage_snapshot.h"
#include "pipescan/pipeline/stage_table.h"
#include "pipescan/pipeline/thread_placement.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/service/stage_heartbeat.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::pipeline {

/// The whole pipeline's state for status messages and the watchdog. Plain value type.
struct PipelineSnapshot {
  std::vector<StageSnapshot> stages;  ///< One per stage, in kStages order.
  source::SourceHealth source;
  std::string sourceDescription;
  bool measuring = false;
  bool sourceEnded = false;
  bool finished = false;                      ///< Every stage has ended (source end or stop).
  std::uint64_t framesCaptured = 0;           ///< Frame sets the source delivered.
  std::uint64_t rawFramesSkipped = 0;         ///< Raw sets not kept (both raw slots busy).
  std::optional<geometry::Plane> laserPlane;  ///< As fusion has it now.
  double laserPlaneResidualMm = 0.0;
};

/// What capture drops when the stages lag (a real-time source only).
enum class DropPolicy { DropOldest, DropNewest };

/// The pools and queues between the threads. Must be valid (the config reader checks every
/// range, naming the key): framePool 6..256 and >= queueDepth + 5 (the sets in flight besides
/// the queue), ringPool 3..256, queueDepth 1..128, stereoWorkers 0..3.
struct PoolOptions {
  int framePool = 10;  ///< Frame sets allocated at start.
  int ringPool = 16;   ///< Ring scans allocated at start.
  int queueDepth = 4;  ///< Capacity of each queue between stages.
  DropPolicy drop = DropPolicy::DropOldest;
  int stereoWorkers = 0;  ///< Extra threads sharing the stereo rows.

  bool operator==(const PoolOptions&) const = default;
};

/// Everything the pipeline is configured with, fixed at start. Must be valid (see PoolOptions);
/// the daemon's edge builds it from the config (daemon/options_from_config.h).
struct PipelineOptions {
  profile::ScanCoreOptions scan;
  PoolOptions pipeline;
  StagePlacements threads;
  std::chrono::milliseconds tickInterval{50};
  bool startMeasuring = true;
  /// Hand every Nth frame set (by frame index) to the sink with its ring, for the recorder;
  /// 0: none (>= 0). Fusion copies it into one of two raw slots; when both are busy it is skipped
  /// (counted), never waited for.
  int rawEveryNth = 0;
  /// Called by each stage thread once per item with its kStages name: the hook for fault
  /// injection in tests of the daemon (may block). Null: none.
  void (*itemHook)(const char* stage, void* context) = nullptr;
  void* itemHookContext = nullptr;
};

/// pipescand's measuring pipeline: the stages of kStages, each on its own pinned thread with one
/// job, connected by SPSC queues of slot indices into pools allocated at start (no image copies
/// between stages, no heap allocation per frame). docs/architecture.md draws it:
///
///   capture --frames--> stereo (+ workers) --frames--> fusion --rings--> publish (sink)
///      ^-------- free frame slots (from stereo's drops and from fusion) ----'      |
///                              free ring slots <-----------------------------------'
///
/// capture reads the source into a free frame slot and applies the drop policy; stereo runs
/// the StereoStage (with stereo_workers threads, worker 0 tracks the right image while stereo
/// tracks the left, and all share the rows' triangulation); fusion runs the FusionStage, which
/// colours the ring; publish hands the ring to the sink. The laser plane that predicts frame
/// k's disparities is fusion's after frame k-2 (profile::kPredictionPlaneLag), exactly as in
/// profile::ScanCore, so the pipeline's rings equal `pipescan process`'s on the same frames.
///
/// Capture never waits for a real-time source's sake: when stereo lags and its queue is full,
/// drop-newest discards the frame just captured; drop-oldest keeps it (at most one held back)
/// and makes stereo skip the oldest waiting frame, so the freshest frames get measured. Each
/// drop is counted at the stage that made it; frame indices show the gaps. A source that is not
/// real-time is waited for instead (nothing dropped).
///
/// Each stage beats its own heartbeat (service::StageHeartbeat): its counters for the status
/// messages and the supervisor, and the items waiting for it (0 while it waits for another
/// stage, which is then the one a stall is blamed on).
///
/// Thread-safety: the constructor, start(), join() and the destructor on one thread (the
/// owner's); setMeasuring(), requestStop(), finished(), snapshot(), heartbeat() and the
/// accessors on any thread.
class Pipeline {
 public:
  /// Allocates every pool and the scan core's stages. `options` must be valid (PipelineOptions).
  Pipeline(source::FrameSource& source, RingSink& sink, const PipelineOptions& options);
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
  bool finished() const;
  /// Waits for every thread to end (call after requestStop, or when the source ends).
  void join();

  PipelineSnapshot snapshot() const;
  /// The heartbeat stage `id` beats: its counters, read by the supervisor for the watchdog.
  /// Valid as long as the pipeline.
  const service::StageHeartbeat& heartbeat(StageId id) const;
  /// The thread table: name, placement asked, for the start-up log.
  std::vector<std::pair<std::string, std::string>> threadTable() const;
  const geometry::Rig& rig() const { return source_.rig(); }
  int rayCount() const { return options_.scan.rayCount; }

 private:
  struct Wiring;  // pools, channels and stages (pipeline.cpp)

  void place(const std::string& name, const ThreadPlacement& placement);

  source::FrameSource& source_;
  const PipelineOptions options_;
  std::unique_ptr<Wiring> wiring_;

  std::mutex warningsMutex_;
  std::vector<std::string> warnings_;
  std::vector<std::thread> threads_;
  bool started_ = false;
};

}  // namespace pipescan::pipeline
