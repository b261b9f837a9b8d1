#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "pipescan/config/daemon_config.h"

namespace pipescan::config {
namespace {

const std::filesystem::path kConfigDir = std::filesystem::path(PIPESCAN_SOURCE_DIR) / "config";

TEST_CASE("the robot's config loads: v4l2, pinned threads, fifo capture", "[config]") {
  const DaemonConfig config = loadDaemonConfig(kConfigDir / "pipescand.toml");
  CHECK(config.source == SourceKind::V4l2);
  CHECK(config.cameras.layout == CamerasConfig::Layout::Separate);
  CHECK_FALSE(config.cameras.left.device.empty());
  CHECK_FALSE(config.cameras.right.device.empty());
  CHECK(config.cameras.left.device != config.cameras.right.device);
  CHECK(config.scan.rigFile == "/etc/pipescan/rig.yaml");
  CHECK(config.recorder.enabled);
  CHECK(config.recorder.directory == "/var/lib/pipescan/recordings");
  CHECK(config.threads.capture.policy == SchedPolicy::Fifo);
  CHECK(config.threads.capture.priority > 0);
  for (const ThreadConfig* thread :
       {&config.threads.capture, &config.threads.stereo, &config.threads.stereoWorker,
        &config.threads.fusion, &config.threads.publish}) {
    CHECK(thread->cpu >= 0);
    CHECK(thread->cpu <= 3);
  }
  CHECK(config.file == kConfigDir / "pipescand.toml");
}

TEST_CASE("the simulated demo's config loads: paced defects_300 on localhost", "[config]") {
  const DaemonConfig config = loadDaemonConfig(kConfigDir / "pipescand-sim.toml");
  CHECK(config.source == SourceKind::Sim);
  CHECK(config.sim.scenario == "defects_300");
  CHECK(config.sim.paced);
  CHECK(config.sim.fps == 30.0);
  REQUIRE(std::filesystem::path(config.sim.overrides).is_absolute());
  CHECK(std::filesystem::equivalent(config.sim.overrides, kConfigDir / "sim/demo_defects.yaml"));
  CHECK(config.tether.endpoint == "tcp://127.0.0.1:5560");
  CHECK(config.tether.controlEndpoint == "tcp://127.0.0.1:5561");
  CHECK(config.recorder.enabled);
  CHECK(std::filesystem::path(config.recorder.directory).is_absolute());
  for (const ThreadConfig* thread :
       {&config.threads.capture, &config.threads.stereo, &config.threads.stereoWorker,
        &config.threads.fusion, &config.threads.publish}) {
    CHECK(thread->cpu == -1);
    CHECK(thread->policy == SchedPolicy::Other);
  }
  // What tools/demo does: move the recordings.
  const DaemonConfig moved =
      loadDaemonConfig(kConfigDir / "pipescand-sim.toml", {"recorder.directory=\"/tmp/demo-rec\""});
  CHECK(moved.recorder.directory == "/tmp/demo-rec");
}

// Keys as config/README.md writes them: one row per camera key (`cameras.<camera>.fps`) and
// per thread key (`threads.<thread>.cpu`), one for all log categories
// (`log.categories.<category>`).
std::string documentedForm(const std::string& key) {
  static const std::regex camera(R"(^cameras\.(left|right|stereo|colour)\.)");
  static const std::regex thread(R"(^threads\.(capture|stereo|stereo_worker|fusion|publish)\.)");
  static const std::regex category(R"(^log\.categories\.[a-z]+$)");
  return std::regex_replace(std::regex_replace(std::regex_replace(key, camera, "cameras.<camera>."),
                                               thread, "threads.<thread>."),
                            category, "log.categories.<category>");
}

TEST_CASE("config/README.md documents every key the parser knows", "[config]") {
  std::ifstream file(kConfigDir / "README.md");
  REQUIRE(file);
  std::stringstream text;
  text << file.rdbuf();
  const std::string readme = text.str();
  for (const std::string& key : daemonConfigKeys()) {
    INFO(key);
    CHECK(readme.find("`" + documentedForm(key) + "`") != std::string::npos);
  }
  for (const log::Category category : log::kCategories) {
    INFO(log::categoryName(category));
    CHECK(readme.find("`" + std::string(log::categoryName(category)) + "`") != std::string::npos);
  }
  for (const char* table : {"[cameras.left]", "[cameras.right]", "[cameras.stereo]",
                            "[cameras.colour]", "[threads.capture]", "[threads.stereo]",
                            "[threads.stereo_worker]", "[threads.fusion]", "[threads.publish]"}) {
    INFO(table);
    CHECK(readme.find(table) != std::string::npos);
  }
}

}  // namespace
}  // namespace pipescan::config
