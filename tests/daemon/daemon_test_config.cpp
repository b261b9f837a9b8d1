#include "daemon_test_config.h"

#include <fstream>

namespace pipescan::testing {

std::filesystem::path writeDaemonConfig(const TempDir& dir, const DaemonTestConfig& options) {
  const auto path = dir / "pipescand.toml";
  std::ofstream file(path);
  if (options.replayRun.empty()) {
    file << "[source]\nkind = \"sim\"\n[source.sim]\nscenario = \"defects_300\"\npaced = "
         << (options.paced ? "true" : "false") << "\nfps = 30\nprerender = " << options.prerender
         << "\nframes = " << options.frames << "\n";
  } else {
    file << "[source]\nkind = \"replay\"\n[source.replay]\nrun = \"" << options.replayRun.string()
         << "\"\n";
  }
  file << "[scan]\nrays = 1000\n"
       << "[tether]\nendpoint = \"ipc://" << (dir / "tether").string() << "\"\n"
       << "control_endpoint = \"ipc://" << (dir / "control").string() << "\"\n"
       << "backfill_endpoint = \""
       << (options.backfill ? "ipc://" + (dir / "backfill").string() : std::string()) << "\"\n";
  if (options.recorder) {
    file << "[recorder]\ndirectory = \"" << (dir / "rec").string() << "\"\n";
  } else {
    file << "[recorder]\nenabled = false\n";
  }
  file << options.extra;
  return path;
}

}  // namespace pipescan::testing
