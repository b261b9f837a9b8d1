#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "pipescan/pipeline/pipeline.h"
#include "pipescan/pipeline/stage_table.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/service/stage_supervisor.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/source/sim_source.h"

namespace {

using namespace pipescan;

// Keeps a copy of every ring the pipeline publishes.
class CollectingSink final : public pipeline::RingSink {
 public:
  void publishRing(const profile::RingScan& ring, const pipeline::RingTiming& timing,
                   const FrameSet* rawFrame) override {
    rings.push_back(ring);
    timings.push_back(timing);
    if (rawFrame) rawIndices.push_back(rawFrame->index);
  }
  void tick() override { ++ticks; }
  void finish() override { finished = true; }

  std::vector<profile::RingScan> rings;
  std::vector<pipeline::RingTiming> timings;
  std::vector<std::int64_t> rawIndices;
  int ticks = 0;
  bool finished = false;
};

sim::ScenarioParams smallScenario(std::int64_t frames) {
  sim::ScenarioParams params = sim::makeScenario("defects_300");
  params.frameCount = frames;
  return params;
}

void requireSameRing(const profile::RingScan& a, const profile::RingScan& b) {
  REQUIRE(a.frameIndex == b.frameIndex);
  REQUIRE(a.valid == b.valid);
  REQUIRE(a.distanceMm == b.distanceMm);
  REQUIRE(a.diameterMm == b.diameterMm);
  REQUIRE(a.ovalityPct == b.ovalityPct);
  REQUIRE(a.centerMm == b.centerMm);
  REQUIRE(a.axis == b.axis);
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const auto& p = a.points[i];
    const auto& q = b.points[i];
    REQUIRE(p.valid == q.valid);
    if (!p.valid) continue;
    REQUIRE(p.positionMm == q.positionMm);
    REQUIRE(p.deviationMm == q.deviationMm);
    REQUIRE(p.method == q.method);
    REQUIRE(p.hasColour == q.hasColour);
    REQUIRE(p.red == q.red);
  }
}

}  // namespace

TEST_CASE("The pipeline's threads give exactly the rings of the sequential scan core") {
  constexpr std::int64_t kFrames = 24;
  const sim::ScenarioParams params = smallScenario(kFrames);
  const int workers = GENERATE(0, 1);

  source::SimFrameSource source(params, {.paced = false, .frames = kFrames, .prerender = 0});
  CollectingSink sink;
  pipeline::PipelineOptions options;
  options.scan.rayCount = 2000;
  options.pipeline.stereoWorkers = workers;
  options.pipeline.queueDepth = 2;
  options.rawEveryNth = 10;
  options.pipeline.framePool = 8;
  {
    pipeline::Pipeline pipe(source, sink, options);
    pipe.start();
    pipe.join();  // The source ends after kFrames; the pipeline drains and ends.
    const auto snapshot = pipe.snapshot();
    CHECK(snapshot.finished);
    CHECK(snapshot.sourceEnded);
    CHECK(snapshot.framesCaptured == kFrames);
    for (const auto& stage : snapshot.stages) CHECK(stage.dropped == 0);
  }
  REQUIRE(sink.finished);
  REQUIRE(sink.rings.size() == kFrames);
  CHECK(sink.rawIndices == std::vector<std::int64_t>{0, 10, 20});  // every 10th, by index

  sim::Simulator simulator(params);
  profile::ScanCore core(simulator.rig(), options.scan);
  FrameSet frame;
  profile::RingScan ring;
  int valid = 0;
  for (std::int64_t k = 0; k < kFrames; ++k) {
    simulator.render(k, frame);
    core.process(frame, ring);
    requireSameRing(sink.rings[static_cast<std::size_t>(k)], ring);
    CHECK(sink.timings[static_cast<std::size_t>(k)].sequence == static_cast<std::uint64_t>(k));
    valid += ring.valid ? 1 : 0;
  }
  CHECK(valid == kFrames);
}

namespace {

// Makes the stage named in `context` slow (a stand-in for a core that cannot keep up).
void slowStage(const char* stage, void* context) {
  if (std::string_view(stage) == static_cast<const char*>(context)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
}

}  // namespace

TEST_CASE("A lagging stage makes capture drop by the policy, counted, never blocking it") {
  const auto policy = GENERATE(pipeline::DropPolicy::DropNewest, pipeline::DropPolicy::DropOldest);
  constexpr std::int64_t kFrames = 60;
  sim::ScenarioParams params = smallScenario(kFrames);
  params.fps = 200.0;  // 5 ms a frame against a 30 ms stage
  source::SimFrameSource source(params, {.paced = true, .frames = kFrames, .prerender = 8});
  CollectingSink sink;
  pipeline::PipelineOptions options;
  options.scan.rayCount = 1000;
  options.pipeline.queueDepth = 2;
  options.pipeline.framePool = 8;
  options.pipeline.drop = policy;
  options.itemHook = slowStage;
  options.itemHookContext = const_cast<char*>(pipeline::stageName(pipeline::StageId::Fusion));
  pipeline::Pipeline pipe(source, sink, options);
  const auto started = std::chrono::steady_clock::now();
  pipe.start();
  pipe.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto snapshot = pipe.snapshot();

  // Capture kept the camera's pace: every frame was taken off the source.
  CHECK(snapshot.framesCaptured == kFrames);
  std::uint64_t dropped = 0;
  for (const auto& stage : snapshot.stages) dropped += stage.dropped;
  CHECK(dropped > 0);
  // Every frame is either published or counted as dropped: nothing vanishes.
  CHECK(sink.rings.size() + dropped == kFrames);
  // Frame indices show the gaps and stay in capture order.
  std::int64_t gaps = 0;
  for (std::size_t i = 1; i < sink.rings.size(); ++i) {
    REQUIRE(sink.rings[i].frameIndex > sink.rings[i - 1].frameIndex);
    gaps += sink.rings[i].frameIndex - sink.rings[i - 1].frameIndex - 1;
  }
  gaps += sink.rings.front().frameIndex + (kFrames - 1 - sink.rings.back().frameIndex);
  CHECK(static_cast<std::uint64_t>(gaps) == dropped);
  if (policy == pipeline::DropPolicy::DropOldest) {
    // The freshest frames win: the last frame captured is measured.
    CHECK(sink.rings.back().frameIndex == kFrames - 1);
  }
  CHECK(seconds < 10.0);
}

TEST_CASE("A stop request drains what was captured and ends every thread") {
  sim::ScenarioParams params = smallScenario(100000);
  source::SimFrameSource source(params, {.paced = false, .frames = 0, .prerender = 4});
  CollectingSink sink;
  pipeline::PipelineOptions options;
  options.scan.rayCount = 1000;
  pipeline::Pipeline pipe(source, sink, options);
  pipe.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pipe.requestStop();
  pipe.join();
  const auto snapshot = pipe.snapshot();
  CHECK(snapshot.finished);
  CHECK_FALSE(snapshot.sourceEnded);
  CHECK(sink.finished);
  CHECK(sink.rings.size() == snapshot.framesCaptured);
  CHECK(sink.rings.size() > 0);
}

TEST_CASE("Rendering ahead on several threads delivers the simulator's frames in order") {
  const sim::ScenarioParams params = smallScenario(5);
  source::SimFrameSource source(params,
                                {.paced = false, .frames = 5, .prerender = 0, .renderThreads = 2});
  sim::Simulator simulator(params);
  FrameSet expected;
  FrameSet delivered;
  for (std::int64_t k = 0; k < 5; ++k) {
    REQUIRE(source.next(delivered, std::chrono::seconds(30)) == source::SourceStatus::Frame);
    simulator.render(k, expected);
    CHECK(delivered.index == k);
    // The stamp is the delivery time, not the simulator's (test_sim_source_time.cpp).
    CHECK(delivered.encoderCounts == expected.encoderCounts);
    CHECK(cv::norm(delivered.left, expected.left, cv::NORM_INF) == 0.0);
    CHECK(cv::norm(delivered.rgb, expected.rgb, cv::NORM_INF) == 0.0);
  }
  CHECK(source.next(delivered, std::chrono::milliseconds(10)) == source::SourceStatus::End);
}

namespace {

// Holds the fusion stage at its first item until released: a hung stage.
struct HungFusion {
  std::mutex mutex;
  std::condition_variable released;
  bool release = false;
  std::atomic<bool> hung{false};
};

void hangFusion(const char* stage, void* context) {
  if (std::string_view(stage) != pipeline::stageName(pipeline::StageId::Fusion)) return;
  auto& hang = *static_cast<HungFusion*>(context);
  std::unique_lock lock(hang.mutex);
  hang.hung = true;
  hang.released.wait(lock, [&] { return hang.release; });
}

}  // namespace

TEST_CASE("The supervisor blames only the hung stage, not the stages queued behind it") {
  // Each stage beats its own heartbeat: with fusion hung on an item, stereo waits for fusion's
  // plane and capture (a recording: not real-time) for room in stereo's queue, and both say
  // that nothing waits for them, so the watchdog's message names fusion alone.
  constexpr std::int64_t kFrames = 30;
  source::SimFrameSource source(smallScenario(kFrames),
                                {.paced = false, .frames = kFrames, .prerender = 4});
  CollectingSink sink;
  pipeline::PipelineOptions options;
  options.scan.rayCount = 1000;
  options.pipeline.queueDepth = 2;
  options.pipeline.framePool = 8;
  HungFusion hang;
  options.itemHook = hangFusion;
  options.itemHookContext = &hang;
  pipeline::Pipeline pipe(source, sink, options);
  service::StageSupervisor supervisor({std::chrono::seconds(1)});
  for (const auto& stage : pipeline::kStages) {
    supervisor.watchStage(stage.name, pipe.heartbeat(stage.id));
  }
  pipe.start();

  std::optional<service::SupervisorVerdict> stalled;
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!stalled && std::chrono::steady_clock::now() < giveUp) {
    service::SupervisorVerdict verdict = supervisor.check(std::chrono::steady_clock::now());
    if (!verdict.healthy()) stalled = std::move(verdict);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  CHECK(hang.hung);
  const service::StageProgress fusion = pipe.heartbeat(pipeline::StageId::Fusion).read();
  const service::StageProgress stereo = pipe.heartbeat(pipeline::StageId::Stereo).read();
  const service::StageProgress capture = pipe.heartbeat(pipeline::StageId::Capture).read();
  {
    const std::lock_guard lock(hang.mutex);
    hang.release = true;
  }
  hang.released.notify_all();
  pipe.join();

  REQUIRE(stalled);
  REQUIRE(stalled->stalled.size() == 1);
  CHECK(stalled->stalled[0].stage == pipeline::stageName(pipeline::StageId::Fusion));
  CHECK(fusion.processed == 0);
  CHECK(fusion.waiting >= 1);  // the item in hand, and those queued behind it
  CHECK(stereo.waiting == 0);
  CHECK(capture.waiting == 0);
  // Released, it measures everything: nothing was dropped for the hang.
  CHECK(sink.rings.size() == static_cast<std::size_t>(kFrames));
}
