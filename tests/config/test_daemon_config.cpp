#include <toml++/toml.h>
#include <algorithm>
#include <catch2/catch.hpp>

#include "config_test_text.h"
#include "pipescan/config/daemon_config.h"

namespace pipescan::config {
namespace {

using testing::kEveryKeyToml;
using testing::parseTestConfig;
using Controls = std::vector<std::pair<std::string, std::int64_t>>;

TEST_CASE("an empty config gives the documented defaults", "[config]") {
  DaemonConfig expected;
  expected.file = "test.toml";
  const DaemonConfig config = parseTestConfig("");
  CHECK(config == expected);
  // The defaults the header promises, spot-checked so that a changed default is noticed.
  CHECK(config.source == SourceKind::Sim);
  CHECK(config.sim.scenario == "defects_300");
  CHECK(config.sim.fps == 30.0);
  CHECK(config.cameras.colourSync == CamerasConfig::ColourSync::Paired);  // behaviour as before
  CHECK(config.pipeline.queueDepth == 4);
  CHECK(config.pipeline.drop == DropPolicy::DropOldest);
  CHECK(config.cameras.layout == CamerasConfig::Layout::Separate);
  CHECK(config.cameras.left.format == "GREY");
  CHECK(config.threads.capture.cpu == -1);
  CHECK(config.threads.capture.policy == SchedPolicy::Other);
  CHECK(config.tether.endpoint == "tcp://*:5560");
  CHECK(config.tether.backfillEndpoint == "tcp://*:5562");
  CHECK(config.recorder.directory == "/var/lib/pipescan/recordings");
}

TEST_CASE("empty tables keep the defaults too", "[config]") {
  const DaemonConfig config =
      parseTestConfig("[source]\n[source.sim]\n[cameras.left]\n[threads.capture]\n[pipeline]\n");
  DaemonConfig expected;
  expected.file = "test.toml";
  CHECK(config == expected);
}

TEST_CASE("every key is read into its member", "[config]") {
  const DaemonConfig c = parseTestConfig(kEveryKeyToml);
  CHECK(c.source == SourceKind::Replay);

  CHECK(c.sim.scenario == "harsh_300");
  CHECK(c.sim.overrides == "/base/sim/params.yaml");
  CHECK(c.sim.seed == 77);
  CHECK_FALSE(c.sim.paced);
  CHECK(c.sim.fps == 12.5);
  CHECK(c.sim.frames == 900);
  CHECK(c.sim.prerender == 64);
  CHECK(c.sim.renderThreads == 3);

  CHECK(c.replay.run == "/base/runs/old");
  CHECK(c.replay.realtime);
  CHECK(c.replay.loop);

  CHECK(c.cameras.layout == CamerasConfig::Layout::SideBySide);
  CHECK(c.cameras.pairToleranceMs == 0.5);
  CHECK(c.cameras.colourSync == CamerasConfig::ColourSync::Latest);
  CHECK(c.cameras.y16ShiftBits == 2);
  const CameraConfig& left = c.cameras.left;
  CHECK(left.device == "/dev/video10");
  CHECK(left.format == "Y16");
  CHECK(left.width == 640);
  CHECK(left.height == 480);
  CHECK(left.fps == 60.0);
  CHECK(left.buffers == 6);
  CHECK(left.exposureUs == 1500);
  CHECK(left.gain == 4);
  // In the order written, not toml++'s sorted order.
  CHECK(left.controls == Controls{{"Exposure, Auto", 1}, {"Brightness", -3}});
  const CameraConfig& right = c.cameras.right;
  CHECK(right.device == "/dev/video11");
  CHECK(right.width == 648);
  CHECK(right.height == 488);
  CHECK(right.fps == 59.94);
  CHECK(right.buffers == 7);
  CHECK(right.exposureUs == 1600);
  CHECK(right.gain == 5);
  CHECK(right.controls == Controls{{"Contrast", 9}});
  const CameraConfig& stereo = c.cameras.stereo;
  CHECK(stereo.device == "/dev/video12");
  CHECK(stereo.format == "YUYV");
  CHECK(stereo.width == 2560);
  CHECK(stereo.height == 800);
  CHECK(stereo.fps == 25.0);
  CHECK(stereo.buffers == 8);
  CHECK(stereo.exposureUs == 1700);
  CHECK(stereo.gain == 6);
  CHECK(stereo.controls == Controls{{"zeta", 1}, {"alpha", 2}});
  const CameraConfig& colour = c.cameras.colour;
  CHECK(colour.device == "/dev/video13");
  CHECK(colour.format == "MJPG");
  CHECK(colour.width == 1920);
  CHECK(colour.height == 1080);
  CHECK(colour.fps == 15.0);
  CHECK(colour.buffers == 3);
  CHECK(colour.exposureUs == 1800);
  CHECK(colour.gain == 7);
  CHECK(colour.controls.empty());

  CHECK(c.encoder.chip == "gpiochip1");
  CHECK(c.encoder.lineA == 5);
  CHECK(c.encoder.lineB == 6);
  CHECK(c.encoder.reverse);

  CHECK(c.button.chip == "/dev/gpiochip2");
  CHECK(c.button.line == 7);
  CHECK_FALSE(c.button.activeLow);
  CHECK(c.button.debounceMs == 50);
  CHECK(c.button.longPressMs == 2500);
  CHECK(c.button.unit == "pipescand-test.service");

  CHECK(c.scan.rays == 6000);
  CHECK(c.scan.plane == profile::LaserPlaneSource::Estimate);
  CHECK(c.scan.rigFile == "/etc/pipescan/rig.yaml");  // absolute: kept

  CHECK(c.pipeline.framePool == 14);
  CHECK(c.pipeline.ringPool == 24);
  CHECK(c.pipeline.queueDepth == 8);
  CHECK(c.pipeline.drop == DropPolicy::DropNewest);
  CHECK(c.pipeline.stereoWorkers == 2);

  const auto thread = [](int cpu, SchedPolicy policy, int priority) {
    return ThreadConfig{cpu, policy, priority};
  };
  CHECK(c.threads.capture == thread(0, SchedPolicy::Fifo, 80));
  CHECK(c.threads.stereo == thread(1, SchedPolicy::Fifo, 60));
  CHECK(c.threads.stereoWorker == thread(2, SchedPolicy::Other, 0));
  CHECK(c.threads.fusion == thread(3, SchedPolicy::Fifo, 1));
  CHECK(c.threads.publish == thread(4, SchedPolicy::Fifo, 99));

  CHECK(c.tether.endpoint == "ipc:///run/pipescan/ring");
  CHECK(c.tether.controlEndpoint.empty());
  CHECK(c.tether.backfillEndpoint == "ipc:///run/pipescan/backfill");
  CHECK(c.tether.sendHighWaterMark == 1000);
  CHECK(c.tether.statusHz == 5.0);

  CHECK_FALSE(c.recorder.enabled);
  CHECK(c.recorder.directory == "/base/rec");
  CHECK(c.recorder.rawEveryNth == 10);
  CHECK(c.recorder.rotateMb == 256.5);
  CHECK(c.recorder.rotateMinutes == 2.0);
  CHECK(c.recorder.minFreeMb == 0.0);

  CHECK(c.service.stallTimeoutS == 0.5);
  CHECK_FALSE(c.service.startScanning);

  using log::Category;
  using log::Level;
  CHECK(c.log.level == Level::Warning);
  CHECK(c.log.levelOf(Category::Daemon) == Level::Debug);
  CHECK(c.log.levelOf(Category::Record) == Level::Notice);
  CHECK(c.log.levelOf(Category::Config) == Level::Error);
  CHECK(c.log.levelOf(Category::Service) == Level::Info);
  CHECK(c.log.levelOf(Category::Tether) == Level::Debug);
  CHECK(c.log.levelOf(Category::Pipeline) == Level::Warning);
  CHECK(c.log.levelOf(Category::Hardware) == Level::Notice);
}

TEST_CASE("log categories not named follow log.level", "[config]") {
  const DaemonConfig defaults = parseTestConfig("");
  for (const log::Category category : log::kCategories) {
    CHECK(defaults.log.levelOf(category) == log::Level::Info);
  }
  const DaemonConfig config =
      parseTestConfig("[log]\nlevel = \"notice\"\n[log.categories]\ntether = \"debug\"\n");
  CHECK(config.log.levelOf(log::Category::Tether) == log::Level::Debug);
  CHECK(config.log.levelOf(log::Category::Record) == log::Level::Notice);
  CHECK(config.log.levelOf(log::Category::Daemon) == log::Level::Notice);
  // The command line's shorthands are overrides of the same keys.
  const DaemonConfig overridden = parseTestConfig(
      "[log]\nlevel = \"error\"\n", {"log.level=\"debug\"", "log.categories.hardware=\"warning\""});
  CHECK(overridden.log.levelOf(log::Category::Daemon) == log::Level::Debug);
  CHECK(overridden.log.levelOf(log::Category::Hardware) == log::Level::Warning);
}

TEST_CASE("the every-key document really sets every key the parser knows", "[config]") {
  const toml::table document = toml::parse(kEveryKeyToml);
  const std::vector<std::string> keys = daemonConfigKeys();
  CHECK(keys.size() >= 80);
  for (const std::string& key : keys) {
    INFO(key);
    CHECK(document.at_path(key));
  }
  CHECK(std::find(keys.begin(), keys.end(), "pipeline.queue_depth") != keys.end());
  CHECK(std::find(keys.begin(), keys.end(), "cameras.left.controls") != keys.end());
  CHECK(std::find(keys.begin(), keys.end(), "cameras.left") == keys.end());  // leaves only
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
}

TEST_CASE("floats accept integers and keep fractions", "[config]") {
  const DaemonConfig config = parseTestConfig(
      "[source.sim]\nfps = 25\n[cameras]\npair_tolerance_ms = 1\n"
      "[tether]\nstatus_hz = 0.25\n");
  CHECK(config.sim.fps == 25.0);
  CHECK(config.cameras.pairToleranceMs == 1.0);
  CHECK(config.tether.statusHz == 0.25);
}

TEST_CASE("relative paths resolve against the config file's directory", "[config]") {
  const DaemonConfig config = parseDaemonConfig(
      "[source.replay]\nrun = \"../runs/a\"\n[scan]\nrig = \"rig.yaml\"\n"
      "[recorder]\ndirectory = \"./rec/\"\n[source.sim]\noverrides = \"/abs/o.yaml\"\n",
      "cfg/pipescand.toml", "/etc/pipescan");
  CHECK(config.replay.run == "/etc/runs/a");
  CHECK(config.scan.rigFile == "/etc/pipescan/rig.yaml");
  CHECK(config.recorder.directory == "/etc/pipescan/rec/");
  CHECK(config.sim.overrides == "/abs/o.yaml");
  CHECK(config.file == "cfg/pipescand.toml");

  const DaemonConfig unresolved = parseDaemonConfig("[scan]\nrig = \"rig.yaml\"\n", "x.toml", "");
  CHECK(unresolved.scan.rigFile == "rig.yaml");
}

TEST_CASE("sources get what they need", "[config]") {
  const DaemonConfig replay =
      parseTestConfig("[source]\nkind = \"replay\"\n[source.replay]\nrun = \"/data/run1\"\n");
  CHECK(replay.source == SourceKind::Replay);
  CHECK(replay.replay.run == "/data/run1");

  const DaemonConfig sideBySide = parseTestConfig(
      "[source]\nkind = \"v4l2\"\n[scan]\nrig = \"r.yaml\"\n"
      "[cameras]\nlayout = \"side-by-side\"\n[cameras.stereo]\ndevice = \"/dev/video0\"\n"
      "width = 2560\n");
  CHECK(sideBySide.source == SourceKind::V4l2);
  CHECK(sideBySide.cameras.stereo.device == "/dev/video0");
  CHECK(sideBySide.cameras.left.device.empty());
}

}  // namespace
}  // namespace pipescan::config
