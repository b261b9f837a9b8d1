// The simulated source stamps frame sets with CLOCK_MONOTONIC (docs/wire.md: capture_time_ns),
// as the cameras do, while delivering the simulator's frames otherwise unchanged.
#include <catch2/catch.hpp>

#include <chrono>
#include <string>

#include <opencv2/core.hpp>

#include "pipescan/common/monotonic_clock.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/source/sim_source.h"

namespace {

using namespace pipescan;

struct Mode {
  std::string name;
  source::SimSourceOptions options;
};

}  // namespace

TEST_CASE("The sim source stamps each frame set with CLOCK_MONOTONIC when it delivers it") {
  constexpr std::int64_t kFrames = 4;
  sim::ScenarioParams params = sim::makeScenario("defects_300");
  params.frameCount = kFrames;
  params.imaging.renderRgb = false;  // the colour image plays no part in the time
  const Mode mode = GENERATE(
      Mode{"live", {.paced = false, .frames = kFrames, .prerender = 0, .renderThreads = 1}},
      Mode{"render ahead", {.paced = false, .frames = kFrames, .prerender = 0, .renderThreads = 2}},
      Mode{"prerendered, cycled", {.paced = false, .frames = kFrames, .prerender = 2}},
      Mode{"paced", {.paced = true, .frames = kFrames, .prerender = 2}});
  INFO(mode.name);
  source::SimFrameSource source(params, mode.options);
  sim::Simulator simulator(params);
  FrameSet expected;
  FrameSet frame;
  std::int64_t previousNs = 0;
  for (std::int64_t k = 0; k < kFrames; ++k) {
    INFO("frame " << k);
    const std::int64_t beforeNs = monotonicNs();
    REQUIRE(source.next(frame, std::chrono::seconds(30)) == source::SourceStatus::Frame);
    const std::int64_t afterNs = monotonicNs();
    CHECK(frame.timestampNs >= beforeNs);
    CHECK(frame.timestampNs <= afterNs);
    CHECK(frame.timestampNs > previousNs);
    previousNs = frame.timestampNs;

    // Everything else is the simulator's frame (with prerender, cycled): what is measured.
    const std::int64_t rendered = mode.options.prerender > 0 ? k % mode.options.prerender : k;
    simulator.render(rendered, expected);
    CHECK(frame.index == k);
    if (rendered == k) CHECK(frame.encoderCounts == expected.encoderCounts);
    CHECK(cv::norm(frame.left, expected.left, cv::NORM_INF) == 0.0);
    CHECK(cv::norm(frame.right, expected.right, cv::NORM_INF) == 0.0);
  }
}
