// RetryBackoff: 1, 2, 4 ... s after consecutive failures, capped; success starts again at 1 s.
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/hardware/retry_backoff.h"

using pipescan::hardware::RetryBackoff;

TEST_CASE("retry back-off doubles up to its cap and resets on success") {
  constexpr std::int64_t kS = 1'000'000'000;
  RetryBackoff backoff(1 * kS, 30 * kS);
  CHECK(backoff.due(0));
  std::int64_t now = 100 * kS;
  std::vector<std::int64_t> delays;
  for (int i = 0; i < 7; ++i) {
    delays.push_back(backoff.failed(now) / kS);
    CHECK_FALSE(backoff.due(now + delays.back() * kS - 1));
    CHECK(backoff.due(now + delays.back() * kS));
    now += delays.back() * kS;
  }
  CHECK(delays == std::vector<std::int64_t>{1, 2, 4, 8, 16, 30, 30});
  CHECK(backoff.failures() == 7);
  backoff.succeeded();
  CHECK(backoff.due(now));
  CHECK(backoff.failed(now) == 1 * kS);
}
