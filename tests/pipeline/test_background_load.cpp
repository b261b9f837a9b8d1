// The bench's background load (bench/background_load.h), which the paced latency figures of
// issue 12 are measured under: it must really run, at a compile's priority, and stop cleanly.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../../bench/background_load.h"

using pipescan::bench::BackgroundLoad;
using pipescan::bench::LoadOptions;
using namespace std::chrono_literals;

namespace {

using Clock = std::chrono::steady_clock;
// Long enough that only a process that never starts its work (or a frozen box) reaches it.
constexpr auto kNeverReached = 10s;

struct ProcessState {
  char state = '?';  // R, S, Z, ... ('?' when the process is gone)
  pid_t group = 0;
};

ProcessState readState(pid_t process) {
  std::ifstream stat("/proc/" + std::to_string(process) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return {};
  // "pid (comm) state ppid pgrp ...": comm may hold spaces, so read from the last ')'.
  std::istringstream rest(line.substr(line.rfind(')') + 1));
  ProcessState result;
  pid_t parent = 0;
  rest >> result.state >> parent >> result.group;
  return result;
}

// Live (not zombie) processes of process group `group`.
int liveMembers(pid_t group) {
  int count = 0;
  DIR* proc = opendir("/proc");
  REQUIRE(proc != nullptr);
  while (const dirent* entry = readdir(proc)) {
    const pid_t process = static_cast<pid_t>(std::atoi(entry->d_name));
    if (process <= 0) continue;
    const ProcessState state = readState(process);
    if (state.group == group && state.state != 'Z' && state.state != '?') ++count;
  }
  closedir(proc);
  return count;
}

int allowedCpus(pid_t process) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(process, sizeof allowed, &allowed) != 0) return 0;
  return CPU_COUNT(&allowed);
}

// Waits until `process` has set its own scheduling after fork (it does that first): normal
// policy on every CPU.
bool awaitNormalPlacement(pid_t process) {
  const int cores = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  const auto giveUp = Clock::now() + kNeverReached;
  while (Clock::now() < giveUp) {
    if (sched_getscheduler(process) == SCHED_OTHER && allowedCpus(process) == cores) return true;
    std::this_thread::sleep_for(1ms);
  }
  return false;
}

}  // namespace

TEST_CASE("A background load's busy processes run until stopped and none is left after") {
  LoadOptions options;
  options.processes = 3;  // one of each kind
  options.memoryMiB = 8;
  BackgroundLoad load(options);
  const std::vector<pid_t> started = load.processes();
  REQUIRE(started.size() == 3);
  for (const pid_t process : started) {
    CHECK(readState(process).state != '?');
    CHECK(readState(process).state != 'Z');  // busy, not crashed
    CHECK(readState(process).group == process);
  }
  load.stop();
  CHECK(load.processes().empty());
  for (const pid_t process : started) CHECK(kill(process, 0) == -1);  // reaped: gone
  load.stop();                                                        // idempotent
}

TEST_CASE("A background load runs at normal priority even when a real-time thread starts it") {
  // The load stands for a compile: it must compete at SCHED_OTHER on every CPU, not inherit the
  // real-time placement of the thread that happens to start it (fork copies policy and
  // affinity). Catch's macros stay on this thread: the starter only records what it saw.
  bool started = false;
  bool normalPlacement = false;
  std::thread starter([&] {
    sched_param fifo{};
    fifo.sched_priority = 1;
    sched_setscheduler(0, SCHED_FIFO, &fifo);  // refused without privileges: still a valid test
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(0, &one);
    sched_setaffinity(0, sizeof one, &one);
    LoadOptions options;
    options.processes = 1;
    BackgroundLoad load(options);
    if (load.processes().size() != 1) return;
    started = true;
    normalPlacement = awaitNormalPlacement(load.processes()[0]);
  });
  starter.join();
  REQUIRE(started);
  CHECK(normalPlacement);  // SCHED_OTHER on every CPU
}

TEST_CASE("A load command runs in its own process group and stopping it ends its children too") {
  LoadOptions options;
  options.command = "sleep 1000 & sleep 1000 & wait";
  BackgroundLoad load(options);
  REQUIRE(load.processes().size() == 1);
  const pid_t group = load.processes()[0];
  const auto giveUp = Clock::now() + kNeverReached;
  while (liveMembers(group) < 3 && Clock::now() < giveUp) std::this_thread::sleep_for(1ms);
  REQUIRE(liveMembers(group) == 3);  // the shell and its two sleeps
  load.stop();
  CHECK(load.processes().empty());
  // The sleeps, children of the shell, got the group's SIGTERM: they end (and may linger as
  // zombies until the system reaps them).
  const auto giveUpEnd = Clock::now() + kNeverReached;
  while (liveMembers(group) > 0 && Clock::now() < giveUpEnd) std::this_thread::sleep_for(1ms);
  CHECK(liveMembers(group) == 0);
}

TEST_CASE("A background load describes itself for the bench's tables") {
  LoadOptions options;
  CHECK(BackgroundLoad::describe(options) == "none");
  options.processes = 4;
  CHECK(BackgroundLoad::describe(options) == "4 busy processes (2 cpu, 1 memory, 1 page churn)");
  options.processes = 1;
  CHECK(BackgroundLoad::describe(options) == "1 busy process (1 cpu)");
  options.command = "make -j2";
  CHECK(BackgroundLoad::describe(options) == "sh -c 'make -j2'");
}
