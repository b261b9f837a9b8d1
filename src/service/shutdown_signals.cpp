#include "pipescan/service/shutdown_signals.h"

#include <pthread.h>
#include <time.h>

#include <cerrno>
#include <system_error>

namespace pipescan::service {

ShutdownSignals::ShutdownSignals() {
  sigemptyset(&signals_);
  sigaddset(&signals_, SIGTERM);
  sigaddset(&signals_, SIGINT);
  const int error = pthread_sigmask(SIG_BLOCK, &signals_, &previousMask_);
  if (error != 0) throw std::system_error(error, std::generic_category(), "pthread_sigmask");
}

ShutdownSignals::~ShutdownSignals() {
  // Take what is still pending first: unblocking a pending SIGTERM would run its default
  // action (termination) or a handler installed by someone else.
  const timespec zero{0, 0};
  while (sigtimedwait(&signals_, nullptr, &zero) > 0) {
  }
  pthread_sigmask(SIG_SETMASK, &previousMask_, nullptr);
}

std::optional<int> ShutdownSignals::wait(std::chrono::nanoseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + (timeout > timeout.zero() ? timeout : timeout.zero());
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
    const auto leftNs = left > left.zero() ? left.count() : 0;
    const timespec wait{static_cast<time_t>(leftNs / 1'000'000'000),
                        static_cast<long>(leftNs % 1'000'000'000)};
    const int signal = sigtimedwait(&signals_, nullptr, &wait);
    if (signal > 0) {
      if (!received_) received_ = signal;
      return signal;
    }
    // EAGAIN: the time is up. EINTR: another signal's handler ran; go on waiting.
    if (errno != EINTR || leftNs == 0) return std::nullopt;
  }
}

}  // namespace pipescan::service
