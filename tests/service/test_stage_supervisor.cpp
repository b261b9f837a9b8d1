#include <catch2/catch.hpp>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "pipescan/service/stage_supervisor.h"

using pipescan::service::StageHeartbeat;
using pipescan::service::StageSupervisor;
using namespace std::chrono_literals;

namespace {

// A fixed origin: the supervisor only sees differences, and a fake clock keeps tests exact.
const StageSupervisor::Clock::time_point t0{std::chrono::hours(1000)};

StageSupervisor makeSupervisor(std::chrono::nanoseconds stallTimeout = 2s) {
  return StageSupervisor(StageSupervisor::Options{stallTimeout});
}

}  // namespace

TEST_CASE("An idle stage is healthy however long it idles", "[service]") {
  auto supervisor = makeSupervisor();
  StageHeartbeat& capture = supervisor.registerStage("capture");
  capture.setWaiting(0);
  CHECK(supervisor.check(t0).healthy());
  CHECK(supervisor.check(t0 + 1h).healthy());
}

TEST_CASE("A stage with work waiting and no progress stalls after stallTimeout", "[service]") {
  auto supervisor = makeSupervisor(2s);
  StageHeartbeat& fusion = supervisor.registerStage("fusion");
  fusion.beat(3);  // one item done, three more waiting, then it hangs
  CHECK(supervisor.check(t0).healthy());
  CHECK(supervisor.check(t0 + 1999ms).healthy());

  const auto verdict = supervisor.check(t0 + 2400ms);
  REQUIRE_FALSE(verdict.healthy());
  REQUIRE(verdict.stalled.size() == 1);
  CHECK(verdict.stalled[0].stage == "fusion");
  CHECK(verdict.stalled[0].stalledFor == 2400ms);
  CHECK(verdict.stalled[0].waiting == 3);
  CHECK(verdict.stalled[0].processed == 1);
  CHECK(verdict.stalled[0].message ==
        "stage 'fusion' made no progress for 2.4 s with 3 items waiting");
  CHECK(verdict.describe() == verdict.stalled[0].message);
}

TEST_CASE("A stage that keeps progressing stays healthy and a stalled one recovers", "[service]") {
  auto supervisor = makeSupervisor(2s);
  StageHeartbeat& stereo = supervisor.registerStage("stereo");
  stereo.setWaiting(5);
  for (int second = 0; second < 10; ++second) {
    stereo.beat(5);  // busy: the queue never drains, but items go through
    CHECK(supervisor.check(t0 + std::chrono::seconds(second)).healthy());
  }
  // Stops at t0 + 9 s with work waiting.
  CHECK(supervisor.check(t0 + 11s).stalled.size() == 1);
  stereo.beat(4);
  CHECK(supervisor.check(t0 + 12s).healthy());  // progress clears the stall at once
  CHECK(supervisor.check(t0 + 13s).healthy());
  CHECK_FALSE(supervisor.check(t0 + 14s).healthy());  // and it is timed afresh
}

TEST_CASE("Work arriving after a long idle spell starts the stall timer afresh", "[service]") {
  auto supervisor = makeSupervisor(2s);
  StageHeartbeat& publish = supervisor.registerStage("publish");
  publish.beat(0);
  CHECK(supervisor.check(t0).healthy());
  CHECK(supervisor.check(t0 + 60s).healthy());  // idle for a minute (scan paused)
  publish.setWaiting(1);                        // resumes; count unchanged since t0
  // Timed from the last check that saw it idle (t0 + 60 s), not from its last item (t0).
  CHECK(supervisor.check(t0 + 61s).healthy());
  const auto verdict = supervisor.check(t0 + 62s);
  REQUIRE(verdict.stalled.size() == 1);
  CHECK(verdict.stalled[0].message ==
        "stage 'publish' made no progress for 2.0 s with 1 item waiting");
}

TEST_CASE("Only the stalled stages are named, in registration order", "[service]") {
  auto supervisor = makeSupervisor(1s);
  StageHeartbeat& capture = supervisor.registerStage("capture");
  StageHeartbeat& stereo = supervisor.registerStage("stereo");
  StageHeartbeat& fusion = supervisor.registerStage("fusion");
  StageHeartbeat& publish = supervisor.registerStage("publish");
  capture.setWaiting(1);
  stereo.setWaiting(2);
  fusion.setWaiting(0);
  publish.setWaiting(7);
  CHECK(supervisor.check(t0).healthy());
  capture.beat(1);  // only capture progresses
  const auto verdict = supervisor.check(t0 + 1500ms);
  REQUIRE(verdict.stalled.size() == 2);
  CHECK(verdict.stalled[0].stage == "stereo");
  CHECK(verdict.stalled[1].stage == "publish");
  CHECK(verdict.describe() ==
        "stage 'stereo' made no progress for 1.5 s with 2 items waiting; "
        "stage 'publish' made no progress for 1.5 s with 7 items waiting");
  CHECK(supervisor.stageNames() ==
        std::vector<std::string>{"capture", "stereo", "fusion", "publish"});
}

TEST_CASE("Heartbeats stay valid as more stages register", "[service]") {
  auto supervisor = makeSupervisor(1s);
  StageHeartbeat& first = supervisor.registerStage("stage0");
  for (int i = 1; i < 100; ++i) supervisor.registerStage("stage" + std::to_string(i));
  first.setWaiting(1);
  CHECK(supervisor.check(t0).healthy());
  const auto verdict = supervisor.check(t0 + 1s);
  REQUIRE(verdict.stalled.size() == 1);
  CHECK(verdict.stalled[0].stage == "stage0");
  CHECK(reinterpret_cast<std::uintptr_t>(&first) % 64 == 0);  // own cache line
}

TEST_CASE("A heartbeat written by its stage thread is read whole by the supervisor", "[service]") {
  auto supervisor = makeSupervisor(1s);
  StageHeartbeat& stage = supervisor.registerStage("stereo");
  constexpr std::uint64_t kItems = 200000;
  std::thread worker([&stage] {
    for (std::uint64_t i = 0; i < kItems; ++i) stage.beat(static_cast<std::uint32_t>(i % 4));
    stage.setWaiting(0);
  });
  std::uint64_t last = 0;
  while (last < kItems) {  // the counts the supervisor sees never go backwards
    const auto now = stage.read().processed;
    REQUIRE(now >= last);
    last = now;
  }
  worker.join();
  CHECK(stage.read().processed == kItems);
  CHECK(stage.read().waiting == 0);
}

TEST_CASE("StageSupervisor rejects bad stages and timeouts", "[service]") {
  CHECK_THROWS_AS(makeSupervisor(0s), std::invalid_argument);
  auto supervisor = makeSupervisor();
  supervisor.registerStage("fusion");
  CHECK_THROWS_WITH(supervisor.registerStage("fusion"),
                    Catch::Contains("stage 'fusion' is registered twice"));
  CHECK_THROWS_AS(supervisor.registerStage(""), std::invalid_argument);
}

TEST_CASE("The supervisor reads a heartbeat its stage owns, as the stage beats it", "[service]") {
  auto supervisor = makeSupervisor(1s);
  StageHeartbeat fusion;  // lives with the stage, as the pipeline's do
  StageHeartbeat publish;
  supervisor.watchStage("fusion", fusion);
  supervisor.watchStage("publish", publish);
  fusion.setWaiting(1);
  CHECK(supervisor.check(t0).healthy());
  const auto stalled = supervisor.check(t0 + 1s);
  REQUIRE(stalled.stalled.size() == 1);
  CHECK(stalled.stalled[0].stage == "fusion");
  fusion.beat(0);
  CHECK(supervisor.check(t0 + 2s).healthy());
  CHECK(supervisor.stageNames() == std::vector<std::string>{"fusion", "publish"});
  CHECK_THROWS_WITH(supervisor.watchStage("fusion", publish),
                    Catch::Contains("stage 'fusion' is registered twice"));
  CHECK_THROWS_AS(supervisor.watchStage("", publish), std::invalid_argument);
}

TEST_CASE("A heartbeat keeps a stage's drops, busy time and last progress", "[service]") {
  StageHeartbeat stage;
  CHECK(stage.read().processed == 0);
  CHECK(stage.read().lastProgressNs == 0);  // none yet
  stage.finishItem(1'000, 4'000, 2);
  stage.finishItem(10'000, 10'500, 0);
  stage.countDropped();
  stage.countDropped(2);
  const auto progress = stage.read();
  CHECK(progress.processed == 2);
  CHECK(progress.waiting == 0);
  CHECK(progress.busyNs == 3'500);
  CHECK(progress.lastProgressNs == 10'500);
  CHECK(progress.dropped == 3);
  CHECK(sizeof(StageHeartbeat) == 64);  // one cache line per stage, shared with no other stage
}
