#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

namespace pipescan::app {

/// The rings a station has not received, per daemon session, as ranges of sequence numbers: a
/// gap between two received rings, the rings published before the station's subscription was
/// live, and those a status says were published but never came. Backfill asks for them and
/// removes what arrives; what the daemon cannot give is finally lost. Plain value type.
class MissingRings {
 public:
  /// A contiguous range of missing rings of one session.
  struct Range {
    std::uint64_t sessionId = 0;
    std::uint64_t first = 0;
    std::uint64_t count = 0;
  };

  /// `maxGap`: a gap of more rings than this is not asked for (lost at once): a sequence that
  /// jumps that far is a damaged or foreign message rather than rings to fetch, and fetching
  /// hours of rings is not what a station that connected late is for.
  explicit MissingRings(std::uint64_t maxGap = kDefaultMaxGap) : maxGap_(maxGap) {}
  /// 100 000 rings: ~55 min at 30 fps.
  static constexpr std::uint64_t kDefaultMaxGap = 100'000;

  /// False when `sequence` jumps more than `maxGap` past the highest ring known of its session:
  /// such a ring is damaged or foreign, and is refused rather than taken (no daemon skips that
  /// many). The first ring of a session is always plausible.
  bool plausible(std::uint64_t sessionId, std::uint64_t sequence) const;
  /// A ring arrived (live or by backfill).
  void received(std::uint64_t sessionId, std::uint64_t sequence);
  /// A status says the session has published `ringsPublished` rings (sequences 0 .. n-1).
  void published(std::uint64_t sessionId, std::uint64_t ringsPublished);
  /// The daemon cannot give these: they are lost for good.
  void giveUp(const Range& range);

  /// The first missing range (oldest session first, lowest sequence first), at most
  /// `maxCount` long, or nullopt when nothing is missing.
  std::optional<Range> first(std::uint64_t maxCount) const;
  /// Rings missing now (backfill may still bring them).
  std::uint64_t pending() const { return pending_; }
  /// Rings given up.
  std::uint64_t lost() const { return lost_; }

 private:
  struct Session {
    std::uint64_t id = 0;
    std::optional<std::uint64_t> highest;            // highest sequence known to exist
    std::map<std::uint64_t, std::uint64_t> missing;  // first -> end (exclusive), disjoint
  };
  Session& session(std::uint64_t sessionId);
  void addMissing(Session& session, std::uint64_t first, std::uint64_t end);
  std::uint64_t remove(Session& session, std::uint64_t first, std::uint64_t end);

  std::uint64_t maxGap_;
  std::vector<Session> sessions_;  // in order of first appearance
  std::uint64_t pending_ = 0;
  std::uint64_t lost_ = 0;
};

}  // namespace pipescan::app
