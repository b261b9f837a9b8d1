#pragma once

#include <string>
#include <vector>

#include "pipescan/config/daemon_config.h"

namespace pipescan::daemon {

/// Runs pipescand with `config` until SIGTERM/SIGINT or the end of a finite source (a
/// simulated run of N frames, a replay): builds the source, the tether, the recorder and the
/// pipeline, tells systemd READY=1 once the pipeline runs, pets the watchdog only while every
/// stage progresses, answers the control channel, and stops cleanly (STOPPING=1, pipeline
/// drained, recorder closed). Returns the process exit code.
int runDaemon(const config::DaemonConfig& config);

}  // namespace pipescan::daemon
