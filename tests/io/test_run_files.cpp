#include <functional>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/io_test_data.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"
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

constexpr const char* kHeader = "index,t_ns,encoder_counts,left,right,rgb";

bool samePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

void requireSameFrame(const FrameSet& read, const FrameSet& written) {
  CHECK(read.index == written.index);
  CHECK(read.timestampNs == written.timestampNs);
  CHECK(read.encoderCounts == written.encoderCounts);
  CHECK(samePixels(read.left, written.left));
  CHECK(samePixels(read.right, written.right));
  CHECK(read.rgb.empty() == written.rgb.empty());
  if (!written.rgb.empty()) CHECK(samePixels(read.rgb, written.rgb));
}

// A RUN of frames 0..count-1 on smallRig(), all with colour.
std::filesystem::path writeRun(const TempDir& temp, int count = 4) {
  const auto directory = temp / "RUN";
  const Rig rig = smallRig();
  RunWriter writer(directory, rig);
  for (int i = 0; i < count; ++i) writer.write(syntheticFrame(rig, i));
  return directory;
}

void writeImage(const std::filesystem::path& path, const cv::Mat& image) {
  REQUIRE(cv::imwrite(path.string(), image));
}

void editRow(const std::filesystem::path& run, std::size_t dataRow,
             const std::function<std::string(const std::string&)>& edit) {
  std::vector<std::string> lines = readLines(run / "frames.csv");
  REQUIRE(dataRow < lines.size());
  lines[dataRow] = edit(lines[dataRow]);
  writeLines(run / "frames.csv", lines);
}

}  // namespace

TEST_CASE("a written RUN reads back frame by frame with identical pixels", "[io][run]") {
  TempDir temp;
  const Rig rig = smallRig();
  const auto directory = temp / "RUN";
  // Gaps in the index (dropped frames) are allowed; frame 2 has no colour image.
  std::vector<FrameSet> frames;
  for (const std::int64_t index : {0, 1, 2, 4, 5}) {
    frames.push_back(syntheticFrame(rig, index, index != 2));
  }
  {
    RunWriter writer(directory, rig);
    for (const FrameSet& frame : frames) writer.write(frame);
    CHECK(writer.framesWritten() == 5);
  }
  CHECK(readLines(directory / "frames.csv") ==
        std::vector<std::string>{
            kHeader, "0,1000000000,-500,left/000000.png,right/000000.png,rgb/000000.png",
            "1,1033333333,-363,left/000001.png,right/000001.png,rgb/000001.png",
            "2,1066666666,-226,left/000002.png,right/000002.png,",
            "4,1133333332,48,left/000004.png,right/000004.png,rgb/000004.png",
            "5,1166666665,185,left/000005.png,right/000005.png,rgb/000005.png"});
  CHECK_FALSE(std::filesystem::exists(directory / "rgb" / "000002.png"));

  RunReader reader(directory);
  CHECK(reader.frameCount() == 5);
  CHECK(reader.rig().rightFromLeft.translation == rig.rightFromLeft.translation);
  for (const FrameSet& written : frames) {
    INFO("frame " << written.index);
    const std::optional<FrameSet> read = reader.next();
    REQUIRE(read);
    requireSameFrame(*read, written);
  }
  CHECK_FALSE(reader.next());
  CHECK_FALSE(reader.next());
  CHECK(reader.framesSkipped() == 0);
  CHECK(reader.lastSkipReason().empty());
}

TEST_CASE("every frame written so far is readable while the recording goes on", "[io][run]") {
  TempDir temp;
  const Rig rig = smallRig();
  RunWriter writer(temp / "RUN", rig);
  for (int i = 0; i < 3; ++i) writer.write(syntheticFrame(rig, i));
  // The writer is still open (as when the recorder is killed now): nothing may wait in a buffer.
  RunReader reader(temp / "RUN");
  CHECK(reader.frameCount() == 3);
  for (int i = 0; i < 3; ++i) {
    const auto frame = reader.next();
    REQUIRE(frame);
    requireSameFrame(*frame, syntheticFrame(rig, i));
  }
  CHECK_FALSE(reader.next());
}

TEST_CASE("image names are zero-padded to 6 digits and grow beyond", "[io][run]") {
  TempDir temp;
  const Rig rig = smallRig();
  {
    RunWriter writer(temp / "RUN", rig);
    writer.write(syntheticFrame(rig, 999'999, false));
    writer.write(syntheticFrame(rig, 1'234'567, false));
  }
  const auto lines = readLines(temp / "RUN" / "frames.csv");
  REQUIRE(lines.size() == 3);
  CHECK_THAT(lines[1], Catch::Contains(",left/999999.png,right/999999.png,"));
  CHECK_THAT(lines[2], Catch::Contains(",left/1234567.png,right/1234567.png,"));
  RunReader reader(temp / "RUN");
  REQUIRE(reader.next());
  const auto last = reader.next();
  REQUIRE(last);
  CHECK(last->index == 1'234'567);
}

TEST_CASE("RunWriter refuses frames the reader would refuse, and writes nothing", "[io][run]") {
  TempDir temp;
  const Rig rig = smallRig();
  RunWriter writer(temp / "RUN", rig);
  writer.write(syntheticFrame(rig, 3));
  const auto good = [&] { return syntheticFrame(rig, 4); };
  const struct {
    std::string what;
    std::function<void(FrameSet&)> spoil;
    std::string phrase;
  } cases[] = {
      {"small left", [](FrameSet& f) { f.left = cv::Mat(24, 32, CV_8UC1, cv::Scalar(9)); },
       "left image is 32x24 8-bit single-channel, expected 64x48 8-bit single-channel"},
      {"colour right", [](FrameSet& f) { f.right = cv::Mat(48, 64, CV_8UC3); },
       "right image is 64x48 8-bit 3-channel"},
      {"16-bit left", [](FrameSet& f) { f.left = cv::Mat(48, 64, CV_16UC1); }, "16-bit"},
      {"missing left", [](FrameSet& f) { f.left.release(); }, "left image is empty"},
      {"grey colour image", [](FrameSet& f) { f.rgb = cv::Mat(24, 32, CV_8UC1); },
       "rgb image is 32x24 8-bit single-channel, expected 32x24 8-bit 3-channel"},
      {"large colour image", [](FrameSet& f) { f.rgb = cv::Mat(48, 64, CV_8UC3); },
       "rgb image is 64x48"},
      {"repeated index", [](FrameSet& f) { f.index = 3; }, "index is not after the previous"},
      {"negative index", [](FrameSet& f) { f.index = -1; }, ">= 0"},
      {"time going back",
       [](FrameSet& f) { f.timestampNs = syntheticFrame(smallRig(), 3).timestampNs; },
       "t_ns 1099999999 is not after the previous frame's 1099999999"},
  };
  for (const auto& testCase : cases) {
    INFO(testCase.what);
    FrameSet frame = good();
    testCase.spoil(frame);
    CHECK_THROWS_AS(writer.write(frame), InputError);
    CHECK_THROWS_WITH(writer.write(frame), Catch::Contains(testCase.phrase));
  }
  CHECK(writer.framesWritten() == 1);
  CHECK(readLines(temp / "RUN" / "frames.csv").size() == 2);
  CHECK_FALSE(std::filesystem::exists(temp / "RUN" / "left" / "000004.png"));
  writer.write(good());  // a refused frame does not spoil the writer
  CHECK(writer.framesWritten() == 2);
}

TEST_CASE("RunWriter keeps existing data unless told to overwrite, and then only its own",
          "[io][run]") {
  TempDir temp;
  const Rig rig = smallRig();
  const auto directory = temp / "RUN";
  {
    RunWriter writer(directory, rig);
    for (int i = 0; i < 5; ++i) writer.write(syntheticFrame(rig, i));
  }
  pipescan::testing::writeText(directory / "notes.txt", "pipe 7, north shaft\n");
  pipescan::testing::writeText(directory / "left" / "calib.png", "not a frame");
  CHECK_THROWS_WITH(RunWriter(directory, rig), Catch::Contains("is not empty"));
  CHECK(readLines(directory / "frames.csv").size() == 6);

  {
    RunWriter writer(directory, rig, true);
    writer.write(syntheticFrame(rig, 0));
    writer.write(syntheticFrame(rig, 1));
  }
  RunReader reader(directory);
  CHECK(reader.frameCount() == 2);
  CHECK_FALSE(std::filesystem::exists(directory / "left" / "000004.png"));
  CHECK_FALSE(std::filesystem::exists(directory / "rgb" / "000003.png"));
  CHECK(std::filesystem::exists(directory / "notes.txt"));
  CHECK(std::filesystem::exists(directory / "left" / "calib.png"));

  // A rig that would not load back is refused before anything is deleted.
  Rig bad = rig;
  bad.encoderCountsPerRev = 0;
  CHECK_THROWS_WITH(RunWriter(directory, bad, true), Catch::Contains("encoder_counts_per_rev"));
  CHECK(RunReader(directory).frameCount() == 2);

  pipescan::testing::writeText(temp / "file", "x");
  CHECK_THROWS_WITH(RunWriter(temp / "file", rig), Catch::Contains("not a directory"));
}

TEST_CASE("each bad frames.csv row or image is reported by row, or skipped and counted",
          "[io][run]") {
  const Rig rig = smallRig();
  const cv::Mat colourIr(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  const struct {
    std::string what;
    std::function<void(const std::filesystem::path&)> spoilRow2;
    std::string phrase;
  } cases[] = {
      {"missing image",
       [](const auto& run) { std::filesystem::remove(run / "right" / "000001.png"); },
       "right image 'right/000001.png' does not exist"},
      {"wrong size",
       [](const auto& run) {
         writeImage(run / "left" / "000001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(7)));
       },
       "left image 'left/000001.png' is 32x24 8-bit single-channel, expected 64x48"},
      {"colour where grey belongs (not converted)",
       [&](const auto& run) { writeImage(run / "left" / "000001.png", colourIr); },
       "left image 'left/000001.png' is 64x48 8-bit 3-channel, expected 64x48 8-bit "
       "single-channel"},
      {"16-bit IR image",
       [](const auto& run) {
         writeImage(run / "right" / "000001.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(700)));
       },
       "is 64x48 16-bit single-channel"},
      {"grey colour image",
       [](const auto& run) {
         writeImage(run / "rgb" / "000001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(7)));
       },
       "rgb image 'rgb/000001.png' is 32x24 8-bit single-channel, expected 32x24 8-bit 3-channel"},
      {"undecodable image",
       [](const auto& run) {
         pipescan::testing::writeText(run / "left" / "000001.png", "truncated");
       },
       "left image 'left/000001.png' cannot be decoded"},
      {"five fields",
       [](const auto& run) {
         editRow(run, 2, [](const std::string&) { return "1,1033333333,-363,left/000001.png"; });
       },
       "expected 6 comma-separated fields"},
      {"non-integer index",
       [](const auto& run) {
         editRow(run, 2, [](const std::string& row) { return "1x" + row.substr(1); });
       },
       "index '1x' is not a 64-bit integer"},
      {"empty t_ns",
       [](const auto& run) {
         editRow(run, 2, [](const std::string&) {
           return "1,,-363,left/000001.png,right/000001.png,rgb/000001.png";
         });
       },
       "t_ns '' is not"},
      {"time going back",
       [](const auto& run) {
         editRow(run, 2, [](const std::string&) {
           return "1,900,-363,left/000001.png,right/000001.png,rgb/000001.png";
         });
       },
       "t_ns 900 is not after the previous row's 1000000000"},
      {"repeated index",
       [](const auto& run) {
         editRow(run, 2, [](const std::string& row) { return "0" + row.substr(1); });
       },
       "index 0 is not after the previous row's 0"},
      {"no left image",
       [](const auto& run) {
         editRow(run, 2, [](const std::string&) {
           return "1,1033333333,-363,,right/000001.png,rgb/000001.png";
         });
       },
       "left is empty"},
      {"absolute path",
       [](const auto& run) {
         editRow(run, 2, [&](const std::string&) {
           return "1,1033333333,-363," + (run / "left" / "000001.png").string() +
                  ",right/000001.png,rgb/000001.png";
         });
       },
       "is an absolute path"},
  };
  for (const auto& testCase : cases) {
    INFO(testCase.what);
    for (const BadFramePolicy policy : {BadFramePolicy::Throw, BadFramePolicy::SkipAndCount}) {
      TempDir temp;
      const auto run = writeRun(temp);
      testCase.spoilRow2(run);
      const std::string where = (run / "frames.csv").string() + " row 2: ";
      RunReader reader(run, policy);
      CHECK(reader.frameCount() == 4);
      const auto first = reader.next();
      REQUIRE(first);
      CHECK(first->index == 0);
      if (policy == BadFramePolicy::Throw) {
        CHECK_THROWS_WITH(reader.next(),
                          Catch::StartsWith(where) && Catch::Contains(testCase.phrase));
      }
      // Either way the reader goes on with the rows after the bad one.
      for (const std::int64_t index : {2, 3}) {
        const auto frame = reader.next();
        REQUIRE(frame);
        requireSameFrame(*frame, syntheticFrame(rig, index));
      }
      CHECK_FALSE(reader.next());
      if (policy == BadFramePolicy::SkipAndCount) {
        CHECK(reader.framesSkipped() == 1);
        CHECK_THAT(reader.lastSkipReason(),
                   Catch::StartsWith(where) && Catch::Contains(testCase.phrase));
      } else {
        CHECK(reader.framesSkipped() == 0);
      }
    }
  }
}

TEST_CASE("a RUN without its rig, index or header fails at open under both policies", "[io][run]") {
  const struct {
    std::string what;
    std::function<void(const std::filesystem::path&)> spoil;
    std::string phrase;
  } cases[] = {
      {"missing rig.yaml", [](const auto& run) { std::filesystem::remove(run / "rig.yaml"); },
       "rig.yaml: is missing"},
      {"malformed rig.yaml",
       [](const auto& run) {
         auto text = pipescan::testing::readText(run / "rig.yaml");
         text.replace(text.find("encoder_counts_per_rev: 4096"), 28, "encoder_counts_per_rev: -1");
         pipescan::testing::writeText(run / "rig.yaml", text);
       },
       "key 'encoder_counts_per_rev'"},
      {"missing frames.csv", [](const auto& run) { std::filesystem::remove(run / "frames.csv"); },
       "frames.csv: is missing"},
      {"empty frames.csv",
       [](const auto& run) { pipescan::testing::writeText(run / "frames.csv", ""); },
       "frames.csv: is empty; expected the header line '" + std::string(kHeader) + "'"},
      {"renamed column",
       [](const auto& run) {
         editRow(run, 0,
                 [](const std::string&) { return "index,t,encoder_counts,left,right,rgb"; });
       },
       "frames.csv: header is 'index,t,encoder_counts,left,right,rgb', expected '" +
           std::string(kHeader) + "'"},
      {"no header",
       [](const auto& run) {
         std::vector<std::string> lines = readLines(run / "frames.csv");
         lines.erase(lines.begin());
         writeLines(run / "frames.csv", lines);
       },
       "header is '0,1000000000,"},
  };
  for (const auto& testCase : cases) {
    INFO(testCase.what);
    for (const BadFramePolicy policy : {BadFramePolicy::Throw, BadFramePolicy::SkipAndCount}) {
      TempDir temp;
      const auto run = writeRun(temp, 2);
      testCase.spoil(run);
      CHECK_THROWS_AS(RunReader(run, policy), InputError);
      CHECK_THROWS_WITH(RunReader(run, policy),
                        Catch::StartsWith(run.string()) && Catch::Contains(testCase.phrase));
    }
  }
  TempDir temp;
  CHECK_THROWS_WITH(RunReader(temp / "absent"), Catch::Contains("does not exist"));
  pipescan::testing::writeText(temp / "file", "x");
  CHECK_THROWS_WITH(RunReader(temp / "file"), Catch::Contains("is not a directory"));
}

TEST_CASE("frames.csv from other tools: CRLF, byte-order mark and blank lines are read",
          "[io][run]") {
  TempDir temp;
  const Rig rig = smallRig();
  const auto run = writeRun(temp, 3);
  std::vector<std::string> lines = readLines(run / "frames.csv");
  lines[0] = "\xEF\xBB\xBF" + lines[0];
  lines.insert(lines.begin() + 2, "");  // a blank line between frames 0 and 1
  lines.push_back("");
  writeLines(run / "frames.csv", lines, "\r\n");
  RunReader reader(run);
  CHECK(reader.frameCount() == 3);
  for (int i = 0; i < 3; ++i) {
    const auto frame = reader.next();
    REQUIRE(frame);
    requireSameFrame(*frame, syntheticFrame(rig, i));
  }
  CHECK_FALSE(reader.next());

  // Row numbers count lines, blank ones too, so that "row N" is line N + 1 in an editor.
  lines[3] = "x" + lines[3];  // frame 1, on line 4
  writeLines(run / "frames.csv", lines, "\r\n");
  RunReader strict(run);
  REQUIRE(strict.next());
  CHECK_THROWS_WITH(strict.next(), Catch::Contains("frames.csv row 3: index 'x1'"));
}

TEST_CASE("a recording cut off mid-row keeps its complete frames", "[io][run]") {
  TempDir temp;
  const auto run = writeRun(temp, 3);
  const std::string text = pipescan::testing::readText(run / "frames.csv");
  pipescan::testing::writeText(run / "frames.csv", text + "3,1100000000,-89,left/0000");
  {
    RunReader reader(run, BadFramePolicy::Throw);
    CHECK(reader.frameCount() == 4);
    for (int i = 0; i < 3; ++i) REQUIRE(reader.next());
    CHECK_THROWS_WITH(reader.next(), Catch::Contains("row 4: expected 6") &&
                                         Catch::Contains("the recording may have been cut off"));
    CHECK_FALSE(reader.next());
  }
  RunReader reader(run, BadFramePolicy::SkipAndCount);
  int frames = 0;
  while (reader.next()) ++frames;
  CHECK(frames == 3);
  CHECK(reader.framesSkipped() == 1);
}
