#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace pipescan::bench {

/// What a background load is: `processes` built-in busy processes, or a shell command.
struct LoadOptions {
  /// Busy processes to start (0: none). They cycle through the kinds of work a parallel
  /// compile does to the machine: arithmetic (CPU-bound), a random walk over a buffer larger
  /// than the caches (memory-bound: cache and TLB misses, memory bandwidth), and mapping,
  /// touching and unmapping fresh memory (page faults, kernel time) — 0: cpu, 1: memory,
  /// 2: page churn, 3: cpu, ...
  int processes = 0;
  /// Run with /bin/sh -c in a process group of its own instead, e.g. a real compile in a loop.
  /// Non-empty overrides `processes`.
  std::string command;
  /// Memory each memory-bound or churning process walks, MiB (well past a last-level cache).
  int memoryMiB = 64;
};

/// A background load for the paced latency runs: busy processes at normal priority (SCHED_OTHER,
/// nice 0, any CPU, whatever the placement of the thread that starts them), like a compile on
/// the robot's computer. Started by the constructor, stopped by stop() or the destructor; the
/// processes also die with the bench (PR_SET_PDEATHSIG), so none outlives a crash.
///
/// Thread-compatible: one owner thread. The processes are forked: the children run only system
/// calls and loops over memory they map themselves (no allocation, safe after fork in a
/// threaded parent).
class BackgroundLoad {
 public:
  /// Starts the load (nothing for an empty one). Throws std::runtime_error naming the failed
  /// system call when a process cannot be started (the ones already started are stopped).
  explicit BackgroundLoad(const LoadOptions& options);
  ~BackgroundLoad();
  BackgroundLoad(const BackgroundLoad&) = delete;
  BackgroundLoad& operator=(const BackgroundLoad&) = delete;

  /// Stops every process (SIGTERM to each process group, SIGKILL after a second) and reaps them.
  /// Idempotent.
  void stop();

  /// The processes started and not yet reaped (each leads its own process group).
  const std::vector<pid_t>& processes() const { return processes_; }

  /// For the bench's tables: "none", "4 busy processes (2 cpu, 1 memory, 1 page churn)",
  /// "sh -c 'make -j2'".
  static std::string describe(const LoadOptions& options);

 private:
  void startBusy(int kind, int memoryMiB);
  void startCommand(const std::string& command);

  std::vector<pid_t> processes_;
};

}  // namespace pipescan::bench
