#pragma once

#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <type_traits>

#include "pipescan/pipeline/wake_event.h"

namespace pipescan::pipeline {

/// Fork/join of one job at a time over a leader thread and `helpers` helper threads, for work
/// that splits into shares (the stereo stage: worker 0 tracks the right image while the stereo
/// thread tracks the left, and every thread triangulates its share of the rays). The leader's
/// run() posts the job, does its own share and returns once every helper has done its share;
/// each helper thread loops in serve() until stop().
///
/// The job is a small trivially copyable value. The leader writes it before posting (a release
/// increment of the post counter); a helper reads it after seeing the post (acquire); the
/// leader does not write it again until every helper has reported done (acq_rel increments it
/// reads with acquire). So it needs no atomics, and all a helper wrote in its share is visible
/// to the leader when run() returns. No allocation, no lock; a wake-up costs a system call only
/// when the other side sleeps (WakeEvent).
///
/// With run(job, own, share) the leader also takes over any helper's share not yet started when
/// its own is done (each share is claimed once, by the helper or by the leader), and both sides
/// spin briefly before sleeping when they run under SCHED_FIFO: under SCHED_FIFO on two cores a
/// helper's wake-up can wait for another process's system call on its core (a non-preemptive
/// kernel), and neither may then make the job later than the leader alone.
///
/// Thread-safety: run() and stop() on the leader's thread; serve(h, ...) on helper h's thread
/// (one thread per helper); helpers() on any.
template <typename Job>
class ForkJoin {
  static_assert(std::is_trivially_copyable_v<Job>, "a job is a small value copied to helpers");

 public:
  /// `helpers` 0..8 helper threads will call serve().
  explicit ForkJoin(int helpers) : helpers_(std::clamp(helpers, 0, kMaxHelpers)) {}
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  int helpers() const { return helpers_; }

  /// Leader: posts `job` to every helper, runs `own()` on this thread meanwhile, and returns
  /// when every helper has finished the job. With no helpers it only runs `own()`.
  template <typename Own>
  void run(const Job& job, Own&& own) {
    run(job, own, nullptr);
  }

  /// As run(job, own), but a helper's share that has not started when `own()` returns is done
  /// here, `share(job, helper)`, instead of waited for: a helper woken late (its core busy in
  /// the kernel for another process, which a non-preemptive kernel lets finish first) then
  /// costs nothing, and the job never takes longer than the leader alone would take. Each
  /// share runs exactly once, on the helper or on the leader: it must not care which thread.
  template <typename Own, typename Share>
  void run(const Job& job, Own&& own, Share&& share) {
    if (helpers_ == 0) {
      own();
      return;
    }
    job_ = job;
    // Helpers increment done_ only after they see the post below, which this store precedes.
    done_.store(0, std::memory_order_relaxed);
    const std::uint32_t post = posted_.fetch_add(1, std::memory_order_release) + 1;
    posts_.notify();
    own();
    int onHelpers = helpers_;
    if constexpr (!std::is_null_pointer_v<std::decay_t<Share>>) {
      for (int helper = 0; helper < helpers_; ++helper) {
        if (!claim(helper, post)) continue;  // that helper has it
        share(static_cast<const Job&>(job_), helper);
        --onHelpers;
      }
    }
    awaitHelpers(onHelpers);
  }

  /// Helper `helper` (0 .. helpers - 1): runs `work(job, helper)` for each posted job until
  /// stop() (unless the leader took that share first). Returns after stop().
  template <typename Work>
  void serve(int helper, Work&& work) {
    std::uint32_t seen = 0;
    const bool spin = realTime();
    while (!stopped_.load(std::memory_order_acquire)) {
      // The generation first: a post after these reads ends the wait below.
      const std::uint32_t generation = posts_.generation();
      const std::uint32_t post = posted_.load(std::memory_order_acquire);
      if (post == seen) {
        // The leader's next job often follows at once (the stereo stage posts two per frame):
        // look for it a little while before sleeping, which would cost a wake-up.
        if (!spin || !spinUntil([&] { return posted_.load(std::memory_order_acquire) != seen; },
                                kHelperSpin)) {
          posts_.waitFor(generation, kWaitSlice);
        }
        continue;
      }
      seen = post;
      if (!claim(helper, post)) continue;  // the leader took this share
      work(static_cast<const Job&>(job_), helper);
      done_.fetch_add(1, std::memory_order_acq_rel);  // releases this share to the leader
      dones_.notify();
    }
  }

  /// Leader, after its last run(): every serve() returns.
  void stop() {
    stopped_.store(true, std::memory_order_release);
    posts_.notify();
  }

 private:
  // Only bounds a wait whose wake-up the WakeEvent already guarantees.
  static constexpr std::chrono::milliseconds kWaitSlice{100};
  // How long a real-time helper looks for the next job before sleeping, and a real-time leader
  // for shares in progress (claimed, so being worked on): a spinning SCHED_FIFO thread keeps its
  // core from other processes, where sleeping would hand it over and wait for it back. Normal
  // threads do not spin: there it would take the core from the pipeline's other stages.
  static constexpr std::chrono::microseconds kHelperSpin{200};
  static constexpr std::chrono::microseconds kLeaderSpin{2000};
  static constexpr int kMaxHelpers = 8;

  // Takes share `helper` of job `post` for the caller (true), unless someone has: each share
  // goes to one thread. Post numbers only grow (wrapping), and a claim only moves forward, so a
  // helper late for an earlier post (the leader took its share and posted again meanwhile)
  // cannot take a share of a later one, nor move the claim back.
  bool claim(int helper, std::uint32_t post) {
    std::atomic<std::uint32_t>& claimed = claims_[static_cast<std::size_t>(helper)].post;
    std::uint32_t seen = claimed.load(std::memory_order_acquire);
    while (static_cast<std::int32_t>(post - seen) > 0) {
      if (claimed.compare_exchange_weak(seen, post, std::memory_order_acq_rel)) return true;
    }
    return false;
  }

  // The calling thread runs under a real-time policy (its placement, applied before it runs).
  static bool realTime() {
    const int policy = sched_getscheduler(0);
    return policy == SCHED_FIFO || policy == SCHED_RR;
  }

  template <typename Done>
  static bool spinUntil(Done&& done, std::chrono::microseconds limit) {
    const auto giveUp = std::chrono::steady_clock::now() + limit;
    for (int look = 0;; ++look) {
      if (done()) return true;
      if ((look & 63) == 63 && std::chrono::steady_clock::now() >= giveUp) return false;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
  }

  // Until `count` helpers have reported this job done.
  void awaitHelpers(int count) {
    if (count == 0) return;
    if (leaderRealTime_ < 0) leaderRealTime_ = realTime() ? 1 : 0;
    if (leaderRealTime_ == 1 &&
        spinUntil([&] { return done_.load(std::memory_order_acquire) == count; }, kLeaderSpin)) {
      return;
    }
    for (;;) {
      const std::uint32_t generation = dones_.generation();
      if (done_.load(std::memory_order_acquire) == count) return;
      dones_.waitFor(generation, kWaitSlice);
    }
  }

  struct alignas(64) Claim {
    std::atomic<std::uint32_t> post{0};  // the last post whose share was taken
  };

  const int helpers_;
  int leaderRealTime_ = -1;  // the leader thread's realTime(), once known (leader only)
  Job job_{};
  alignas(64) std::atomic<std::uint32_t> posted_{0};  // written by the leader
  std::atomic<bool> stopped_{false};
  WakeEvent posts_;
  alignas(64) std::atomic<int> done_{0};  // written by the helpers
  WakeEvent dones_;
  std::array<Claim, kMaxHelpers> claims_{};  // written by the leader and the helpers
};

}  // namespace pipescan::pipeline
