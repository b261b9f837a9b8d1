#include "missing_rings.h"

#include <algorithm>

namespace pipescan::app {

MissingRings::Session& MissingRings::session(std::uint64_t sessionId) {
  for (auto& known : sessions_) {
    if (known.id == sessionId) return known;
  }
  sessions_.push_back({.id = sessionId, .highest = std::nullopt, .missing = {}});
  return sessions_.back();
}

void MissingRings::addMissing(Session& session, std::uint64_t first, std::uint64_t end) {
  if (first >= end) return;
  if (end - first > maxGap_) {
    lost_ += end - first;
    return;
  }
  // Only ever called above the highest sequence known, so the range is new and last.
  session.missing.emplace(first, end);
  pending_ += end - first;
}

std::uint64_t MissingRings::remove(Session& session, std::uint64_t first, std::uint64_t end) {
  std::uint64_t removed = 0;
  auto it = session.missing.upper_bound(first);
  if (it != session.missing.begin()) --it;
  while (it != session.missing.end() && it->first < end) {
    const std::uint64_t rangeFirst = it->first;
    const std::uint64_t rangeEnd = it->second;
    if (rangeEnd <= first) {
      ++it;
      continue;
    }
    it = session.missing.erase(it);
    const std::uint64_t cutFirst = std::max(rangeFirst, first);
    const std::uint64_t cutEnd = std::min(rangeEnd, end);
    removed += cutEnd - cutFirst;
    if (rangeFirst < cutFirst) session.missing.emplace(rangeFirst, cutFirst);
    if (cutEnd < rangeEnd) it = session.missing.emplace(cutEnd, rangeEnd).first;
  }
  pending_ -= removed;
  return removed;
}

bool MissingRings::plausible(std::uint64_t sessionId, std::uint64_t sequence) const {
  for (const auto& known : sessions_) {
    if (known.id == sessionId) {
      return !known.highest || sequence <= *known.highest || sequence - *known.highest <= maxGap_;
    }
  }
  return true;
}

void MissingRings::received(std::uint64_t sessionId, std::uint64_t sequence) {
  Session& known = session(sessionId);
  if (!known.highest) {
    addMissing(known, 0, sequence);
    known.highest = sequence;
  } else if (sequence > *known.highest) {
    addMissing(known, *known.highest + 1, sequence);
    known.highest = sequence;
  } else {
    remove(known, sequence, sequence + 1);
  }
}

void MissingRings::published(std::uint64_t sessionId, std::uint64_t ringsPublished) {
  if (ringsPublished == 0) return;
  Session& known = session(sessionId);
  const std::uint64_t last = ringsPublished - 1;
  if (!known.highest) {
    addMissing(known, 0, ringsPublished);
    known.highest = last;
  } else if (last > *known.highest) {
    addMissing(known, *known.highest + 1, ringsPublished);
    known.highest = last;
  }
}

void MissingRings::giveUp(const Range& range) {
  for (auto& known : sessions_) {
    if (known.id == range.sessionId) {
      lost_ += remove(known, range.first, range.first + range.count);
      return;
    }
  }
}

std::optional<MissingRings::Range> MissingRings::first(std::uint64_t maxCount) const {
  for (const auto& known : sessions_) {
    if (known.missing.empty()) continue;
    const auto& [first, end] = *known.missing.begin();
    return Range{.sessionId = known.id, .first = first, .count = std::min(end - first, maxCount)};
  }
  return std::nullopt;
}

}  // namespace pipescan::app
