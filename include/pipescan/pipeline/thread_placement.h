#pragma once

#include <string>

namespace pipescan::pipeline {

enum class SchedPolicy { Other, Fifo };

/// Where one thread runs. Must be valid (the config reader checks it, naming the key):
/// priority 1..99 with Fifo, 0 with Other.
struct ThreadPlacement {
  int cpu = -1;                             ///< Core to pin to; -1 = any.
  SchedPolicy policy = SchedPolicy::Other;  ///< Fifo needs CAP_SYS_NICE (else Other, warned).
  int priority = 0;

  bool operator==(const ThreadPlacement&) const = default;
};

/// The placement of each thread of the stage table (kStages' and kStereoWorkers' `placement`
/// point here).
struct StagePlacements {
  ThreadPlacement capture;
  ThreadPlacement stereo;
  ThreadPlacement stereoWorker;  ///< All stereo workers.
  ThreadPlacement fusion;
  ThreadPlacement publish;

  bool operator==(const StagePlacements&) const = default;
};

/// Names the calling thread (`name`, up to 15 characters, for top/ps) and applies `placement`:
/// CPU affinity and scheduling policy. Never fails: what cannot be applied (a CPU the machine
/// lacks, SCHED_FIFO without CAP_SYS_NICE) is left at the default and described in the
/// returned warning (empty when everything was applied), so fewer cores than threads and an
/// unprivileged run still work. Call on the thread itself.
std::string applyThreadPlacement(const std::string& name, const ThreadPlacement& placement);

/// "cpu 1, fifo 80" / "any cpu, other": for the start-up table of threads.
std::string describePlacement(const ThreadPlacement& placement);

}  // namespace pipescan::pipeline
