// frames.csv's optional rgb_t_ns column (docs/simulator.md, "Colour timestamps"): a colour
// camera on its own clock, frame sets without a fresh colour image, and every FORMAT.md v1 RUN
// still read as before.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "io/io_test_data.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/run_reader.h"
#include "pipescan/io/run_writer.h"
#include "support/temp_dir.h"

using pipescan::FrameSet;
using pipescan::InputError;
using pipescan::geometry::Rig;
using pipescan::io::BadFramePolicy;
using pipescan::io::RunReader;
using pipescan::io::RunWriter;
using pipescan::testing::readLines;
using pipescan::testing::smallRig;
using pipescan::testing::syntheticFrame;
using pipescan::testing::TempDir;
using pipescan::testing::writeLines;

namespace {

constexpr const char* kHeaderWithColourTimes = "index,t_ns,encoder_counts,left,right,rgb,rgb_t_ns";

// A colour camera at 15 fps beside a 30 fps IR pair (t_ns = 1e9 + 33333333 k): every other set
// carries a colour image, exposed `lagNs` before the set.
struct HalfRateRun {
  std::vector<FrameSet> frames;
  std::vector<std::optional<std::int64_t>> colourTimes;
};

HalfRateRun halfRateRun(const Rig& rig, int count, std::int64_t lagNs) {
  HalfRateRun run;
  for (int k = 0; k < count; ++k) {
    const bool colour = k % 2 == 0;
    run.frames.push_back(syntheticFrame(rig, k, colour));
    run.colourTimes.push_back(
        colour ? std::optional<std::int64_t>(run.frames.back().timestampNs - lagNs) : std::nullopt);
  }
  return run;
}

}  // namespace

TEST_CASE("colour timestamps of a colour camera on its own clock read back per frame set",
          "[io][run][colour]") {
  const Rig rig = smallRig();
  for (const std::int64_t lagNs : {std::int64_t{0}, std::int64_t{7000000}, std::int64_t{-2500}}) {
    TempDir temp;
    const HalfRateRun run = halfRateRun(rig, 5, lagNs);
    {
      RunWriter writer(temp / "RUN", rig, false, true);
      for (std::size_t k = 0; k < run.frames.size(); ++k) {
        writer.write(run.frames[k], run.colourTimes[k]);
      }
    }
    const std::vector<std::string> lines = readLines(temp / "RUN" / "frames.csv");
    REQUIRE(lines.size() == 6);
    CHECK(lines[0] == kHeaderWithColourTimes);
    CHECK(lines[1] == "0,1000000000,-500,left/000000.png,right/000000.png,rgb/000000.png," +
                          std::to_string(1000000000 - lagNs));
    CHECK(lines[2] == "1,1033333333,-363,left/000001.png,right/000001.png,,");

    RunReader reader(temp / "RUN");
    CHECK(reader.hasColourTimestamps());
    CHECK_FALSE(reader.rgbTimestampNs());
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      INFO("lag " << lagNs << " frame " << k);
      const std::optional<FrameSet> frame = reader.next();
      REQUIRE(frame);
      CHECK(frame->index == run.frames[k].index);
      CHECK(frame->rgb.empty() == run.frames[k].rgb.empty());
      CHECK(reader.rgbTimestampNs() == run.colourTimes[k]);
    }
    CHECK_FALSE(reader.next());
  }
}

TEST_CASE("a FORMAT.md v1 RUN reads as before: colour taken at the set's time",
          "[io][run][colour]") {
  TempDir temp;
  const Rig rig = smallRig();
  {
    RunWriter writer(temp / "RUN", rig);
    for (int k = 0; k < 3; ++k) writer.write(syntheticFrame(rig, k, k != 1));
  }
  CHECK(readLines(temp / "RUN" / "frames.csv").front() ==
        "index,t_ns,encoder_counts,left,right,rgb");
  RunReader reader(temp / "RUN");
  CHECK_FALSE(reader.hasColourTimestamps());
  for (int k = 0; k < 3; ++k) {
    const std::optional<FrameSet> frame = reader.next();
    REQUIRE(frame);
    if (k == 1) {
      CHECK_FALSE(reader.rgbTimestampNs());
    } else {
      CHECK(reader.rgbTimestampNs() == frame->timestampNs);
    }
  }
}

TEST_CASE("the writer refuses colour timestamps it cannot record truthfully", "[io][run][colour]") {
  TempDir temp;
  const Rig rig = smallRig();
  {
    // Without the column there is nowhere to put a colour time.
    RunWriter writer(temp / "v1", rig);
    CHECK_THROWS_WITH(writer.write(syntheticFrame(rig, 0), std::int64_t{5}),
                      Catch::Contains("rgb_t_ns column"));
    CHECK(writer.framesWritten() == 0);
  }
  RunWriter writer(temp / "RUN", rig, false, true);
  CHECK_THROWS_WITH(writer.write(syntheticFrame(rig, 0, false), std::int64_t{5}),
                    Catch::Contains("without a colour image"));
  writer.write(syntheticFrame(rig, 0), std::int64_t{900});
  // A colour image older than the one before is refused; no time given means the set's time.
  CHECK_THROWS_WITH(writer.write(syntheticFrame(rig, 1), std::int64_t{900}),
                    Catch::Contains("rgb_t_ns 900 is not after"));
  writer.write(syntheticFrame(rig, 1));
  CHECK(writer.framesWritten() == 2);
  CHECK(readLines(temp / "RUN" / "frames.csv").back() ==
        "1,1033333333,-363,left/000001.png,right/000001.png,rgb/000001.png,1033333333");
}

TEST_CASE("bad rgb_t_ns fields are reported by row, or skipped and counted", "[io][run][colour]") {
  const Rig rig = smallRig();
  const struct {
    const char* what;
    std::string row2;
    const char* phrase;
  } cases[] = {
      {"not an integer", "1,1033333333,-363,left/000001.png,right/000001.png,rgb/000001.png,1.5e9",
       "rgb_t_ns '1.5e9' is not a 64-bit integer"},
      {"missing with a colour image",
       "1,1033333333,-363,left/000001.png,right/000001.png,rgb/000001.png,",
       "rgb_t_ns '' is not a 64-bit integer"},
      {"given without a colour image", "1,1033333333,-363,left/000001.png,right/000001.png,,7",
       "rgb_t_ns '7' is given but rgb is empty"},
      {"not after the previous colour image",
       "1,1033333333,-363,left/000001.png,right/000001.png,rgb/000001.png,999999999",
       "rgb_t_ns 999999999 is not after the previous colour image's 1000000000"},
      {"six fields", "1,1033333333,-363,left/000001.png,right/000001.png,rgb/000001.png",
       "expected 7 comma-separated fields"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    TempDir temp;
    {
      RunWriter writer(temp / "RUN", rig, false, true);
      for (int k = 0; k < 3; ++k) writer.write(syntheticFrame(rig, k));
    }
    std::vector<std::string> lines = readLines(temp / "RUN" / "frames.csv");
    lines[2] = c.row2;
    writeLines(temp / "RUN" / "frames.csv", lines);
    {
      RunReader reader(temp / "RUN");
      REQUIRE(reader.next());
      CHECK_THROWS_WITH(reader.next(),
                        Catch::Contains("frames.csv row 2: ") && Catch::Contains(c.phrase));
      const std::optional<FrameSet> third = reader.next();
      REQUIRE(third);
      CHECK(third->index == 2);
      CHECK(reader.rgbTimestampNs() == third->timestampNs);
    }
    RunReader skipping(temp / "RUN", BadFramePolicy::SkipAndCount);
    int frames = 0;
    while (skipping.next()) ++frames;
    CHECK(frames == 2);
    CHECK(skipping.framesSkipped() == 1);
    CHECK_THAT(skipping.lastSkipReason(), Catch::Contains(c.phrase));
  }
  // A header with another seventh column is not taken for this one.
  TempDir temp;
  {
    RunWriter writer(temp / "RUN", rig, false, true);
    writer.write(syntheticFrame(rig, 0));
  }
  std::vector<std::string> lines = readLines(temp / "RUN" / "frames.csv");
  lines[0] = "index,t_ns,encoder_counts,left,right,rgb,rgb_time";
  writeLines(temp / "RUN" / "frames.csv", lines);
  CHECK_THROWS_AS(RunReader(temp / "RUN"), InputError);
}
