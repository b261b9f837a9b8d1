// A writer killed with SIGKILL in the middle of a recording loses at most its open chunk: every
// message of every chunk it wrote before is read back intact, and the cut is reported.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "pipescan/record/mcap_reader.h"
#include "pipescan/record/mcap_writer.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using pipescan::record::McapMessage;
using pipescan::record::McapReader;
using pipescan::record::McapWriter;
using pipescan::record::McapWriterOptions;
using pipescan::testing::countedPayload;
using pipescan::testing::payloadCounter;
using pipescan::testing::TempDir;

namespace {

constexpr std::uint64_t kFlushEvery = 37;  // messages; chunks also close at chunkBytes

// The child: writes counted messages of varying size forever (or until a generous cap), flushing
// every kFlushEvery messages and reporting through `progress` how many messages are flushed.
[[noreturn]] void writeUntilKilled(const std::filesystem::path& path, int progress) {
  McapWriterOptions options;
  options.chunkBytes = 16 * 1024;
  options.chunkMaxAgeNs = 0;
  options.syncEveryChunk = false;  // surviving SIGKILL needs only the write(), not the disk
  McapWriter writer(options);
  if (!writer.open(path)) {
    _exit(2);
  }
  const std::uint16_t schema = writer.addSchema("pipescan.RingScan", "protobuf", {});
  const std::uint16_t channel = writer.addChannel(schema, "/scan/ring", "protobuf");
  for (std::uint64_t counter = 0; counter < 50'000'000; ++counter) {
    if (!writer.write(channel, static_cast<std::uint32_t>(counter), counter * 1000, counter,
                      countedPayload(counter, 16 + (counter * 53) % 700))) {
      _exit(3);
    }
    if ((counter + 1) % kFlushEvery == 0) {
      if (!writer.flush()) {
        _exit(4);
      }
      const std::uint64_t flushed = counter + 1;
      if (::write(progress, &flushed, sizeof flushed) != sizeof flushed) {
        _exit(5);
      }
    }
  }
  _exit(6);  // never close(): the file stays without summary, like after a crash
}

}  // namespace

TEST_CASE("after kill -9 every message of every written chunk is intact", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "killed.mcap";
  int pipeEnds[2];
  REQUIRE(::pipe(pipeEnds) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(pipeEnds[0]);
    writeUntilKilled(path, pipeEnds[1]);
  }
  ::close(pipeEnds[1]);
  // Let it run until it has flushed a few thousand messages, then kill it mid-stride.
  std::uint64_t flushed = 0;
  while (flushed < 3000) {
    std::uint64_t report = 0;
    if (::read(pipeEnds[0], &report, sizeof report) != sizeof report) {
      break;
    }
    flushed = report;
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(pipeEnds[0]);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(flushed >= 3000);

  McapReader reader(path);
  McapMessage message;
  std::uint64_t expected = 0;
  while (reader.next(message)) {
    REQUIRE(payloadCounter(message.payload) == static_cast<std::int64_t>(expected));
    REQUIRE(message.sequence == expected);
    REQUIRE(message.logTimeNs == expected * 1000);
    REQUIRE(message.topic == "/scan/ring");
    ++expected;
  }
  const auto& report = reader.report();
  INFO(report.problem);
  CHECK(expected >= flushed);  // everything flushed before the kill is there
  CHECK(report.messagesRecovered == expected);
  CHECK_FALSE(report.complete);
  CHECK_THAT(report.problem,
             Catch::Contains("killed.mcap") &&
                 Catch::Contains(std::to_string(expected) + " messages before it are intact"));
  CHECK(report.unusableTailBytes < report.fileBytes);
}
