#include "pipescan/pipeline/wake_event.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <ctime>

namespace pipescan::pipeline {

namespace {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t),
              "the futex word must be the atomic itself");

}  // namespace

void WakeEvent::notify() {
  generation_.fetch_add(1, std::memory_order_acq_rel);
  // FUTEX_WAKE on the counter's word; a no-op in the kernel when nobody waits.
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&generation_), FUTEX_WAKE_PRIVATE, 1, nullptr,
          nullptr, 0);
}

void WakeEvent::waitFor(std::uint32_t generation, std::chrono::nanoseconds timeout) const {
  if (generation_.load(std::memory_order_acquire) != generation) return;
  if (timeout <= std::chrono::nanoseconds::zero()) return;
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  timespec relative{};
  relative.tv_sec = static_cast<time_t>(seconds.count());
  relative.tv_nsec = static_cast<long>((timeout - seconds).count());
  // Returns at once (EAGAIN) when the word no longer holds `generation`: no lost wake-up.
  syscall(SYS_futex,
          reinterpret_cast<std::uint32_t*>(const_cast<std::atomic<std::uint32_t>*>(&generation_)),
          FUTEX_WAIT_PRIVATE, generation, &relative, nullptr, 0);
}

}  // namespace pipescan::pipeline
