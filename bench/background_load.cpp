#include "background_load.h"

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace pipescan::bench {

namespace {

enum Kind { kCpu = 0, kMemory = 1, kPageChurn = 2, kKinds = 3 };
constexpr const char* kKindNames[kKinds] = {"cpu", "memory", "page churn"};
constexpr std::size_t kCacheLine = 64;
constexpr std::size_t kPage = 4096;
constexpr auto kTermGrace = std::chrono::seconds(1);

// fork() with every signal blocked until the child has reset the parent's handlers (a test
// framework's, say, which must not run in the child): a stop() right after the start then
// still ends it the default way. Returns fork()'s result; the child continues with the
// parent's mask restored and default handlers.
pid_t forkWithDefaultSignals() {
  sigset_t all;
  sigset_t previous;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &previous);
  const pid_t child = fork();
  if (child == 0) {
    struct sigaction byDefault {};
    byDefault.sa_handler = SIG_DFL;
    for (int signal = 1; signal < NSIG; ++signal) sigaction(signal, &byDefault, nullptr);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    return 0;
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  return child;
}

// The child's start, whatever thread forked it: its own process group (so stop() reaches a
// command's children too), death with the bench, and a compile's scheduling: SCHED_OTHER at
// nice 0 on any CPU (a fork copies the forking thread's policy and affinity). Only system calls:
// this runs after fork() in a threaded process.
void becomeBackgroundProcess(pid_t parent) {
  setpgid(0, 0);
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(0);  // the bench died before prctl
  cpu_set_t all;
  CPU_ZERO(&all);
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  for (long core = 0; core < cores && core < CPU_SETSIZE; ++core) CPU_SET(core, &all);
  sched_setaffinity(0, sizeof all, &all);
  setpriority(PRIO_PROCESS, 0, 0);
  sched_param normal{};
  sched_setscheduler(0, SCHED_OTHER, &normal);
}

[[noreturn]] void burnCpu() {
  // Integer and floating-point arithmetic on registers: a compiler's optimiser passes.
  [[maybe_unused]] volatile double sink = 0.0;
  std::uint64_t state = 88172645463325252ULL;
  double x = 1.0;
  for (;;) {
    for (int i = 0; i < 1'000'000; ++i) {
      state ^= state << 13;
      state ^= state >> 7;
      state ^= state << 17;
      x = x * 1.0000001 + static_cast<double>(state & 0xff) * 1e-9;
    }
    sink = x;
  }
}

[[noreturn]] void walkMemory(std::size_t bytes) {
  // A sequential write pass (memory bandwidth) then random read-modify-writes of cache lines
  // (cache and TLB misses, one at a time, like a compiler chasing its IR's pointers).
  void* mapped = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (mapped == MAP_FAILED) _exit(1);
  auto* memory = static_cast<volatile std::uint8_t*>(mapped);
  const std::size_t lines = bytes / kCacheLine;
  std::uint64_t state = 0x9E3779B97F4A7C15ULL;
  for (std::uint8_t pass = 0;; ++pass) {
    for (std::size_t line = 0; line < lines; ++line) memory[line * kCacheLine] = pass;
    for (std::size_t i = 0; i < lines; ++i) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      const std::size_t line = static_cast<std::size_t>(state >> 33) % lines;
      memory[line * kCacheLine] = static_cast<std::uint8_t>(memory[line * kCacheLine] + 1);
    }
  }
}

[[noreturn]] void churnPages(std::size_t bytes) {
  // Fresh memory mapped, touched page by page and unmapped: page faults, the kernel zeroing
  // pages, and unmaps, as the many short compiler processes of a build make.
  for (;;) {
    void* mapped = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) _exit(1);
    auto* memory = static_cast<volatile std::uint8_t*>(mapped);
    for (std::size_t page = 0; page < bytes / kPage; ++page) memory[page * kPage] = 1;
    munmap(mapped, bytes);
  }
}

std::runtime_error systemError(const char* call) {
  return std::runtime_error(std::string("background load: ") + call +
                            " failed: " + std::strerror(errno));
}

}  // namespace

BackgroundLoad::BackgroundLoad(const LoadOptions& options) {
  try {
    if (!options.command.empty()) {
      startCommand(options.command);
      return;
    }
    processes_.reserve(static_cast<std::size_t>(std::max(0, options.processes)));
    for (int i = 0; i < options.processes; ++i) startBusy(i % kKinds, options.memoryMiB);
  } catch (...) {
    stop();
    throw;
  }
}

BackgroundLoad::~BackgroundLoad() {
  stop();
}

void BackgroundLoad::startBusy(int kind, int memoryMiB) {
  const pid_t parent = getpid();
  const std::size_t bytes = static_cast<std::size_t>(std::max(1, memoryMiB)) << 20;
  const pid_t child = forkWithDefaultSignals();
  if (child < 0) throw systemError("fork");
  if (child == 0) {
    becomeBackgroundProcess(parent);
    if (kind == kCpu) burnCpu();
    if (kind == kMemory) walkMemory(bytes);
    churnPages(bytes);
  }
  setpgid(child, child);  // also here, so that stop() reaches the group however soon it runs
  processes_.push_back(child);
}

void BackgroundLoad::startCommand(const std::string& command) {
  const pid_t parent = getpid();
  const char* text = command.c_str();
  const pid_t child = forkWithDefaultSignals();
  if (child < 0) throw systemError("fork");
  if (child == 0) {
    becomeBackgroundProcess(parent);
    execl("/bin/sh", "sh", "-c", text, static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(child, child);
  processes_.push_back(child);
}

void BackgroundLoad::stop() {
  if (processes_.empty()) return;
  for (const pid_t process : processes_) kill(-process, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + kTermGrace;
  std::vector<pid_t> running;
  for (;;) {
    running.clear();
    for (const pid_t process : processes_) {
      if (waitpid(process, nullptr, WNOHANG) == 0) running.push_back(process);
    }
    processes_.swap(running);
    if (processes_.empty()) return;
    if (std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (const pid_t process : processes_) {
    kill(-process, SIGKILL);
    waitpid(process, nullptr, 0);
  }
  processes_.clear();
}

std::string BackgroundLoad::describe(const LoadOptions& options) {
  if (!options.command.empty()) return "sh -c '" + options.command + "'";
  if (options.processes <= 0) return "none";
  int counts[kKinds] = {0, 0, 0};
  for (int i = 0; i < options.processes; ++i) ++counts[i % kKinds];
  std::string text = std::to_string(options.processes) + " busy process" +
                     (options.processes == 1 ? "" : "es") + " (";
  bool first = true;
  for (int kind = 0; kind < kKinds; ++kind) {
    if (counts[kind] == 0) continue;
    if (!first) text += ", ";
    text += std::to_string(counts[kind]) + " " + kKindNames[kind];
    first = false;
  }
  return text + ")";
}

}  // namespace pipescan::bench
