#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <thread>
#include <vector>

#include "pipescan/pipeline/fork_join.h"

using pipescan::pipeline::ForkJoin;

namespace {

struct Job {
  std::uint32_t round;
  std::uint32_t value;
};

}  // namespace

TEST_CASE("ForkJoin::run returns once every helper has done its share of the job") {
  constexpr int kHelpers = 2;
  constexpr std::uint32_t kRounds = 20000;
  ForkJoin<Job> forkJoin(kHelpers);
  // Plain memory, written by each thread for its own share and read by the leader after run():
  // what the fork/join's ordering must make visible.
  std::array<std::vector<std::uint32_t>, kHelpers + 1> shares;
  for (auto& share : shares) share.assign(kRounds, 0);
  std::vector<std::thread> helpers;
  for (int h = 0; h < kHelpers; ++h) {
    helpers.emplace_back([&, h] {
      forkJoin.serve(h, [&](const Job& job, int helper) {
        shares[static_cast<std::size_t>(helper) + 1][job.round] =
            job.value + 1 + static_cast<std::uint32_t>(helper);
      });
    });
  }
  std::uint32_t missing = 0;
  for (std::uint32_t round = 0; round < kRounds; ++round) {
    const Job job{round, round * 3};
    forkJoin.run(job, [&] { shares[0][round] = job.value; });
    for (std::uint32_t s = 0; s <= kHelpers; ++s) {
      if (shares[s][round] != job.value + s) ++missing;
    }
  }
  forkJoin.stop();
  for (auto& helper : helpers) helper.join();
  CHECK(missing == 0);
}

TEST_CASE("ForkJoin without helpers runs only the leader's share") {
  ForkJoin<Job> forkJoin(0);
  int runs = 0;
  forkJoin.run({0, 0}, [&] { ++runs; });
  forkJoin.run({1, 0}, [&] { ++runs; });
  CHECK(runs == 2);
  forkJoin.stop();
}

TEST_CASE("A share whose helper has not started is done by the leader, so run() need not wait") {
  // The helpers here never call serve(): as helpers whose wake-up comes late.
  ForkJoin<Job> forkJoin(2);
  std::array<int, 2> sharesDone{};
  bool ownDone = false;
  forkJoin.run(
      {0, 7}, [&] { ownDone = true; },
      [&](const Job& job, int helper) {
        if (job.value == 7) ++sharesDone[static_cast<std::size_t>(helper)];
      });
  CHECK(ownDone);
  CHECK(sharesDone == std::array<int, 2>{1, 1});
  forkJoin.stop();
}

TEST_CASE("With helpers racing the leader for their shares each share runs exactly once") {
  constexpr int kHelpers = 2;
  constexpr std::uint32_t kRounds = 20000;
  ForkJoin<Job> forkJoin(kHelpers);
  // Per round and share, how often it ran (plain memory: run()'s return must publish it).
  std::array<std::vector<std::uint8_t>, kHelpers> runs;
  for (auto& share : runs) share.assign(kRounds, 0);
  const auto share = [&](const Job& job, int helper) {
    ++runs[static_cast<std::size_t>(helper)][job.round];
  };
  std::vector<std::thread> helpers;
  for (int h = 0; h < kHelpers; ++h) {
    helpers.emplace_back([&, h] { forkJoin.serve(h, share); });
  }
  for (std::uint32_t round = 0; round < kRounds; ++round) {
    // A leader share of varying length, so that both the leader and the helpers win some.
    volatile std::uint32_t spin = 0;
    forkJoin.run(
        {round, 0},
        [&] {
          for (std::uint32_t i = 0; i < (round % 7) * 50; ++i) spin = spin + 1;
        },
        share);
  }
  forkJoin.stop();
  for (auto& helper : helpers) helper.join();
  std::uint32_t wrong = 0;
  for (const auto& counts : runs) {
    for (const std::uint8_t count : counts) wrong += count == 1 ? 0 : 1;
  }
  CHECK(wrong == 0);
}
