// The Recorder as the daemon uses it: rotation, the disk-space guard, errors as state, and no
// allocation per message.

#include <atomic>
#include <cstdlib>
#include <new>
#include <regex>
#include <set>

#include <catch2/catch.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/record/recorder.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using pipescan::InputError;
using pipescan::record::McapMessage;
using pipescan::record::McapReader;
using pipescan::record::Recorder;
using pipescan::record::RecorderOptions;
using pipescan::testing::countedPayload;
using pipescan::testing::fakeSchemaData;
using pipescan::testing::payloadCounter;
using pipescan::testing::TempDir;

// Counts heap allocations of this thread, to check the steady state of write(). The replaced
// operator new/delete pair is malloc/free, which GCC cannot see through where it inlines them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
thread_local std::uint64_t allocations = 0;
}
void* operator new(std::size_t bytes) {
  ++allocations;
  if (void* memory = std::malloc(bytes == 0 ? 1 : bytes)) {
    return memory;
  }
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept {
  std::free(memory);
}
void operator delete(void* memory, std::size_t) noexcept {
  std::free(memory);
}

namespace {

constexpr std::uint64_t kMs = 1'000'000;
constexpr std::uint64_t kStartNs = 1'765'000'000'000'000'000;  // Dec 2025, ns since the epoch

RecorderOptions testOptions(const std::filesystem::path& directory) {
  RecorderOptions options;
  options.directory = directory;
  options.rotateBytes = 0;
  options.minFreeBytes = 0;
  options.resumeMarginBytes = 0;
  options.chunk.chunkBytes = 4096;
  options.chunk.chunkMaxAgeNs = 0;
  options.chunk.syncEveryChunk = false;
  options.freeSpace = [](const std::filesystem::path&) { return std::uint64_t{1} << 40; };
  options.wallClock = [] {
    return std::chrono::system_clock::time_point(std::chrono::seconds(1'797'218'100));
  };  // 2026-12-14T03:15:00Z
  return options;
}

std::vector<std::filesystem::path> mcapFiles(const std::filesystem::path& directory) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

struct FileContent {
  bool complete = false;
  std::vector<std::int64_t> counters;
  std::set<std::string> topics;
};

FileContent readFile(const std::filesystem::path& path) {
  FileContent content;
  McapReader reader(path);
  McapMessage message;
  while (reader.next(message)) {
    content.counters.push_back(payloadCounter(message.payload));
    content.topics.insert(std::string(message.topic));
  }
  content.complete = reader.report().complete;
  return content;
}

std::uint16_t registerRing(Recorder& recorder) {
  return recorder.registerChannel("/scan/ring", "pipescan.RingScan", "protobuf",
                                  fakeSchemaData("ring"), "protobuf");
}

}  // namespace

TEST_CASE("the recorder rotates by size into complete files that each define the channels",
          "[record]") {
  TempDir dir("pipescan-record");
  RecorderOptions options = testOptions(dir.path());
  options.rotateBytes = 20'000;
  std::uint64_t written = 0;
  {
    Recorder recorder(options);
    const std::uint16_t ring = registerRing(recorder);
    const std::uint16_t frames = recorder.registerChannel(
        "/camera/frames", "pipescan.FrameSet", "protobuf", fakeSchemaData("f"), "protobuf");
    for (std::uint64_t i = 0; i < 600; ++i) {
      REQUIRE(recorder.write(i % 3 == 0 ? frames : ring, kStartNs + i * kMs, kStartNs + i * kMs,
                             countedPayload(i, 200)));
      ++written;
    }
    const auto state = recorder.state();
    CHECK(state.logging);
    CHECK(state.messagesWritten == 600);
    CHECK(state.filesWritten >= 5);
    CHECK(state.stoppedReason.empty());
    CHECK(state.currentFile.parent_path() == dir.path());
    recorder.close();
    CHECK(recorder.state().filesWritten == state.filesWritten + 1);
    CHECK_FALSE(recorder.write(ring, kStartNs, kStartNs, countedPayload(0, 200)));
  }
  const auto files = mcapFiles(dir.path());
  REQUIRE(files.size() >= 6);
  std::vector<std::int64_t> counters;
  const std::regex name(R"(scan-20261214T031500Z-(\d{4})\.mcap)");
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::smatch match;
    const std::string file = files[i].filename().string();
    REQUIRE(std::regex_match(file, match, name));
    CHECK(std::stoi(match[1]) == static_cast<int>(i + 1));
    // A file stops growing at the chunk that crosses rotateBytes.
    CHECK(std::filesystem::file_size(files[i]) < 20'000 + 4096 + 2000);
    const FileContent content = readFile(files[i]);
    CHECK(content.complete);
    if (i + 1 < files.size()) {
      CHECK(content.topics == std::set<std::string>{"/scan/ring", "/camera/frames"});
    }
    counters.insert(counters.end(), content.counters.begin(), content.counters.end());
  }
  REQUIRE(counters.size() == written);
  for (std::size_t i = 0; i < counters.size(); ++i) {
    REQUIRE(counters[i] == static_cast<std::int64_t>(i));
  }

  // A new Recorder in the same directory continues the counter instead of colliding.
  Recorder next(options);
  const auto state = next.state();
  CHECK(state.logging);
  CHECK(state.currentFile.filename().string() ==
        "scan-20261214T031500Z-" + std::string(4 - std::to_string(files.size() + 1).size(), '0') +
            std::to_string(files.size() + 1) + ".mcap");
}

TEST_CASE("the recorder rotates by log-time age", "[record]") {
  TempDir dir("pipescan-record");
  RecorderOptions options = testOptions(dir.path());
  options.rotateAgeNs = 1000 * kMs;
  {
    Recorder recorder(options);
    const std::uint16_t ring = registerRing(recorder);
    for (std::uint64_t i = 0; i < 35; ++i) {  // one message per 100 ms: 3.5 s
      REQUIRE(recorder.write(ring, kStartNs + i * 100 * kMs, 0, countedPayload(i, 50)));
    }
  }
  const auto files = mcapFiles(dir.path());
  REQUIRE(files.size() == 4);
  for (std::size_t i = 0; i < files.size(); ++i) {
    const FileContent content = readFile(files[i]);
    CHECK(content.complete);
    CHECK(content.counters.size() == (i < 3 ? 10u : 5u));
  }
}

TEST_CASE("the disk guard stops before free space goes below minFreeBytes and resumes",
          "[record]") {
  TempDir dir("pipescan-record");
  // A 2 MB disk that this recorder fills: free = capacity - bytes of its files - others' use.
  constexpr std::uint64_t kCapacity = 2'000'000;
  constexpr std::uint64_t kMinFree = 1'000'000;
  std::uint64_t usedByOthers = 0;
  std::uint64_t lowestFree = kCapacity;
  const auto freeNow = [&]() -> std::uint64_t {
    std::uint64_t used = usedByOthers;
    for (const auto& file : mcapFiles(dir.path())) {
      used += std::filesystem::file_size(file);
    }
    return used >= kCapacity ? 0 : kCapacity - used;
  };
  RecorderOptions options = testOptions(dir.path());
  options.minFreeBytes = kMinFree;
  options.resumeMarginBytes = 100'000;
  options.retryIntervalNs = 500 * kMs;
  int asked = 0;
  options.freeSpace = [&](const std::filesystem::path& directory) -> std::optional<std::uint64_t> {
    CHECK(directory == dir.path());
    ++asked;
    return freeNow();
  };

  Recorder recorder(options);
  const std::uint16_t ring = registerRing(recorder);
  std::uint64_t t = kStartNs;
  std::uint64_t accepted = 0;
  for (int i = 0; i < 10'000 && recorder.write(ring, t, t, countedPayload(i, 300)); ++i, t += kMs) {
    ++accepted;
    lowestFree = std::min(lowestFree, freeNow());
  }
  const auto stopped = recorder.state();
  INFO(stopped.stoppedReason);
  REQUIRE_FALSE(stopped.logging);
  CHECK(stopped.enabled);
  CHECK(accepted > 2500);  // most of the 1 MB above minFreeBytes went to 331-byte records
  CHECK(stopped.currentFile.empty());
  CHECK(freeNow() >= kMinFree);  // after closing the file with its summary, too
  CHECK(lowestFree >= kMinFree);
  REQUIRE(stopped.freeBytes.has_value());
  CHECK_THAT(stopped.stoppedReason,
             Catch::Contains("low disk space") && Catch::Contains(dir.path().string()) &&
                 Catch::Contains(std::to_string(*stopped.freeBytes) + " bytes free") &&
                 Catch::Contains("minFreeBytes 1000000"));
  const auto files = mcapFiles(dir.path());
  REQUIRE(files.size() == 1);
  CHECK(readFile(files[0]).complete);
  CHECK(readFile(files[0]).counters.size() == accepted);

  // Still low: writes are refused, the space is asked at most once per retry interval.
  asked = 0;
  for (int i = 0; i < 100; ++i, t += 10 * kMs) {  // 1 s of messages
    CHECK_FALSE(recorder.write(ring, t, t, countedPayload(i, 300)));
  }
  CHECK(asked <= 3);

  // Space comes back (someone deleted files): logging resumes in a new file.
  usedByOthers = 0;
  std::filesystem::remove(files[0]);
  t += options.retryIntervalNs;
  CHECK(recorder.write(ring, t, t, countedPayload(0, 300)));
  const auto resumed = recorder.state();
  CHECK(resumed.logging);
  CHECK(resumed.stoppedReason.empty());
  CHECK_FALSE(resumed.currentFile.empty());
}

TEST_CASE("an unwritable directory is a state, not an exception", "[record]") {
  TempDir dir("pipescan-record");
  pipescan::testing::writeFileBytes(dir / "not-a-directory", std::vector<std::uint8_t>{1});
  RecorderOptions options = testOptions(dir / "not-a-directory" / "logs");
  Recorder recorder(options);
  const std::uint16_t ring = registerRing(recorder);
  CHECK(ring == 1);
  for (std::uint64_t i = 0; i < 20; ++i) {
    CHECK_FALSE(recorder.write(ring, kStartNs + i * kMs, 0, countedPayload(i, 40)));
  }
  recorder.flush();
  const auto state = recorder.state();
  CHECK(state.enabled);
  CHECK_FALSE(state.logging);
  CHECK(state.messagesWritten == 0);
  CHECK(state.currentFile.empty());
  CHECK_THAT(state.stoppedReason,
             Catch::Contains("not-a-directory") && Catch::Contains("writable"));
}

TEST_CASE("a disabled recorder writes nothing, and bad options are refused at construction",
          "[record]") {
  TempDir dir("pipescan-record");
  RecorderOptions options = testOptions(dir / "never");
  options.enabled = false;
  Recorder recorder(options);
  const std::uint16_t ring = registerRing(recorder);
  CHECK_FALSE(recorder.write(ring, kStartNs, 0, countedPayload(0, 40)));
  CHECK_FALSE(recorder.state().enabled);
  CHECK_FALSE(recorder.state().logging);
  CHECK_FALSE(std::filesystem::exists(dir / "never"));

  RecorderOptions badPrefix = testOptions(dir.path());
  badPrefix.filePrefix = "../scan";
  CHECK_THROWS_WITH(Recorder(badPrefix), Catch::Contains("../scan"));
  RecorderOptions noDirectory = testOptions("");
  CHECK_THROWS_AS(Recorder(noDirectory), InputError);
}

TEST_CASE("writing a message allocates nothing once the buffers have grown", "[record]") {
  TempDir dir("pipescan-record");
  RecorderOptions options = testOptions(dir.path());
  options.chunk.chunkBytes = 64 * 1024;
  Recorder recorder(options);
  const std::uint16_t ring = registerRing(recorder);
  const auto payload = countedPayload(7, 500);
  std::uint64_t t = kStartNs;
  for (int i = 0; i < 2000; ++i, t += kMs) {  // warm-up: ~15 chunks
    REQUIRE(recorder.write(ring, t, t, payload));
  }
  const std::uint64_t before = allocations;
  for (int i = 0; i < 5000; ++i, t += kMs) {  // ~40 chunks
    REQUIRE(recorder.write(ring, t, t, payload));
  }
  const std::uint64_t perChunkAtMost = 3;  // the chunk index entry and its growth
  CHECK(allocations - before <= 45 * perChunkAtMost);
}
