#include "pipescan/pipeline/wake_event.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>

namespace pipescan::pipeline {

namespace {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t),
              "the futex word must be the atomic itself");
static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "the futex word needs no lock");

std::uint32_t* futexWord(const std::atomic<std::uint32_t>& word) {
  return reinterpret_cast<std::uint32_t*>(const_cast<std::atomic<std::uint32_t>*>(&word));
}

}  // namespace

void WakeEvent::wakeKernel() noexcept {
  kernelWakes_.fetch_add(1, std::memory_order_relaxed);  // a statistic: no ordering needed
  syscall(SYS_futex, futexWord(generation_), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr, nullptr, 0);
}

bool WakeEvent::waitFor(std::uint32_t generation, std::chrono::nanoseconds timeout) const {
  if (generation_.load(std::memory_order_acquire) != generation) return true;
  if (timeout <= std::chrono::nanoseconds::zero()) return false;
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  timespec relative{};
  relative.tv_sec = static_cast<time_t>(seconds.count());
  relative.tv_nsec = static_cast<long>((timeout - seconds).count());
  // Announce the waiter before the last look at the generation (see notify()).
  waiters_.fetch_add(1, std::memory_order_seq_cst);
  long result = 0;
  if (generation_.load(std::memory_order_seq_cst) == generation) {
    // Returns at once (EAGAIN) when the word no longer holds `generation`: no lost wake-up.
    result = syscall(SYS_futex, futexWord(generation_), FUTEX_WAIT_PRIVATE, generation, &relative,
                     nullptr, 0);
  }
  const bool timedOut = result == -1 && errno == ETIMEDOUT;
  // Relaxed: a notifier that still sees this waiter only makes one needless FUTEX_WAKE.
  waiters_.fetch_sub(1, std::memory_order_relaxed);
  return !timedOut;
}

}  // namespace pipescan::pipeline
