// End-to-end tests of `pipescan station` against the real pipescand: how a run ends.
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>

#include "child_process.h"
#include "daemon_test_config.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/tether/publisher.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "report/json_reader.h"
#include "support/temp_dir.h"
#include "wire/pipescan.pb.h"
#include "wire/wire_test_data.h"

namespace {

using namespace std::chrono_literals;
using pipescan::testing::builtProgram;
using pipescan::testing::ChildProcess;

std::string fileText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

// A daemon on the simulated rig, paced like a camera and never ending by itself, publishing
// on IPC endpoints private to the test. `prerender` > 0: that many frame sets rendered at start
// and cycled, so that the pace holds however busy the machine is (the renderer makes 4 to 13
// frame sets a second per core).
std::filesystem::path endlessDaemonConfig(const pipescan::testing::TempDir& dir,
                                          int prerender = 0) {
  pipescan::testing::DaemonTestConfig options;
  options.prerender = prerender;
  options.recorder = false;
  options.backfill = false;
  return pipescan::testing::writeDaemonConfig(dir, options);
}

// Waits until the station has written a snapshot holding at least `rows` profile rows.
bool waitForProfileRows(const std::filesystem::path& out, int rows, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream profiles(out / "profiles.csv");
    int count = -1;  // the header
    std::string line;
    while (std::getline(profiles, line)) ++count;
    if (count >= rows) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

// A daemon on the simulated rig that delivers `frames` frame sets and then ends, recording into
// dir/rec and answering backfill on dir/backfill: `prerender` frame sets rendered at start and
// cycled, delivered as fast as the pipeline goes, or at 30 fps when `paced`.
std::filesystem::path finiteDaemonConfig(const pipescan::testing::TempDir& dir, int frames,
                                         int prerender, bool paced) {
  pipescan::testing::DaemonTestConfig options;
  options.paced = paced;
  options.prerender = prerender;
  options.frames = frames;
  options.extra = "[service]\nstart_scanning = false\n";
  return pipescan::testing::writeDaemonConfig(dir, options);
}

std::filesystem::path onlyRecording(const std::filesystem::path& directory) {
  std::vector<std::filesystem::path> found;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    if (entry.path().extension() == ".mcap") found.push_back(entry.path());
  }
  REQUIRE(found.size() == 1);
  return found.front();
}

// The station's final OUT equals `pipescan process` of the daemon's recording, file by file.
void requireSameOutAsRecording(const pipescan::testing::TempDir& dir,
                               const std::filesystem::path& stationOut) {
  ChildProcess process(
      builtProgram("src/app/pipescan"),
      {"process", onlyRecording(dir / "rec").string(), "--out", (dir / "OUTM").string()}, {},
      dir / "process.log");
  const auto exit = process.wait(120s);
  INFO(process.log());
  REQUIRE(exit == 0);
  for (const char* name : {"profiles.csv", "defects.csv", "map.ply", "marks.csv"}) {
    INFO(name);
    const std::string expected = fileText(dir / "OUTM" / name);
    CHECK(!expected.empty());
    CHECK(fileText(stationOut / name) == expected);
  }
}

// The number after `key` in `text` (e.g. "p99 " -> 12.5), or -1.
double numberAfter(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return -1.0;
  return std::stod(text.substr(at + key.size()));
}

bool hasScratchFiles(const std::filesystem::path& out) {
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    if (entry.path().filename().string().starts_with(".pipescan-")) return true;
  }
  return false;
}

// A station with backfill (`stationOptions` more, `stationEnvironment`) and then a daemon of
// finiteDaemonConfig (`daemonOptions` more, `daemonEnvironment`), run until both exited; returns
// the station's log. Both must exit 0.
using Environment = std::vector<std::pair<std::string, std::string>>;
std::string runStationAndDaemon(const pipescan::testing::TempDir& dir,
                                const std::filesystem::path& config,
                                const std::vector<std::string>& stationOptions,
                                const Environment& stationEnvironment,
                                const std::vector<std::string>& daemonOptions,
                                const Environment& daemonEnvironment) {
  std::vector<std::string> stationArguments = {"station",
                                               "--connect",
                                               "ipc://" + (dir / "tether").string(),
                                               "--backfill",
                                               "ipc://" + (dir / "backfill").string(),
                                               "--out",
                                               (dir / "OUT").string()};
  stationArguments.insert(stationArguments.end(), stationOptions.begin(), stationOptions.end());
  ChildProcess station(builtProgram("src/app/pipescan"), stationArguments, stationEnvironment,
                       dir / "station.log");
  std::vector<std::string> daemonArguments = {"--config", config.string()};
  daemonArguments.insert(daemonArguments.end(), daemonOptions.begin(), daemonOptions.end());
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), daemonArguments, daemonEnvironment,
                      dir / "daemon.log");
  const auto daemonExit = daemon.wait(180s);
  const auto stationExit = station.wait(90s);
  INFO(daemon.log());
  INFO(station.log());
  REQUIRE(daemonExit == 0);
  REQUIRE(stationExit == 0);
  return station.log();
}

// The station's OUT holds every one of the daemon's `rings`, some of them backfilled, and
// equals `pipescan process` of the recording.
void requireCompleteByBackfill(const pipescan::testing::TempDir& dir, const std::string& log,
                               int rings) {
  INFO(log);
  CHECK(log.find("the daemon's source ended; " + std::to_string(rings) + " rings (") !=
        std::string::npos);
  CHECK(log.find("0 lost on the tether") != std::string::npos);
  CHECK(numberAfter(log, "dropped by the daemon, ") >= 10);  // backfilled rings
  CHECK(log.find("rings are missing") == std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "OUT" / ".pipescan-journal.mcap"));
  requireSameOutAsRecording(dir, dir / "OUT");
}

}  // namespace

TEST_CASE("Ctrl-C or SIGTERM at the station mid-run finishes OUT, map included, and exits 0") {
  const int signal = GENERATE(SIGINT, SIGTERM);
  pipescan::testing::TempDir dir("station-signal");
  const auto config = endlessDaemonConfig(dir);
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()}, {},
                      dir / "daemon.log");
  ChildProcess station(builtProgram("src/app/pipescan"),
                       {"station", "--connect", "ipc://" + (dir / "tether").string(), "--out",
                        (dir / "OUT").string(), "--snapshot-s", "0.5"},
                       {}, dir / "station.log");
  INFO(station.log());
  REQUIRE(waitForProfileRows(dir / "OUT", 10, 120s));
  CHECK_FALSE(std::filesystem::exists(dir / "OUT" / "map.ply"));  // only at the end
  station.signal(signal);
  const auto exit = station.wait(30s);
  INFO(station.log());
  REQUIRE(exit == 0);
  const std::string log = station.log();
  CHECK(log.find("failed") == std::string::npos);
  CHECK(log.find(signal == SIGINT ? "interrupted (Ctrl-C)" : "stopped by SIGTERM") !=
        std::string::npos);
  CHECK(std::filesystem::file_size(dir / "OUT" / "map.ply") > 1000);
  CHECK(fileText(dir / "OUT" / "summary.json").find("\"complete\": true") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "OUT" / "report.html"));
  CHECK_FALSE(hasScratchFiles(dir / "OUT"));
  daemon.signal(SIGTERM);
  const auto daemonExit = daemon.wait(10s);
  INFO(daemon.log());
  CHECK(daemonExit == 0);
}

TEST_CASE(
    "After a 5 s tether outage the station backfills every ring and OUT equals the recording") {
  pipescan::testing::TempDir dir("station-outage");
  // The daemon measures at once (the rings before the station's subscription is live are
  // backfilled too), and nothing reaches the tether from 1 s to 6 s after it starts; its 240
  // frame sets at 30 fps last 8 s.
  const std::string log = runStationAndDaemon(
      dir, finiteDaemonConfig(dir, 240, 6, true), {"--snapshot-s", "1"}, {},
      {"--set", "service.start_scanning=true"}, {{"PIPESCAN_FAULT_TETHER_OUTAGE", "1@5"}});
  requireCompleteByBackfill(dir, log, 240);
}

TEST_CASE("A station too slow for the stream falls behind, says so, and still completes OUT") {
  pipescan::testing::TempDir dir("station-slow");
  // The station takes 150 ms a message; the tether holds 4 for it, the daemon queues 4 more:
  // the daemon refuses the rest, and backfill brings them.
  const std::string log = runStationAndDaemon(
      dir, finiteDaemonConfig(dir, 60, 6, false),
      {"--start", "ipc://" + (dir / "control").string(), "--receive-queue", "4"},
      {{"PIPESCAN_FAULT_STATION_SLOW_MS", "150"}}, {"--set", "tether.send_hwm=4"}, {});
  CHECK(log.find("behind by") != std::string::npos);
  requireCompleteByBackfill(dir, log, 60);
}

TEST_CASE(
    "The live view is fresh while the station keeps up and says how far behind it is when not") {
  pipescan::testing::TempDir dir("station-age");
  const auto config = endlessDaemonConfig(dir, 6);
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()}, {},
                      dir / "daemon.log");
  SECTION("keeping up: rings are on the station within 100 ms") {
    ChildProcess station(builtProgram("src/app/pipescan"),
                         {"station", "--connect", "ipc://" + (dir / "tether").string(), "--out",
                          (dir / "OUT").string(), "--duration-s", "6"},
                         {}, dir / "station.log");
    REQUIRE(station.wait(60s) == 0);
    const std::string log = station.log();
    INFO(log);
    const double p99 = numberAfter(log, "p99 ");
    CHECK(p99 >= 0.0);
    CHECK(p99 < 100.0);
    CHECK(log.find("behind by") == std::string::npos);
  }
  SECTION("one message a second: the station says it is behind, by about as much as it is") {
    // Long enough that, on a busy machine whose daemon starts late, a few messages queue up:
    // the n-th message handled is about n - 1 s old.
    ChildProcess station(builtProgram("src/app/pipescan"),
                         {"station", "--connect", "ipc://" + (dir / "tether").string(), "--out",
                          (dir / "OUT").string(), "--duration-s", "14"},
                         {{"PIPESCAN_FAULT_STATION_SLOW_MS", "1000"}}, dir / "station.log");
    REQUIRE(station.wait(60s) == 0);
    const std::string log = station.log();
    INFO(log);
    CHECK(log.find("behind by") != std::string::npos);
    CHECK(numberAfter(log, "ms, max ") > 1000.0);  // ms: the backlog shows in the ages
  }
  daemon.signal(SIGTERM);
  CHECK(daemon.wait(10s) == 0);
}

TEST_CASE("After kill -9 of the station, --resume completes OUT from what it had received") {
  pipescan::testing::TempDir dir("station-resume");
  const auto config = endlessDaemonConfig(dir);
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()}, {},
                      dir / "daemon.log");
  {
    ChildProcess station(builtProgram("src/app/pipescan"),
                         {"station", "--connect", "ipc://" + (dir / "tether").string(), "--out",
                          (dir / "OUT").string(), "--snapshot-s", "0.5"},
                         {}, dir / "station.log");
    REQUIRE(waitForProfileRows(dir / "OUT", 15, 120s));
    station.signal(SIGKILL);
    REQUIRE(station.wait(5s) == 128 + SIGKILL);
  }
  daemon.signal(SIGTERM);
  CHECK(daemon.wait(10s) == 0);
  REQUIRE(std::filesystem::exists(dir / "OUT" / ".pipescan-journal.mcap"));
  CHECK_FALSE(std::filesystem::exists(dir / "OUT" / "map.ply"));

  // A new run into the same OUT is refused with what to do.
  ChildProcess occupied(builtProgram("src/app/pipescan"),
                        {"station", "--connect", "ipc://" + (dir / "tether").string(), "--out",
                         (dir / "OUT").string()},
                        {}, dir / "occupied.log");
  CHECK(occupied.wait(30s) != 0);
  CHECK(occupied.log().find("pipescan station --resume") != std::string::npos);

  ChildProcess resume(builtProgram("src/app/pipescan"),
                      {"station", "--resume", (dir / "OUT").string()}, {}, dir / "resume.log");
  const auto exit = resume.wait(120s);
  INFO(resume.log());
  REQUIRE(exit == 0);
  CHECK(resume.log().find("resumed from the journal") != std::string::npos);
  CHECK(std::filesystem::file_size(dir / "OUT" / "map.ply") > 1000);
  CHECK(fileText(dir / "OUT" / "summary.json").find("\"complete\": true") != std::string::npos);
  CHECK_FALSE(hasScratchFiles(dir / "OUT"));
  // Every ring of the snapshot is in the completed OUT (and those received after it).
  std::ifstream profiles(dir / "OUT" / "profiles.csv");
  int rows = -1;
  std::string line;
  while (std::getline(profiles, line)) ++rows;
  CHECK(rows >= 15);
}

TEST_CASE("A station sent values no daemon sends skips them, counted, and OUT stays honest") {
  pipescan::testing::TempDir dir("station-honest");
  const std::string endpoint = "ipc://" + (dir / "tether").string();
  // The test plays the daemon.
  pipescan::tether::Publisher publisher(endpoint, 1000);
  ChildProcess station(builtProgram("src/app/pipescan"),
                       {"station", "--connect", endpoint, "--out", (dir / "OUT").string()}, {},
                       dir / "station.log");
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (publisher.pollSubscriptions() == 0) {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(200ms);  // the subscription reaches the socket's filter
  constexpr std::uint64_t kSession = 42;
  pipescan::wire::DaemonStatus status;
  status.sessionId = kSession;
  status.state = "scanning";
  status.health = "ok";
  status.timeNs = 1'000'000;
  REQUIRE(publisher.publish(pipescan::wire::kStatusTopic, pipescan::wire::encodeStatus(status)));
  pipescan::wire::RingEncoder encoder;
  std::string lastGood;
  for (std::uint64_t sequence = 0; sequence < 8; ++sequence) {
    pipescan::wire::RingMeta meta;
    meta.sessionId = kSession;
    meta.sequence = sequence;
    meta.publishTimeNs = static_cast<std::int64_t>(2'000'000 + sequence * 33'000'000);
    auto ring =
        pipescan::wire::test::syntheticRing({.rayCount = 1000,
                                             .invalidShare = 0.1,
                                             .colour = true,
                                             .seed = static_cast<std::uint32_t>(sequence + 1)});
    ring.distanceMm = 3.0 * static_cast<double>(sequence);
    lastGood = encoder.encode(ring, meta);
    REQUIRE(publisher.publish(pipescan::wire::kRingTopic, lastGood));
  }
  // A ring whose diameter is not a number, one whose sequence no daemon reaches, a mark with a
  // 100 000-character label.
  pipescan::wire::RingScan nanDiameter;
  REQUIRE(nanDiameter.ParseFromString(lastGood));
  nanDiameter.set_sequence(8);
  nanDiameter.set_valid(true);
  nanDiameter.set_diameter_mm(std::numeric_limits<double>::quiet_NaN());
  REQUIRE(publisher.publish(pipescan::wire::kRingTopic, nanDiameter.SerializeAsString()));
  pipescan::wire::RingScan farSequence;
  REQUIRE(farSequence.ParseFromString(lastGood));
  farSequence.set_sequence(7'658'109'145'786ull);
  REQUIRE(publisher.publish(pipescan::wire::kRingTopic, farSequence.SerializeAsString()));
  pipescan::wire::Mark mark;
  mark.mutable_version()->set_major(pipescan::wire::kVersionMajor);
  mark.set_session_id(kSession);
  mark.set_label(std::string(100'000, 'x'));
  REQUIRE(publisher.publish(pipescan::wire::kMarkTopic, mark.SerializeAsString()));
  status.state = "ended";
  status.ringsPublished = 8;
  status.lastRingSequence = 7;
  status.timeNs = 400'000'000;
  REQUIRE(publisher.publish(pipescan::wire::kStatusTopic, pipescan::wire::encodeStatus(status)));

  const auto exit = station.wait(60s);
  const std::string log = station.log();
  INFO(log);
  REQUIRE(exit == 0);
  CHECK(log.find("the daemon's source ended; 8 rings (") != std::string::npos);
  CHECK(log.find("0 lost on the tether") != std::string::npos);
  CHECK(log.find("3 messages could not be decoded and were skipped") != std::string::npos);
  CHECK(log.find("nan") == std::string::npos);
  const std::string summary = fileText(dir / "OUT" / "summary.json");
  const auto parsed = pipescan::testing::JsonReader::parse(summary);  // throws if not JSON
  CHECK(parsed.isObject());
  CHECK(summary.find("nan") == std::string::npos);
  CHECK(fileText(dir / "OUT" / "marks.csv").find("xxxx") == std::string::npos);
}
