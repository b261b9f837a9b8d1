// End-to-end tests of `pipescan station` against the real pipescand: how a run ends.
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "child_process.h"
#include "support/temp_dir.h"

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
// on IPC endpoints private to the test.
std::filesystem::path endlessDaemonConfig(const pipescan::testing::TempDir& dir) {
  const auto path = dir / "pipescand.toml";
  std::ofstream file(path);
  file << "[source]\nkind = \"sim\"\n[source.sim]\nscenario = \"defects_300\"\npaced = true\n"
          "fps = 30\n[scan]\nrays = 1000\n"
       << "[tether]\nendpoint = \"ipc://" << (dir / "tether").string() << "\"\n"
       << "control_endpoint = \"ipc://" << (dir / "control").string() << "\"\n"
       << "[recorder]\nenabled = false\n";
  return path;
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

bool hasScratchFiles(const std::filesystem::path& out) {
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    if (entry.path().filename().string().starts_with(".pipescan-")) return true;
  }
  return false;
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
