#include "pipescan/pipeline/thread_placement.h"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace pipescan::pipeline {

std::string applyThreadPlacement(const std::string& name, const ThreadPlacement& placement) {
  std::string warning;
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
  if (placement.cpu >= 0) {
    const long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (placement.cpu >= cores) {
      warning += "thread " + name + ": cpu " + std::to_string(placement.cpu) +
                 " does not exist (this machine has " + std::to_string(cores) +
                 " cores): not pinned";
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(static_cast<unsigned>(placement.cpu), &set);
      if (const int error = pthread_setaffinity_np(pthread_self(), sizeof set, &set)) {
        warning += "thread " + name + ": cannot pin to cpu " + std::to_string(placement.cpu) +
                   " (" + std::strerror(error) + "): not pinned";
      }
    }
  }
  if (placement.policy == SchedPolicy::Fifo) {
    sched_param parameters{};
    parameters.sched_priority = placement.priority;
    if (const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &parameters)) {
      if (!warning.empty()) warning += "; ";
      warning +=
          "thread " + name + ": SCHED_FIFO priority " + std::to_string(placement.priority) +
          " refused (" + std::strerror(error) +
          (error == EPERM ? ": needs CAP_SYS_NICE or an rtprio limit, see systemd/README.md" : "") +
          "): running with the default policy";
    }
  }
  return warning;
}

std::string describePlacement(const ThreadPlacement& placement) {
  std::string text = placement.cpu >= 0 ? "cpu " + std::to_string(placement.cpu) : "any cpu";
  if (placement.policy == SchedPolicy::Fifo) {
    text += ", fifo " + std::to_string(placement.priority);
  } else {
    text += ", other";
  }
  return text;
}

}  // namespace pipescan::pipeline
