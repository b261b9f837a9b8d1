// End-to-end tests of the real pipescand (and pipescan station / process) as separate processes.
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <opencv2/core.hpp>
#include "child_process.h"
#include "daemon_test_config.h"

#include "pipescan/record/mcap_reader.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/sim/write_run.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/control.h"
#include "pipescan/wire/raw_frame_set.h"
#include "support/notify_socket.h"
#include "support/temp_dir.h"

namespace {

using namespace pipescan;
using namespace std::chrono_literals;
using testing::builtProgram;
using testing::ChildProcess;

// A daemon config in `dir`: the simulated rig (or a replay of `run`), tether on IPC endpoints
// private to the test, recorder in dir/rec; `extra` goes right after [recorder].
std::filesystem::path writeConfig(const testing::TempDir& dir, const std::string& extra,
                                  const std::filesystem::path& run = {}) {
  testing::DaemonTestConfig options;
  options.replayRun = run;
  options.extra = extra;
  return testing::writeDaemonConfig(dir, options);
}

std::filesystem::path onlyRecording(const std::filesystem::path& directory) {
  std::filesystem::path found;
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    if (entry.path().extension() == ".mcap") {
      found = entry.path();
      ++count;
    }
  }
  REQUIRE(count == 1);
  return found;
}

std::string fileText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::size_t indexOf(const std::vector<testing::NotifyMessage>& messages, std::string_view key,
                    std::string_view value) {
  for (std::size_t i = 0; i < messages.size(); ++i) {
    if (messages[i].has(key, value)) return i;
  }
  return messages.size();
}

// Waits until the daemon of `dir` has published `rings` rings (asking its control channel).
bool waitForRings(const testing::TempDir& dir, std::uint64_t rings, std::chrono::seconds timeout) {
  wire::ControlRequest status;
  status.command = wire::Command::Status;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::string reply;
    std::string error;
    if (tether::requestControl("ipc://" + (dir / "control").string(),
                               wire::encodeControlRequest(status), reply, 1s, error)) {
      const auto decoded = wire::decodeControlReply(reply);
      if (decoded.status && decoded.status->ringsPublished >= rings) return true;
    }
    std::this_thread::sleep_for(200ms);
  }
  return false;
}

wire::ControlReply control(const testing::TempDir& dir, const wire::ControlRequest& request) {
  std::string reply;
  std::string error;
  REQUIRE(tether::requestControl("ipc://" + (dir / "control").string(),
                                 wire::encodeControlRequest(request), reply, 5s, error));
  return wire::decodeControlReply(reply);
}

}  // namespace

TEST_CASE("pipescand notifies READY, STATUS and WATCHDOG, then STOPPING and exits on SIGTERM") {
  testing::TempDir dir("pipescand-notify");
  testing::NotifySocket notify;
  const auto config = writeConfig(dir, "raw_every_nth = 5\n");  // inside [recorder]
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()},
                      {{"NOTIFY_SOCKET", notify.path()}, {"WATCHDOG_USEC", "1000000"}},
                      dir / "daemon.log");
  INFO(daemon.log());
  REQUIRE(notify.waitForField("READY", "1", 30s));
  REQUIRE(notify.waitForField("WATCHDOG", "1", 5s));
  REQUIRE(notify.waitFor(
      [](const auto& messages) {
        for (const auto& m : messages) {
          if (m.value("STATUS").value_or("").starts_with("scanning")) return true;
        }
        return false;
      },
      5s));
  REQUIRE(waitForRings(dir, 12, 120s));  // enough for a few raw frame sets
  const auto signalled = std::chrono::steady_clock::now();
  daemon.signal(SIGTERM);
  REQUIRE(notify.waitForField("STOPPING", "1", 2s));
  const auto exit = daemon.wait(3s);
  const double stopSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  INFO(daemon.log());
  REQUIRE(exit == 0);
  CHECK(stopSeconds < 2.0);
  const auto messages = notify.messages();
  const auto ready = indexOf(messages, "READY", "1");
  const auto watchdog = indexOf(messages, "WATCHDOG", "1");
  const auto stopping = indexOf(messages, "STOPPING", "1");
  CHECK(ready < watchdog);
  CHECK(watchdog < stopping);
  for (const auto& m : messages) CHECK(m.senderPid == daemon.pid());  // NotifyAccess=main

  // The recorder was closed cleanly: a complete file with every ring the daemon published, and
  // every 5th raw frame set, as the simulator rendered it.
  record::McapReader reader(onlyRecording(dir / "rec"));
  record::McapMessage message;
  int rings = 0;
  std::vector<FrameSet> raw;
  while (reader.next(message)) {
    rings += message.topic == "ring" ? 1 : 0;
    if (message.topic == "frames") {
      FrameSet frame;
      std::uint64_t session = 0;
      wire::decodeRawFrameSet(
          std::string_view(reinterpret_cast<const char*>(message.payload.data()),
                           message.payload.size()),
          frame, session);
      raw.push_back(frame);
    }
  }
  CHECK(reader.report().complete);
  CHECK(rings > 0);
  REQUIRE(raw.size() >= 2);
  CHECK(static_cast<int>(raw.size()) == (rings + 4) / 5);
  sim::Simulator simulator(sim::makeScenario("defects_300"));
  FrameSet expected;
  simulator.render(raw[1].index, expected);
  CHECK(raw[1].index == 5);
  CHECK(raw[1].encoderCounts == expected.encoderCounts);
  CHECK(cv::norm(raw[1].left, expected.left, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(raw[1].rgb, expected.rgb, cv::NORM_INF) == 0.0);
}

TEST_CASE("A stalled stage withholds the watchdog and SIGTERM still stops the daemon in time") {
  testing::TempDir dir("pipescand-stall");
  testing::NotifySocket notify;
  const auto config = writeConfig(dir, "[service]\nstall_timeout_s = 1.0\n");
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()},
                      {{"NOTIFY_SOCKET", notify.path()},
                       {"WATCHDOG_USEC", "400000"},
                       {"PIPESCAN_FAULT_STALL", "fusion@1.5"}},
                      dir / "daemon.log");
  REQUIRE(notify.waitForField("READY", "1", 30s));
  // The stall begins 1.5 s after start and is seen 1 s later.
  const bool stalled = notify.waitFor(
      [](const auto& messages) {
        for (const auto& m : messages) {
          const std::string status = m.value("STATUS").value_or("");
          if (status.starts_with("STALLED") && status.find("fusion") != std::string::npos) {
            return true;
          }
        }
        return false;
      },
      10s);
  INFO(daemon.log());
  REQUIRE(stalled);
  const auto stalledAt = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(1500ms);
  int petsAfterStall = 0;
  for (const auto& m : notify.messages()) {
    if (m.has("WATCHDOG", "1") && m.receivedAt > stalledAt) ++petsAfterStall;
  }
  CHECK(petsAfterStall == 0);  // systemd would now restart the service
  const auto signalled = std::chrono::steady_clock::now();
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(3s);
  CHECK(std::chrono::steady_clock::now() - signalled < 2s);
  CHECK(exit == 0);
  CHECK(daemon.log().find("watchdog withheld: stage 'fusion'") != std::string::npos);
}

TEST_CASE("Daemon to station on loopback writes the same OUT as pipescan process") {
  testing::TempDir dir("pipescand-station");
  sim::ScenarioParams params = sim::makeScenario("defects_300");
  params.frameCount = 16;
  sim::writeRun(params, dir / "RUN");

  ChildProcess process(
      builtProgram("src/app/pipescan"),
      {"process", (dir / "RUN").string(), "--out", (dir / "OUTP").string(), "--rays", "1000"}, {},
      dir / "process.log");
  REQUIRE(process.wait(120s) == 0);

  const auto config = writeConfig(dir, "[service]\nstart_scanning = false\n", dir / "RUN");
  ChildProcess station(builtProgram("src/app/pipescan"),
                       {"station", "--connect", "ipc://" + (dir / "tether").string(), "--start",
                        "ipc://" + (dir / "control").string(), "--out", (dir / "OUTS").string()},
                       {}, dir / "station.log");
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()}, {},
                      dir / "daemon.log");
  const auto daemonExit = daemon.wait(120s);
  const auto stationExit = station.wait(30s);
  INFO(daemon.log());
  INFO(station.log());
  REQUIRE(daemonExit == 0);
  REQUIRE(stationExit == 0);
  for (const char* name : {"profiles.csv", "defects.csv", "map.ply"}) {
    INFO(name);
    const std::string measured = fileText(dir / "OUTP" / name);
    CHECK(!measured.empty());
    CHECK(fileText(dir / "OUTS" / name) == measured);
  }
  CHECK(station.log().find("the daemon's source ended; 16 rings (16 valid)") != std::string::npos);

  // The recording gives the same again.
  ChildProcess readBack(
      builtProgram("src/app/pipescan"),
      {"process", onlyRecording(dir / "rec").string(), "--out", (dir / "OUTM").string()}, {},
      dir / "readback.log");
  REQUIRE(readBack.wait(60s) == 0);
  CHECK(fileText(dir / "OUTM" / "profiles.csv") == fileText(dir / "OUTP" / "profiles.csv"));
}

TEST_CASE("After kill -9 the recording is read back up to its last chunk, marks included") {
  testing::TempDir dir("pipescand-kill");
  const auto config = writeConfig(dir, "");
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), {"--config", config.string()}, {},
                      dir / "daemon.log");
  // Wait until it measures (the status reports rings), then mark a position and validate
  // commands on the way.
  REQUIRE(waitForRings(dir, 5, 120s));
  wire::ControlRequest mark;
  mark.command = wire::Command::Mark;
  mark.label = "manhole, 3";
  const auto marked = control(dir, mark);
  CHECK(marked.ok);
  mark.label = "";
  const auto refused = control(dir, mark);
  CHECK_FALSE(refused.ok);
  CHECK(refused.message.find("label") != std::string::npos);
  wire::ControlRequest labelled;
  labelled.command = wire::Command::Stop;
  labelled.label = "x";
  CHECK_FALSE(control(dir, labelled).ok);
  std::this_thread::sleep_for(1500ms);  // the mark and some chunks reach the file
  daemon.signal(SIGKILL);
  REQUIRE(daemon.wait(5s) == 128 + SIGKILL);

  const auto recording = onlyRecording(dir / "rec");
  record::McapReader reader(recording);
  record::McapMessage message;
  while (reader.next(message)) {
  }
  CHECK_FALSE(reader.report().complete);
  CHECK(reader.report().messagesRecovered > 0);

  ChildProcess readBack(builtProgram("src/app/pipescan"),
                        {"process", recording.string(), "--out", (dir / "OUT").string()}, {},
                        dir / "readback.log");
  REQUIRE(readBack.wait(60s) == 0);
  INFO(readBack.log());
  CHECK(readBack.log().find("cut short") != std::string::npos);
  CHECK(fileText(dir / "OUT" / "marks.csv").find("\"manhole, 3\"") != std::string::npos);
  CHECK(std::filesystem::file_size(dir / "OUT" / "profiles.csv") > 100);
}

TEST_CASE("pipescand --check-config names the key, the valid range and the value") {
  testing::TempDir dir("pipescand-config");
  const auto good = writeConfig(dir, "");
  ChildProcess valid(builtProgram("src/daemon/pipescand"), {"--check-config", good.string()}, {},
                     dir / "good.log");
  CHECK(valid.wait(10s) == 0);
  const auto bad = writeConfig(dir, "[pipeline]\nqueue_depth = 0\n");
  ChildProcess invalid(builtProgram("src/daemon/pipescand"), {"--check-config", bad.string()}, {},
                       dir / "bad.log");
  CHECK(invalid.wait(10s) == 2);
  CHECK(invalid.log().find("pipeline.queue_depth must be 1..128, got 0") != std::string::npos);
}

TEST_CASE("The station survives a daemon restart and continues the map after it") {
  testing::TempDir dir("pipescand-restart");
  const auto config = writeConfig(dir, "");
  // No recording needed here.
  const std::vector<std::string> daemonArguments = {"--config", config.string(), "--set",
                                                    "recorder.enabled=false"};
  ChildProcess station(builtProgram("src/app/pipescan"),
                       {"station", "--connect", "ipc://" + (dir / "tether").string(), "--out",
                        (dir / "OUTS").string(), "--snapshot-s", "1"},
                       {}, dir / "station.log");
  {
    testing::NotifySocket notify;
    ChildProcess first(builtProgram("src/daemon/pipescand"), daemonArguments,
                       {{"NOTIFY_SOCKET", notify.path()}}, dir / "first.log");
    REQUIRE(notify.waitForField("READY", "1", 30s));
    REQUIRE(waitForRings(dir, 5, 120s));
    first.signal(SIGTERM);
    REQUIRE(first.wait(5s) == 0);
  }
  // The second daemon waits for START, sent once the station has seen its first status, so
  // that none of its 20 rings is lost to the subscription's set-up.
  std::vector<std::string> secondArguments = daemonArguments;
  secondArguments.insert(secondArguments.end(), {"--set", "source.sim.frames=20", "--set",
                                                 "service.start_scanning=false"});
  ChildProcess second(builtProgram("src/daemon/pipescand"), secondArguments, {},
                      dir / "second.log");
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (station.log().find("the daemon restarted") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
  }
  wire::ControlRequest start;
  start.command = wire::Command::Start;
  CHECK(control(dir, start).ok);
  REQUIRE(second.wait(120s) == 0);
  const auto stationExit = station.wait(30s);
  INFO(station.log());
  REQUIRE(stationExit == 0);
  CHECK(station.log().find("the daemon restarted") != std::string::npos);
  CHECK(station.log().find("from 2 session(s)") != std::string::npos);

  // One map: distances go on increasing across the restart.
  std::ifstream profiles(dir / "OUTS" / "profiles.csv");
  std::string line;
  std::getline(profiles, line);  // header
  REQUIRE(line.find("distance_mm") != std::string::npos);
  std::size_t column = 0;
  for (std::size_t at = 0; at < line.find("distance_mm"); ++at) column += line[at] == ',';
  double last = -1.0;
  int rows = 0;
  while (std::getline(profiles, line)) {
    std::stringstream fields(line);
    std::string field;
    for (std::size_t c = 0; c <= column; ++c) std::getline(fields, field, ',');
    const double distance = std::stod(field);
    CHECK(distance >= last);
    last = distance;
    ++rows;
  }
  // All 20 of the second session (it waited for START) and some of the first: the first
  // session's earliest rings may go out before the station's subscription is live (they are
  // counted as lost, not missing from the count).
  CHECK(rows >= 21);
  CHECK(station.log().find(std::to_string(rows) + " rings") != std::string::npos);
}

TEST_CASE("A control reply carries the daemon's state after the command, not before it") {
  testing::TempDir dir("pipescand-reply-state");
  const auto config = writeConfig(dir, "[service]\nstart_scanning = false\n");
  ChildProcess daemon(builtProgram("src/daemon/pipescand"),
                      {"--config", config.string(), "--set", "recorder.enabled=false"}, {},
                      dir / "daemon.log");
  INFO(daemon.log());
  wire::ControlRequest status;
  status.command = wire::Command::Status;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  std::string reply;
  std::string error;
  while (!tether::requestControl("ipc://" + (dir / "control").string(),
                                 wire::encodeControlRequest(status), reply, 1s, error)) {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
  }
  wire::ControlRequest start;
  start.command = wire::Command::Start;
  const auto started = control(dir, start);
  REQUIRE(started.status);
  CHECK(started.status->state == "scanning");
  wire::ControlRequest stop;
  stop.command = wire::Command::Stop;
  const auto stopped = control(dir, stop);
  REQUIRE(stopped.status);
  CHECK(stopped.status->state == "paused");
  wire::ControlRequest mark;
  mark.command = wire::Command::Mark;
  mark.label = "joint 4";
  const auto marked = control(dir, mark);
  REQUIRE(marked.status);
  CHECK(marked.status->marks == 1);
  daemon.signal(SIGTERM);
  CHECK(daemon.wait(10s) == 0);
}
