// EncoderTrack: counts at a frame's timestamp interpolated between edges, in a bounded ring.
#include <catch2/catch.hpp>

#include "pipescan/hardware/encoder_track.h"

using pipescan::hardware::EncoderTrack;

TEST_CASE("encoder track interpolates between edges and holds after the last") {
  EncoderTrack track(16, 0.05);
  track.start(100);
  CHECK(track.countsAt(0).counts == 100.0);  // before any edge: the start count
  track.record(1'000, 101);
  track.record(2'000, 102);
  track.record(4'000, 103);
  CHECK(track.countsAt(500).counts == 100.0);  // before the first edge, ring not full
  CHECK(track.countsAt(1'000).counts == 101.0);
  CHECK(track.countsAt(1'500).counts == Approx(101.5));
  CHECK(track.countsAt(3'000).counts == Approx(102.5));
  CHECK(track.countsAt(9'000).counts == 103.0);  // no edge since: it holds
  CHECK(track.distanceMmAt(3'000) == Approx(102.5 * 0.05));
  CHECK(track.latestCounts() == 103);
}

TEST_CASE("encoder track interpolates backwards motion too") {
  EncoderTrack track(8, 1.0);
  track.record(0, 10);
  track.record(100, 9);
  CHECK(track.countsAt(25).counts == Approx(9.75));
}

TEST_CASE("encoder track keeps a bounded history and says when a time fell out of it") {
  EncoderTrack track(4, 1.0);
  for (int i = 1; i <= 10; ++i) track.record(i * 100, i);
  CHECK(track.size() == 4);
  CHECK(track.countsAt(750).counts == Approx(7.5));
  const auto old = track.countsAt(300);
  CHECK_FALSE(old.withinHistory);
  CHECK(old.counts == 7.0);  // the oldest kept
}

TEST_CASE("encoder track clamps an edge older than the newest") {
  EncoderTrack track(8, 1.0);
  track.record(1'000, 1);
  track.record(900, 2);
  CHECK(track.outOfOrder() == 1);
  CHECK(track.countsAt(1'000).counts == 2.0);
}
