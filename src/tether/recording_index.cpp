#include "recording_index.h"

#include <algorithm>
#include <system_error>

#include "pipescan/wire/backfill.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"

namespace pipescan::tether {

namespace {

std::string_view text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

}  // namespace

RecordingIndex::RecordingIndex(std::filesystem::path directory,
                               std::filesystem::file_time_type since)
    : directory_(std::move(directory)), since_(since) {}

RecordingIndex::~RecordingIndex() = default;

void RecordingIndex::refresh() {
  std::error_code error;
  std::vector<std::filesystem::path> found;
  for (std::filesystem::directory_iterator it(directory_, error), end; !error && it != end;
       it.increment(error)) {
    if (it->path().extension() != ".mcap") continue;
    std::error_code timeError;
    const auto changed = std::filesystem::last_write_time(it->path(), timeError);
    if (timeError || changed < since_) continue;
    found.push_back(it->path());
  }
  // The recorder's names sort by time of opening (PREFIX-YYYYMMDDTHHMMSSZ-NNNN.mcap).
  std::sort(found.begin(), found.end());
  for (const auto& path : found) {
    const bool known = std::any_of(files_.begin(), files_.end(),
                                   [&](const File& file) { return file.path == path; });
    if (!known) files_.push_back({path, nullptr});
  }
  for (std::uint32_t i = 0; i < files_.size(); ++i) follow(i);
}

void RecordingIndex::follow(std::uint32_t fileIndex) {
  File& file = files_[fileIndex];
  if (!file.follower) {
    try {
      file.follower = std::make_unique<record::McapReader>(file.path);
    } catch (const std::exception&) {
      return;  // Not an MCAP file (yet): a header still being written. Retried next time.
    }
  } else if (!file.follower->report().complete) {
    file.follower->resume();  // The recorder may have written more chunks since.
  }
  record::McapMessage message;
  while (file.follower->next(message)) {
    if (message.topic != wire::kRingTopic) continue;
    try {
      const wire::RingMeta meta = wire::peekRingMeta(text(message.payload));
      add(meta.sessionId, {.sequence = meta.sequence,
                           .file = fileIndex,
                           .recordOffset = message.recordOffset,
                           .indexInRecord = message.indexInRecord});
    } catch (const wire::WireError&) {
      // A ring that does not decode cannot be served: the station counts it as lost.
    }
  }
}

void RecordingIndex::add(std::uint64_t sessionId, const Location& location) {
  auto& rings = sessions_[sessionId];
  const auto at = std::lower_bound(
      rings.begin(), rings.end(), location.sequence,
      [](const Location& entry, std::uint64_t sequence) { return entry.sequence < sequence; });
  if (at != rings.end() && at->sequence == location.sequence) return;  // already indexed
  rings.insert(at, location);  // at the end, as the recorder writes in sequence order
  ++rings_;
}

std::int64_t RecordingIndex::lastSequence(std::uint64_t sessionId) const {
  const auto it = sessions_.find(sessionId);
  if (it == sessions_.end() || it->second.empty()) return -1;
  return static_cast<std::int64_t>(it->second.back().sequence);
}

std::uint32_t RecordingIndex::fetch(std::uint64_t sessionId, std::uint64_t first,
                                    std::uint32_t count,
                                    const std::function<void(std::string_view)>& yield) {
  const auto session = sessions_.find(sessionId);
  if (session == sessions_.end()) return 0;
  const auto& rings = session->second;
  auto at = std::lower_bound(
      rings.begin(), rings.end(), first,
      [](const Location& entry, std::uint64_t sequence) { return entry.sequence < sequence; });
  std::uint32_t yielded = 0;
  // A reader of its own for fetching, so that the follower's place in the file stays (its
  // seek learns the file's channels on the way).
  std::unique_ptr<record::McapReader> reader;
  std::uint32_t readerFile = 0;
  record::McapMessage message;
  for (; at != rings.end() && at->sequence < first + count; ++at) {
    if (!reader || readerFile != at->file) {
      try {
        reader = std::make_unique<record::McapReader>(files_[at->file].path);
      } catch (const std::exception&) {
        reader.reset();
        continue;
      }
      readerFile = at->file;
    }
    if (!reader->seek(at->recordOffset)) continue;
    while (reader->next(message) && message.recordOffset == at->recordOffset) {
      if (message.indexInRecord != at->indexInRecord) continue;
      if (message.topic == wire::kRingTopic) {
        yield(text(message.payload));
        ++yielded;
      }
      break;
    }
  }
  return yielded;
}

}  // namespace pipescan::tether
