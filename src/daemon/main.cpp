// pipescand: the robot's measuring daemon (a systemd service; docs in config/README.md,
// systemd/README.md and docs/wire.md).
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "daemon.h"
#include "pipescan/common/input_error.h"
#include "pipescan/common/log.h"
#include "pipescan/config/daemon_config.h"

namespace {

constexpr const char* kUsage =
    R"(usage: pipescand --config FILE [--set KEY=VALUE]... [--log-level LEVEL]
                 [--log CATEGORY=LEVEL]... [--check-config]

Runs the measuring pipeline (capture -> stereo -> fusion -> publish) on the source FILE names
(the simulated rig, a recording or the cameras), streams ring scans over ZeroMQ and records them.

  --config FILE    the TOML configuration (config/README.md documents every key)
  --set KEY=VALUE  override one key for this run, e.g. --set tether.endpoint='"tcp://*:6000"'
  --log-level LEVEL
                   what to log: error, warning, notice, info (default) or debug; the same as
                   --set log.level='"LEVEL"'
  --log CATEGORY=LEVEL
                   the level of one category (daemon, record, config, service, tether,
                   pipeline, hardware), e.g. --log tether=debug; the same as
                   --set log.categories.CATEGORY='"LEVEL"'
  --check-config   validate FILE (and the overrides) and exit: 0 valid, 2 invalid
  --help           this text
)";

// `text` as a TOML basic string: quoted, with the characters TOML must escape escaped (a
// control character is left for the TOML parser to refuse, naming the override).
std::string tomlString(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  // Before anything logs: plain lines, or the journal's when systemd connected stderr to it.
  pipescan::log::initialize("pipescand");
  // A file-size limit (ulimit -f, LimitFSIZE=) must stop the recorder, not the measuring: with
  // SIGXFSZ ignored, the write that crosses it fails with EFBIG, which stops logging with that
  // reason while the pipeline goes on. Set first: the disposition is the whole process's.
  std::signal(SIGXFSZ, SIG_IGN);
  std::string file;
  std::vector<std::string> overrides;
  bool checkOnly = false;
  for (int i = 1; i < argc; ++i) {
    const std::string argument = argv[i];
    if (argument == "--help" || argument == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (argument == "--check-config") {
      checkOnly = true;
      if (i + 1 < argc && argv[i + 1][0] != '-') file = argv[++i];
    } else if ((argument == "--config" || argument == "--set") && i + 1 < argc) {
      (argument == "--config" ? file = argv[++i] : overrides.emplace_back(argv[++i]));
    } else if (argument == "--log-level" && i + 1 < argc) {
      // Overrides of the [log] keys, so that the config's checks and messages apply to them.
      overrides.push_back("log.level=" + tomlString(argv[++i]));
    } else if (argument == "--log" && i + 1 < argc && std::strchr(argv[i + 1], '=')) {
      const std::string setting = argv[++i];
      const std::size_t equals = setting.find('=');
      overrides.push_back("log.categories." + setting.substr(0, equals) + "=" +
                          tomlString(setting.substr(equals + 1)));
    } else {
      std::fprintf(stderr, "pipescand: unknown or incomplete argument '%s'\n\n%s", argv[i], kUsage);
      return 2;
    }
  }
  if (file.empty()) {
    std::fprintf(stderr, "pipescand: --config FILE is required\n\n%s", kUsage);
    return 2;
  }
  try {
    const pipescan::config::DaemonConfig config =
        pipescan::config::loadDaemonConfig(file, overrides);
    if (checkOnly) {
      std::printf("%s: valid\n", file.c_str());
      return 0;
    }
    return pipescan::daemon::runDaemon(config);
  } catch (const pipescan::InputError& error) {
    // Logged once, here: the config, a rig file, a device named by the config.
    PIPESCAN_LOG(Config, Error, "%s", error.what());
    return 2;
  } catch (const std::exception& error) {
    PIPESCAN_LOG(Daemon, Error, "%s", error.what());
    return 1;
  }
}
