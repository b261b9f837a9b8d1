#include <catch2/catch.hpp>

#include "pipescan/pipeline/sequence_gaps.h"

using pipescan::pipeline::SequenceGaps;

TEST_CASE("SequenceGaps counts skipped numbers and restarts") {
  SequenceGaps gaps;
  CHECK(gaps.observe(5) == 0);  // The first number sets the start, whatever it is.
  CHECK(gaps.observe(6) == 0);
  CHECK(gaps.observe(9) == 2);
  CHECK(gaps.missed() == 2);
  CHECK(gaps.observe(0) == 0);  // The producer restarted.
  CHECK(gaps.restarts() == 1);
  CHECK(gaps.observe(2) == 1);
  CHECK(gaps.received() == 5);
  CHECK(gaps.missed() == 3);
  CHECK(gaps.last() == 2);
}
