#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <set>
#include <string>

#include "pipescan/config/daemon_config.h"
#include "pipescan/daemon/options_from_config.h"
#include "pipescan/pipeline/stage_table.h"

using namespace pipescan;
using pipeline::kStages;
using pipeline::kStereoWorkers;

TEST_CASE("Every stage has a unique name, config key and thread name") {
  std::set<std::string> names;
  std::set<std::string> keys{kStereoWorkers.configKey};
  std::set<std::string> threads;
  for (std::size_t i = 0; i < kStages.size(); ++i) {
    const pipeline::StageInfo& stage = kStages[i];
    INFO(stage.name);
    CHECK(static_cast<std::size_t>(stage.id) == i);  // the table is indexed by id
    CHECK(std::strlen(stage.name) > 0);
    CHECK(names.insert(stage.name).second);
    CHECK(keys.insert(stage.configKey).second);
    CHECK(threads.insert(stage.threadName).second);
    CHECK(std::strlen(stage.threadName) <= 15);  // what pthread_setname_np keeps
    CHECK(&pipeline::stageInfo(stage.id) == &stage);
    CHECK(pipeline::findStage(stage.name) == stage.id);
  }
  CHECK(std::strlen(kStereoWorkers.threadName) + 1 <= 15);  // "ps-stereo-w" + worker 0..3
  CHECK_FALSE(pipeline::findStage("fusionn"));
  CHECK_FALSE(pipeline::findStage(""));
  const std::vector<std::string> listed = pipeline::stageNames();
  REQUIRE(listed.size() == kStages.size());
  for (std::size_t i = 0; i < kStages.size(); ++i) CHECK(listed[i] == kStages[i].name);
}

TEST_CASE("Each stage's config key is the [threads.*] table the config loader reads into it") {
  // A different core for every thread table, read back through the table's member pointers.
  std::string text;
  int cpu = 0;
  auto table = [&](const char* key) {
    text += "[threads." + std::string(key) + "]\ncpu = " + std::to_string(cpu++) + "\n";
  };
  for (const auto& stage : kStages) table(stage.configKey);
  table(kStereoWorkers.configKey);
  const config::DaemonConfig config = config::parseDaemonConfig(text, "threads.toml", "");
  const pipeline::PipelineOptions options =
      pipescan::daemon::pipelineOptions(config);  // the daemon's edge
  cpu = 0;
  for (const auto& stage : kStages) {
    INFO(stage.configKey);
    CHECK((options.threads.*stage.placement).cpu == cpu++);
  }
  CHECK((options.threads.*kStereoWorkers.placement).cpu == cpu);

  // And every key of those tables is one the loader knows (documented in config/README.md).
  const std::vector<std::string> known = config::daemonConfigKeys();
  auto knows = [&](const std::string& key) {
    return std::find(known.begin(), known.end(), key) != known.end();
  };
  for (const auto& stage : kStages) {
    CHECK(knows("threads." + std::string(stage.configKey) + ".cpu"));
  }
  CHECK(knows("threads." + std::string(kStereoWorkers.configKey) + ".policy"));
}
