// Thread placement (pipeline/thread_placement.h): the real-time placement that holds the paced
// latency under load (issue 12) is asked for in the config, and a machine that cannot give it
// (fewer cores, no CAP_SYS_NICE) must still run the pipeline, with a warning that says why.
#include <catch2/catch.hpp>

#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <string>
#include <thread>

#include "pipescan/pipeline/thread_placement.h"

using pipescan::pipeline::applyThreadPlacement;
using pipescan::pipeline::SchedPolicy;
using pipescan::pipeline::ThreadPlacement;

namespace {

// What a placed thread saw of itself.
struct Observed {
  std::string warning;
  int policy = -1;
  int priority = -1;
  int allowedCpusBefore = 0;
  int allowedCpusAfter = 0;
  std::string name;
};

int allowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 0;
  return CPU_COUNT(&set);
}

// Drops CAP_SYS_NICE from the calling thread's effective capabilities (capabilities are per
// thread on Linux: the rest of the test process keeps its own). A no-op when it lacks it.
bool dropSysNice() {
  __user_cap_header_struct header{};
  header.version = _LINUX_CAPABILITY_VERSION_3;
  header.pid = 0;
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) return false;
  data[CAP_SYS_NICE / 32].effective &= ~(1U << (CAP_SYS_NICE % 32));
  return syscall(SYS_capset, &header, data) == 0;
}

// Applies `placement` on a fresh thread (optionally without CAP_SYS_NICE) and reports what the
// thread then saw. Catch's macros stay on the test's thread.
Observed placeOnNewThread(const ThreadPlacement& placement, bool withoutSysNice) {
  Observed seen;
  std::thread thread([&] {
    if (withoutSysNice && !dropSysNice()) {
      seen.warning = "<could not drop CAP_SYS_NICE>";
      return;
    }
    seen.allowedCpusBefore = allowedCpus();
    seen.warning = applyThreadPlacement("ps-test-placement-long-name", placement);
    sched_param parameters{};
    pthread_getschedparam(pthread_self(), &seen.policy, &parameters);
    seen.priority = parameters.sched_priority;
    seen.allowedCpusAfter = allowedCpus();
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    seen.name = name;
  });
  thread.join();
  return seen;
}

// RLIMIT_RTPRIO lets an unprivileged thread have SCHED_FIFO up to its soft limit: hold it at 0
// while a test needs FIFO refused (lowering a soft limit is always allowed; restored after).
class NoRealTimeLimit {
 public:
  NoRealTimeLimit() {
    getrlimit(RLIMIT_RTPRIO, &saved_);
    rlimit none = saved_;
    none.rlim_cur = 0;
    setrlimit(RLIMIT_RTPRIO, &none);
  }
  ~NoRealTimeLimit() { setrlimit(RLIMIT_RTPRIO, &saved_); }
  NoRealTimeLimit(const NoRealTimeLimit&) = delete;
  NoRealTimeLimit& operator=(const NoRealTimeLimit&) = delete;

 private:
  rlimit saved_{};
};

}  // namespace

TEST_CASE("A FIFO placement refused for want of privileges leaves the thread running normally") {
  const NoRealTimeLimit noLimit;
  ThreadPlacement placement;
  placement.policy = SchedPolicy::Fifo;
  placement.priority = 56;
  const Observed seen = placeOnNewThread(placement, true);
  INFO(seen.warning);
  CHECK(seen.warning.find("SCHED_FIFO priority 56 refused") != std::string::npos);
  CHECK(seen.warning.find("CAP_SYS_NICE") != std::string::npos);  // says what would fix it
  CHECK(seen.policy == SCHED_OTHER);
  CHECK(seen.name == "ps-test-placeme");  // named all the same (15 characters at most)
}

TEST_CASE("A placement on a core the machine lacks leaves the thread unpinned and says so") {
  ThreadPlacement placement;
  placement.cpu = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) + 3;
  const Observed seen = placeOnNewThread(placement, false);
  INFO(seen.warning);
  CHECK(seen.warning.find("cpu " + std::to_string(placement.cpu) + " does not exist") !=
        std::string::npos);
  CHECK(seen.allowedCpusAfter == seen.allowedCpusBefore);
  CHECK(seen.allowedCpusAfter > 0);
}

TEST_CASE("A FIFO placement on an existing core is applied without a warning where permitted") {
  // The case pipescand.toml's [threads.*] tables ask for on the robot (and CI, as root).
  ThreadPlacement probe;
  probe.policy = SchedPolicy::Fifo;
  probe.priority = 1;
  if (!placeOnNewThread(probe, false).warning.empty()) {
    WARN("SCHED_FIFO not permitted here (no CAP_SYS_NICE, RLIMIT_RTPRIO 0): nothing to check");
    return;
  }
  ThreadPlacement placement;
  placement.cpu = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) - 1;
  placement.policy = SchedPolicy::Fifo;
  placement.priority = 57;
  const Observed seen = placeOnNewThread(placement, false);
  CHECK(seen.warning.empty());
  CHECK(seen.policy == SCHED_FIFO);
  CHECK(seen.priority == 57);
  CHECK(seen.allowedCpusAfter == 1);
}
