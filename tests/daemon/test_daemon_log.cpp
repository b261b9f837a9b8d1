// End-to-end tests of what the real pipescand logs: levels from the config and the command
// line, per category, and the journal's priority prefix when stderr is the journal's stream.
#include <signal.h>
#include <sys/stat.h>
#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.h"
#include "daemon_test_config.h"
#include "pipescan/tether/subscriber.h"
#include "support/temp_dir.h"

namespace {

using namespace pipescan;
using namespace std::chrono_literals;
using testing::builtProgram;
using testing::ChildProcess;

// The simulated rig, paced, on IPC endpoints private to the test; no recorder (and so no
// backfill), so that a finite run ends as soon as its frames are done.
std::filesystem::path writeConfig(const testing::TempDir& dir, const std::string& extra = "") {
  testing::DaemonTestConfig options;
  options.recorder = false;
  options.backfill = false;
  options.extra = extra;
  return testing::writeDaemonConfig(dir, options);
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

bool hasLineStarting(const std::string& log, const std::string& start) {
  for (const std::string& line : linesOf(log)) {
    if (line.starts_with(start)) return true;
  }
  return false;
}

// Runs pipescand over 20 frames with `arguments` after --config and returns its log; the exit
// status must be 0.
std::string finiteRun(const testing::TempDir& dir, std::vector<std::string> arguments,
                      const std::vector<std::pair<std::string, std::string>>& environment = {}) {
  const auto config = writeConfig(dir);
  arguments.insert(arguments.begin(),
                   {"--config", config.string(), "--set", "source.sim.frames=20"});
  ChildProcess daemon(builtProgram("src/daemon/pipescand"), arguments, environment,
                      dir / "daemon.log");
  const auto exit = daemon.wait(120s);
  INFO(daemon.log());
  CHECK(exit == 0);
  return daemon.log();
}

TEST_CASE("pipescand logs no debug lines by default, and info ones as plain lines") {
  testing::TempDir dir("pipescand-log-default");
  const std::string log = finiteRun(dir, {});
  INFO(log);
  CHECK(hasLineStarting(log, "pipescand: info: daemon: ready"));
  CHECK(hasLineStarting(log, "pipescand: info: tether: tether: publishing on ipc://"));
  CHECK(hasLineStarting(log, "pipescand: notice: daemon: source ended: stopping"));
  CHECK(log.find(": debug: ") == std::string::npos);
}

TEST_CASE("pipescand --set log.level and --log-level turn on every category's debug lines") {
  for (const std::vector<std::string>& arguments :
       {std::vector<std::string>{"--set", "log.level=\"debug\""},
        std::vector<std::string>{"--log-level", "debug"}}) {
    testing::TempDir dir("pipescand-log-debug");
    const std::string log = finiteRun(dir, arguments);
    INFO(arguments[0] << " " << arguments[1] << "\n" << log);
    CHECK(hasLineStarting(log,
                          "pipescand: debug: daemon: log levels: daemon=debug record=debug "
                          "config=debug service=debug tether=debug pipeline=debug "
                          "hardware=debug"));
    CHECK(hasLineStarting(log, "pipescand: debug: service: status: "));
    CHECK(hasLineStarting(log, "pipescand: info: daemon: ready"));
  }
}

TEST_CASE("pipescand --log CATEGORY=LEVEL sets one category, the others keep --log-level") {
  testing::TempDir dir("pipescand-log-category");
  const auto config = writeConfig(dir);
  ChildProcess daemon(
      builtProgram("src/daemon/pipescand"),
      {"--config", config.string(), "--log-level", "warning", "--log", "tether=debug"}, {},
      dir / "daemon.log");
  // A request the wire refuses: the tether's debug line says so. Asked until the daemon's
  // control channel is up.
  std::string reply;
  std::string error;
  bool answered = false;
  for (int attempt = 0; attempt < 60 && !answered && !daemon.wait(0ms); ++attempt) {
    answered = tether::requestControl("ipc://" + (dir / "control").string(), "not a request", reply,
                                      2s, error);
  }
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(10s);
  const std::string log = daemon.log();
  INFO(log);
  REQUIRE(answered);
  CHECK(exit == 0);
  CHECK(hasLineStarting(log, "pipescand: debug: tether: control: refused: request refused: "));
  // Daemon, service and the rest stay at warning: no info, notice or debug of theirs.
  for (const std::string& line : linesOf(log)) {
    INFO(line);
    CHECK((line.starts_with("pipescand: warning: ") || line.starts_with("pipescand: error: ") ||
           line.starts_with("pipescand: debug: tether: ") ||
           line.starts_with("pipescand: info: tether: ") ||
           line.starts_with("pipescand: notice: tether: ")));
  }
  CHECK(log.find("ready") == std::string::npos);
}

TEST_CASE("pipescand writes the syslog priority prefix when stderr is the journal's stream") {
  testing::TempDir dir("pipescand-log-journal");
  // ChildProcess truncates the file, which keeps its inode: JOURNAL_STREAM can name it first.
  std::ofstream(dir / "daemon.log").put('\n');
  struct stat status {};
  REQUIRE(::stat((dir / "daemon.log").c_str(), &status) == 0);
  const std::string stream = std::to_string(status.st_dev) + ":" + std::to_string(status.st_ino);
  const std::string log = finiteRun(dir, {"--log-level", "debug"}, {{"JOURNAL_STREAM", stream}});
  INFO(log);
  CHECK(hasLineStarting(log, "<6>daemon: ready"));
  CHECK(hasLineStarting(log, "<5>daemon: source ended: stopping"));
  CHECK(hasLineStarting(log, "<7>daemon: log levels: "));
  for (const std::string& line : linesOf(log)) {
    INFO(line);
    CHECK(
        (line.size() > 3 && line[0] == '<' && line[1] >= '3' && line[1] <= '7' && line[2] == '>'));
  }

  // The same variable naming another file (stderr redirected after systemd set it): plain.
  testing::TempDir other("pipescand-log-journal-other");
  const std::string plain = finiteRun(other, {}, {{"JOURNAL_STREAM", stream}});
  INFO(plain);
  CHECK(hasLineStarting(plain, "pipescand: info: daemon: ready"));
  CHECK(plain.find("<6>") == std::string::npos);
}

}  // namespace
