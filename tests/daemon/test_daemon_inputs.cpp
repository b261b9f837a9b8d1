// End-to-end tests of the real pipescand against bad inputs and a hostile environment: a
// directory or an impossible endpoint as config, a file-size limit, a full disk.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/statvfs.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "child_process.h"
#include "daemon_test_config.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/control.h"
#include "support/temp_dir.h"

namespace {

using namespace pipescan;
using namespace std::chrono_literals;
using testing::builtProgram;
using testing::ChildProcess;

// A daemon config in `dir`: the simulated rig paced at 30 fps, tether on IPC endpoints private
// to the test, recorder in dir/rec; `extra` goes right after [recorder].
std::filesystem::path writeConfig(const testing::TempDir& dir, const std::string& extra = "") {
  testing::DaemonTestConfig options;
  options.extra = extra;
  return testing::writeDaemonConfig(dir, options);
}

// The rings the daemon of `dir` has published, asked on its control channel; nullopt when it
// does not answer within a second.
std::optional<std::uint64_t> ringsPublished(const testing::TempDir& dir) {
  wire::ControlRequest status;
  status.command = wire::Command::Status;
  std::string reply;
  std::string error;
  if (!tether::requestControl("ipc://" + (dir / "control").string(),
                              wire::encodeControlRequest(status), reply, 1s, error)) {
    return std::nullopt;
  }
  const auto decoded = wire::decodeControlReply(reply);
  if (!decoded.status) return std::nullopt;
  return decoded.status->ringsPublished;
}

// Waits until `daemon`, of `dir`, has published at least `rings` rings; false at once when it
// has exited.
bool waitForRings(const testing::TempDir& dir, ChildProcess& daemon, std::uint64_t rings,
                  std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline && !daemon.wait(0ms)) {
    if (ringsPublished(dir).value_or(0) >= rings) return true;
    std::this_thread::sleep_for(200ms);
  }
  return false;
}

// The first line of the daemon's log holding `text` ("" when none does).
std::string logLine(const ChildProcess& daemon, const std::string& text) {
  std::istringstream log(daemon.log());
  for (std::string line; std::getline(log, line);) {
    if (line.find(text) != std::string::npos) return line;
  }
  return "";
}

// Waits until the daemon's log holds `text`; false at once when it has exited without.
bool waitForLog(ChildProcess& daemon, const std::string& text, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (daemon.log().find(text) == std::string::npos) {
    if (std::chrono::steady_clock::now() >= deadline || daemon.wait(0ms)) {
      return daemon.log().find(text) != std::string::npos;
    }
    std::this_thread::sleep_for(100ms);
  }
  return true;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t count = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++count;
  return count;
}

std::size_t recordings(const std::filesystem::path& directory) {
  std::size_t count = 0;
  if (!std::filesystem::exists(directory)) return 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    count += entry.path().extension() == ".mcap" ? 1 : 0;
  }
  return count;
}

}  // namespace

TEST_CASE("pipescand --check-config refuses a directory, naming it") {
  testing::TempDir dir("pipescand-config-dir");
  ChildProcess check(builtProgram("src/daemon/pipescand"), {"--check-config", dir.path().string()},
                     {}, dir / "check.log");
  const auto exit = check.wait(10s);
  INFO(check.log());
  CHECK(exit == 2);
  CHECK(check.log().find(dir.path().string() + ": is a directory, expected a TOML file") !=
        std::string::npos);
}

TEST_CASE("pipescand --check-config refuses a TCP port ZeroMQ would wrap, naming key and value") {
  testing::TempDir dir("pipescand-config-port");
  const auto config = writeConfig(dir);
  ChildProcess check(
      builtProgram("src/daemon/pipescand"),
      {"--check-config", config.string(), "--set", "tether.endpoint=\"tcp://*:99999\""}, {},
      dir / "check.log");
  const auto exit = check.wait(10s);
  INFO(check.log());
  CHECK(exit == 2);
  CHECK(check.log().find("tether.endpoint must have a TCP port 1..65535 (or * for one the system "
                         "picks), got \"99999\" in \"tcp://*:99999\"") != std::string::npos);
}

TEST_CASE("Under a file-size limit the recorder stops with the reason and measuring goes on") {
  testing::TempDir dir("pipescand-fsize");
  const auto config = writeConfig(dir);
  // 256 blocks: 128 KiB (dash counts 512-byte blocks) or 256 KiB (bash, 1024), a few seconds
  // of rings; the daemon's own log stays far below it.
  ChildProcess daemon("/bin/sh",
                      {"-c", "ulimit -f 256 && exec \"$0\" \"$@\"",
                       builtProgram("src/daemon/pipescand").string(), "--config", config.string()},
                      {}, dir / "daemon.log");
  // Without SIGXFSZ ignored the daemon dies at the write that crosses the limit (exit 153).
  const bool measuring = waitForRings(dir, daemon, 3, 120s);
  const bool stoppedLogged = waitForLog(daemon, "recorder: stopped: ", 60s);
  {
    INFO(daemon.log());
    INFO("exit status " << daemon.wait(0ms).value_or(-1) << " (-1: running)");
    REQUIRE(measuring);
    REQUIRE(stoppedLogged);
  }
  const std::string stopped = logLine(daemon, "recorder: stopped: ");
  INFO(stopped);
  CHECK(stopped.find("cannot write " + (dir / "rec").string()) != std::string::npos);
  CHECK(stopped.find("File too large") != std::string::npos);  // EFBIG

  // Publishing goes on after the stop, and the recorder tries again in a new file.
  const auto ringsAtStop = ringsPublished(dir);
  REQUIRE(ringsAtStop);
  CHECK(waitForRings(dir, daemon, *ringsAtStop + 5, 60s));
  CHECK(waitForLog(daemon, "recorder: logging again into " + (dir / "rec").string(), 30s));
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(5s);
  INFO(daemon.log());
  CHECK(exit == 0);
}

TEST_CASE("Low disk space stops the recorder at start, logged once, and measuring goes on") {
  testing::TempDir dir("pipescand-low-disk");
  // recorder.min_free_mb at its maximum, 1e6 MB: more than this disk has free.
  struct statvfs disk {};
  REQUIRE(::statvfs(dir.path().c_str(), &disk) == 0);
  const double freeMb =
      static_cast<double>(disk.f_bavail) * static_cast<double>(disk.f_frsize) / (1024.0 * 1024.0);
  INFO("free MB: " << freeMb);
  REQUIRE(freeMb < 1e6);
  const auto config = writeConfig(dir);
  ChildProcess daemon(builtProgram("src/daemon/pipescand"),
                      {"--config", config.string(), "--set", "recorder.min_free_mb=1e6"}, {},
                      dir / "daemon.log");
  const bool measuring = waitForRings(dir, daemon, 10, 120s);
  // The recorder retried (once a second of log time) while the rings came: still one line.
  std::this_thread::sleep_for(2s);
  const std::string log = daemon.log();
  INFO(log);
  REQUIRE(measuring);
  const std::string stopped = logLine(daemon, "recorder: stopped: ");
  CHECK(stopped.find("low disk space on " + (dir / "rec").string()) != std::string::npos);
  CHECK(occurrences(log, "recorder: stopped: ") == 1);
  CHECK(log.find("recorder: logging again") == std::string::npos);
  CHECK(recordings(dir / "rec") == 0);
  daemon.signal(SIGTERM);
  CHECK(daemon.wait(5s) == 0);
}

TEST_CASE("pipescand logs each file the recorder rotates into") {
  testing::TempDir dir("pipescand-rotate");
  const auto config = writeConfig(dir);
  // rotate_minutes at its minimum: a new file after 6 s of log time.
  ChildProcess daemon(builtProgram("src/daemon/pipescand"),
                      {"--config", config.string(), "--set", "recorder.rotate_minutes=0.1"}, {},
                      dir / "daemon.log");
  const bool measuring = waitForRings(dir, daemon, 1, 120s);
  const bool rotatedLogged = waitForLog(daemon, "recorder: rotated into ", 30s);
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(5s);
  const std::string log = daemon.log();
  INFO(log);
  REQUIRE(measuring);
  REQUIRE(rotatedLogged);
  CHECK(exit == 0);
  const std::string rotated = logLine(daemon, "recorder: rotated into ");
  CHECK(rotated.find((dir / "rec").string()) != std::string::npos);
  CHECK(rotated.find("-0002.mcap") != std::string::npos);  // the second file of the directory
  // Each rotation once (one more may fall between the last poll and the stop).
  const std::size_t files = recordings(dir / "rec");
  CHECK(occurrences(log, "recorder: rotated into ") + 1 <= files);
  CHECK(occurrences(log, "recorder: rotated into ") + 2 >= files);
  CHECK(log.find("recorder: stopped") == std::string::npos);
}
