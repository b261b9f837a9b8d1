#pragma once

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
/// Thread-safety: run() and stop() on the leader's thread; serve(h, ...) on helper h's thread
/// (one thread per helper); helpers() on any.
template <typename Job>
class ForkJoin {
  static_assert(std::is_trivially_copyable_v<Job>, "a job is a small value copied to helpers");

 public:
  /// `helpers` >= 0 helper threads will call serve().
  explicit ForkJoin(int helpers) : helpers_(helpers) {}
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  int helpers() const { return helpers_; }

  /// Leader: posts `job` to every helper, runs `own()` on this thread meanwhile, and returns
  /// when every helper has finished the job. With no helpers it only runs `own()`.
  template <typename Own>
  void run(const Job& job, Own&& own) {
    if (helpers_ == 0) {
      own();
      return;
    }
    job_ = job;
    // Helpers increment done_ only after they see the post below, which this store precedes.
    done_.store(0, std::memory_order_relaxed);
    posted_.fetch_add(1, std::memory_order_release);
    posts_.notify();
    own();
    for (;;) {
      const std::uint32_t generation = dones_.generation();
      if (done_.load(std::memory_order_acquire) == helpers_) return;
      dones_.waitFor(generation, kWaitSlice);
    }
  }

  /// Helper `helper` (0 .. helpers - 1): runs `work(job, helper)` for each posted job until
  /// stop(). Returns after stop().
  template <typename Work>
  void serve(int helper, Work&& work) {
    std::uint32_t seen = 0;
    while (!stopped_.load(std::memory_order_acquire)) {
      // The generation first: a post after these reads ends the wait below.
      const std::uint32_t generation = posts_.generation();
      const std::uint32_t post = posted_.load(std::memory_order_acquire);
      if (post == seen) {
        posts_.waitFor(generation, kWaitSlice);
        continue;
      }
      seen = post;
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

  const int helpers_;
  Job job_{};
  alignas(64) std::atomic<std::uint32_t> posted_{0};  // written by the leader
  std::atomic<bool> stopped_{false};
  WakeEvent posts_;
  alignas(64) std::atomic<int> done_{0};  // written by the helpers
  WakeEvent dones_;
};

}  // namespace pipescan::pipeline
