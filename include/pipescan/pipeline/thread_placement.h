#pragma once

#include <string>

#include "pipescan/config/daemon_config.h"

namespace pipescan::pipeline {

/// Names the calling thread (`name`, up to 15 characters, for top/ps) and applies `placement`:
/// CPU affinity and scheduling policy. Never fails: what cannot be applied (a CPU the machine
/// lacks, SCHED_FIFO without CAP_SYS_NICE) is left at the default and described in the
/// returned warning (empty when everything was applied), so fewer cores than threads and an
/// unprivileged run still work. Call on the thread itself.
std::string applyThreadPlacement(const std::string& name, const config::ThreadConfig& placement);

/// "cpu 1, fifo 80" / "any cpu, other": for the start-up table of threads.
std::string describePlacement(const config::ThreadConfig& placement);

}  // namespace pipescan::pipeline
