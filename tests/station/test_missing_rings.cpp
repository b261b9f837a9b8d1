#include <catch2/catch.hpp>

#include "missing_rings.h"

namespace {

using pipescan::app::MissingRings;

bool sameRange(const std::optional<MissingRings::Range>& range, std::uint64_t session,
               std::uint64_t first, std::uint64_t count) {
  return range && range->sessionId == session && range->first == first && range->count == count;
}

}  // namespace

TEST_CASE("A gap between two received rings is missing until its rings arrive") {
  MissingRings missing;
  missing.received(7, 0);
  missing.received(7, 1);
  CHECK(missing.pending() == 0);
  CHECK_FALSE(missing.first(32));
  missing.received(7, 5);  // 2, 3, 4 lost on the way
  CHECK(missing.pending() == 3);
  CHECK(sameRange(missing.first(32), 7, 2, 3));
  CHECK(sameRange(missing.first(2), 7, 2, 2));  // asked for in batches
  missing.received(7, 3);                       // backfilled out of order
  CHECK(missing.pending() == 2);
  CHECK(sameRange(missing.first(32), 7, 2, 1));
  missing.received(7, 2);
  CHECK(sameRange(missing.first(32), 7, 4, 1));
  missing.received(7, 4);
  CHECK(missing.pending() == 0);
  missing.received(7, 4);  // a duplicate changes nothing
  CHECK(missing.pending() == 0);
  CHECK(missing.lost() == 0);
}

TEST_CASE("Rings published before the station listened, and after its last ring, are missing") {
  MissingRings missing;
  missing.received(1, 40);  // the subscription was live from ring 40 on
  CHECK(sameRange(missing.first(100), 1, 0, 40));
  missing.published(1, 41);  // a status: rings 0..40 published, nothing new
  CHECK(missing.pending() == 40);
  missing.published(1, 45);  // 41..44 published but never came
  CHECK(missing.pending() == 44);
  missing.received(1, 45);
  CHECK(missing.pending() == 44);
  missing.published(1, 0);  // a session that published nothing yet says nothing
  MissingRings none;
  none.published(9, 0);
  CHECK(none.pending() == 0);
  CHECK_FALSE(none.first(1));
}

TEST_CASE("Missing rings the daemon cannot give are lost for good, and sessions go oldest first") {
  MissingRings missing;
  missing.received(1, 0);
  missing.received(1, 10);  // 1..9 missing
  missing.received(2, 3);   // the daemon restarted: 0..2 of the new session missing
  CHECK(missing.pending() == 12);
  CHECK(sameRange(missing.first(32), 1, 1, 9));
  missing.received(1, 4);
  // The recorder never had 1..9 (it was off): given up; 4 had come already.
  missing.giveUp({.sessionId = 1, .first = 1, .count = 9});
  CHECK(missing.lost() == 8);
  CHECK(missing.pending() == 3);
  CHECK(sameRange(missing.first(32), 2, 0, 3));
  missing.giveUp({.sessionId = 3, .first = 0, .count = 5});  // unknown session: nothing
  CHECK(missing.lost() == 8);
}

TEST_CASE("A gap too large to be rings worth fetching is lost at once, not asked for") {
  MissingRings missing(1000);
  missing.received(4, 0);
  CHECK(missing.plausible(4, 1000));
  CHECK_FALSE(missing.plausible(4, 1ull << 40));  // the receiver refuses such a ring ...
  CHECK(missing.plausible(5, 1ull << 40));        // ... but a new session may start anywhere
  missing.received(4, 1ull << 40);                // taken all the same: the gap is not asked for
  CHECK(missing.pending() == 0);
  CHECK(missing.lost() == (1ull << 40) - 1);
  CHECK_FALSE(missing.first(32));
  missing.received(4, (1ull << 40) + 600);  // an ordinary gap after it is still fetched
  CHECK(missing.pending() == 599);
  MissingRings late(1000);
  late.received(5, 5000);  // a station that connected after 5000 rings
  CHECK(late.pending() == 0);
  CHECK(late.lost() == 5000);
}
