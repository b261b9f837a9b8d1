#include <catch2/catch.hpp>
#include <filesystem>

#include "config_test_text.h"
#include "pipescan/config/daemon_config.h"

namespace pipescan::config {
namespace {

using testing::configError;
using testing::parseTestConfig;
using Controls = std::vector<std::pair<std::string, std::int64_t>>;

TEST_CASE("overrides replace keys of the file and add missing ones", "[config]") {
  const DaemonConfig config =
      parseTestConfig("[pipeline]\nqueue_depth = 4\nframe_pool = 16\n",
                      {"pipeline.queue_depth=8", "tether.endpoint = \"tcp://127.0.0.1:5560\"",
                       "source.sim.paced=false", "source.sim.fps=60"});
  CHECK(config.pipeline.queueDepth == 8);
  CHECK(config.pipeline.framePool == 16);  // the rest of [pipeline] stays
  CHECK(config.tether.endpoint == "tcp://127.0.0.1:5560");
  CHECK_FALSE(config.sim.paced);
  CHECK(config.sim.fps == 60.0);
}

TEST_CASE("a later override wins", "[config]") {
  CHECK(parseTestConfig("", {"scan.rays=4000", "scan.rays=5000"}).scan.rays == 5000);
}

TEST_CASE("an override can satisfy a cross-field check", "[config]") {
  const DaemonConfig config =
      parseTestConfig("[source]\nkind = \"replay\"\n", {"source.replay.run=\"/data/run\""});
  CHECK(config.replay.run == "/data/run");
}

TEST_CASE("controls: dotted overrides merge, inline tables replace", "[config]") {
  const std::string text = "[cameras.left.controls]\nb = 1\na = 2\n";
  CHECK(parseTestConfig(text, {"cameras.left.controls.c=3"}).cameras.left.controls ==
        Controls{{"b", 1}, {"a", 2}, {"c", 3}});
  CHECK(
      parseTestConfig(text, {"cameras.left.controls.\"Exposure, Auto\"=1"}).cameras.left.controls ==
      Controls{{"b", 1}, {"a", 2}, {"Exposure, Auto", 1}});
  CHECK(parseTestConfig(text, {"cameras.left.controls={ z = 9 }"}).cameras.left.controls ==
        Controls{{"z", 9}});
}

TEST_CASE("relative paths of overrides resolve against the current directory", "[config]") {
  const DaemonConfig config =
      parseTestConfig("[recorder]\ndirectory = \"rec\"\n", {"source.replay.run=\"runs/demo\""});
  CHECK(config.recorder.directory == "/base/rec");
  CHECK(config.replay.run == (std::filesystem::current_path() / "runs/demo").string());
}

TEST_CASE("a bad override names itself", "[config]") {
  CHECK(configError("", {"pipeline.queue_depth=0"}) ==
        "--set pipeline.queue_depth=0: pipeline.queue_depth must be 1..128, got 0");
  CHECK(configError("[pipeline]\nqueue_depth = 4\n", {"pipeline.queue_depth=\"8\""}) ==
        "--set pipeline.queue_depth=\"8\": pipeline.queue_depth must be an integer, got a string");
  CHECK(configError("[pipeline]\nqueue_depth = 4\n", {"pipeline.queue_dept=8"}) ==
        "--set pipeline.queue_dept=8: unknown key 'pipeline.queue_dept' (did you mean "
        "'queue_depth'?)");
  CHECK(configError("", {"pipelin.queue_depth=8"}) ==
        "--set pipelin.queue_depth=8: unknown table 'pipelin' (did you mean 'pipeline'?)");
  CHECK(configError("", {"pipeline.drop=\"drop-all\""}) ==
        "--set pipeline.drop=\"drop-all\": pipeline.drop must be one of \"drop-oldest\", "
        "\"drop-newest\", got \"drop-all\"");
  CHECK(configError("", {"encoder.line_b=0"}) ==
        "--set encoder.line_b=0: encoder.line_b must differ from encoder.line_a (both 0)");
}

TEST_CASE("an override that is not one TOML key/value line is refused", "[config]") {
  const std::string usage =
      "; an override is KEY=VALUE with VALUE in TOML syntax, e.g. pipeline.queue_depth=8 or "
      "tether.endpoint=\"tcp://127.0.0.1:5560\"";
  CHECK(configError("", {"pipeline.queue_depth"}) ==
        "--set pipeline.queue_depth: no '=' between the key and the value" + usage);
  CHECK(configError("", {"scan.rays=1\nscan.plane=\"rig\""}) ==
        "--set scan.rays=1\nscan.plane=\"rig\": one override per --set" + usage);
  const std::string unquoted = configError("", {"tether.endpoint=tcp://127.0.0.1:5560"});
  CHECK_THAT(unquoted, Catch::StartsWith("--set tether.endpoint=tcp://127.0.0.1:5560: not TOML ("));
  CHECK_THAT(unquoted, Catch::Contains("strings need double quotes"));
  CHECK_THAT(configError("", {"=3"}), Catch::StartsWith("--set =3: not TOML ("));
}

}  // namespace
}  // namespace pipescan::config
