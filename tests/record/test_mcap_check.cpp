// Our files read by an independent implementation: Foxglove's reference TypeScript reader
// (@mcap/core, indexed and streaming) through tools/mcap-check/check.js.

#include <sys/wait.h>

#include <cstdio>

#include <catch2/catch.hpp>

#include "pipescan/record/mcap_writer.h"
#include "pipescan/record/recorder.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using pipescan::record::McapWriter;
using pipescan::record::McapWriterOptions;
using pipescan::record::Recorder;
using pipescan::record::RecorderOptions;
using pipescan::testing::countedPayload;
using pipescan::testing::fakeSchemaData;
using pipescan::testing::TempDir;

namespace {

const std::filesystem::path kCheckDir =
    std::filesystem::path(PIPESCAN_SOURCE_DIR) / "tools" / "mcap-check";

struct CheckResult {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

// Runs check.js on `files`; FAILs the test (not skips it) when its packages are not installed.
CheckResult runCheck(const std::vector<std::filesystem::path>& files) {
  if (!std::filesystem::exists(kCheckDir / "node_modules" / "@mcap" / "core") ||
      !std::filesystem::exists(kCheckDir / "node_modules" / "@mcap" / "nodejs")) {
    FAIL("the packages of " << kCheckDir.string()
                            << " are not installed (no node_modules/@mcap); run tools/setup, "
                               "which runs npm ci there (Node.js 20 and npm needed)");
  }
  std::string command = "node '" + (kCheckDir / "check.js").string() + "'";
  for (const auto& file : files) {
    command += " '" + file.string() + "'";
  }
  command += " 2>&1";
  CheckResult result;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) {
    result.output.append(buffer, got);
  }
  const int status = ::pclose(pipe);
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (result.exitCode == 127) {
    FAIL("cannot run node (exit 127): install Node.js 20 and run tools/setup\n" << result.output);
  }
  return result;
}

McapWriterOptions smallChunks() {
  McapWriterOptions options;
  options.chunkBytes = 2048;
  options.syncEveryChunk = false;
  return options;
}

}  // namespace

TEST_CASE("@mcap/core reads our files with the same channels, schemas and counts", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "check.mcap";
  {
    McapWriter writer(smallChunks());
    REQUIRE(writer.open(path));
    const std::uint16_t ringSchema =
        writer.addSchema("pipescan.RingScan", "protobuf", fakeSchemaData("ring"));
    const std::uint16_t frameSchema =
        writer.addSchema("pipescan.FrameSet", "protobuf", fakeSchemaData("frameset"));
    const std::uint16_t ring = writer.addChannel(ringSchema, "/scan/ring", "protobuf");
    const std::uint16_t frames = writer.addChannel(frameSchema, "/camera/frames", "protobuf");
    for (std::uint64_t i = 0; i < 300; ++i) {
      const std::uint64_t t = 1'000'000'000'000 + i * 33'000'000;  // 30 Hz, chunks by age too
      REQUIRE(writer.write(ring, static_cast<std::uint32_t>(i), t, t, countedPayload(i, 150)));
      if (i % 10 == 0) {
        REQUIRE(writer.write(frames, static_cast<std::uint32_t>(i / 10), t + 1, t,
                             countedPayload(i, 3000)));  // larger than a chunk
      }
    }
    // A channel added mid-file, and one that never gets a message.
    const std::uint16_t late = writer.addChannel(0, "/late", "json");
    writer.addChannel(ringSchema, "/silent", "protobuf");
    REQUIRE(
        writer.write(late, 0, 1'000'000'000'000 + 300ull * 33'000'000, 0, countedPayload(1, 20)));
    REQUIRE(writer.close());
  }
  const CheckResult result = runCheck({path});
  INFO(result.output);
  REQUIRE(result.exitCode == 0);
  CHECK_THAT(
      result.output,
      Catch::Contains(R"("profile":"pipescan")") &&
          Catch::Contains(
              R"("schemas":[{"id":1,"name":"pipescan.RingScan","encoding":"protobuf","dataBytes":8},{"id":2,"name":"pipescan.FrameSet","encoding":"protobuf","dataBytes":12}])") &&
          Catch::Contains(R"({"id":3,"topic":"/late","schemaId":0,"messageEncoding":"json"})") &&
          Catch::Contains(
              R"("messageCountByTopic":{"/scan/ring":300,"/camera/frames":30,"/late":1,"/silent":0})") &&
          Catch::Contains(R"("messageCount":331)") &&
          Catch::Contains(R"("firstLogTimeNs":"1000000000000","lastLogTimeNs":"1009900000000")"));
}

TEST_CASE("@mcap/core reads every file of a rotating recorder", "[record]") {
  TempDir dir("pipescan-record");
  RecorderOptions options;
  options.directory = dir.path();
  options.rotateBytes = 30'000;
  options.minFreeBytes = 0;
  options.chunk = smallChunks();
  options.freeSpace = [](const std::filesystem::path&) { return std::uint64_t{1} << 40; };
  {
    Recorder recorder(options);
    const std::uint16_t ring = recorder.registerChannel(
        "/scan/ring", "pipescan.RingScan", "protobuf", fakeSchemaData("ring"), "protobuf");
    // A second channel on the same schema: each file holds that schema once.
    const std::uint16_t debug = recorder.registerChannel(
        "/scan/ring/debug", "pipescan.RingScan", "protobuf", fakeSchemaData("ring"), "protobuf");
    for (std::uint64_t i = 0; i < 400; ++i) {
      REQUIRE(recorder.write(ring, 5'000'000'000 + i * 1'000'000, 0, countedPayload(i, 200)));
      if (i % 50 == 0) {
        REQUIRE(recorder.write(debug, 5'000'000'000 + i * 1'000'000, 0, countedPayload(i, 20)));
      }
    }
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    files.push_back(entry.path());
  }
  REQUIRE(files.size() >= 3);
  const CheckResult result = runCheck(files);  // one JSON line per file
  INFO(result.output);
  REQUIRE(result.exitCode == 0);
  std::uint64_t total = 0;
  std::size_t lines = 0;
  const std::string key = R"("messageCountByTopic":{"/scan/ring":)";  // the indexed reader's
  for (std::size_t line = 0; line < result.output.size();
       line = result.output.find('\n', line) + 1, ++lines) {
    const auto end = result.output.find('\n', line);
    const auto at = result.output.find(key, line);
    REQUIRE(at < end);
    const std::string json = result.output.substr(line, end - line);
    CHECK_THAT(
        json,
        Catch::Contains(
            R"("schemas":[{"id":1,"name":"pipescan.RingScan","encoding":"protobuf","dataBytes":8}])") &&
            Catch::Contains(
                R"({"id":2,"topic":"/scan/ring/debug","schemaId":1,"messageEncoding":"protobuf"})"));
    total += std::stoull(result.output.substr(at + key.size()));
  }
  CHECK(lines == files.size());
  CHECK(total == 400);
}

TEST_CASE("check.js fails on a file cut short", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "cut.mcap";
  {
    McapWriter writer(smallChunks());
    REQUIRE(writer.open(path));
    const std::uint16_t channel = writer.addChannel(0, "/a", "protobuf");
    for (std::uint64_t i = 0; i < 50; ++i) {
      REQUIRE(writer.write(channel, 0, i, i, countedPayload(i, 100)));
    }
    REQUIRE(writer.close());
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 100);
  const CheckResult result = runCheck({path});
  INFO(result.output);
  CHECK(result.exitCode == 1);
  CHECK_THAT(result.output, Catch::Contains("mcap-check:") && Catch::Contains("cut.mcap"));
}
