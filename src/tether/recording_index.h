#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pipescan/record/mcap_reader.h"

namespace pipescan::tether {

/// Where each recorded ring is, by session and sequence, in the MCAP files of one recorder
/// directory: the daemon's recording read back while it is being written (the open file is
/// followed like `tail -f`; a chunk is seen once the recorder has written it through). Built
/// for the backfill server; internal to src/tether. Bound to one thread.
class RecordingIndex {
 public:
  /// `directory`: the recorder's; files whose last change is older than `since` are left out
  /// (another day's runs). Nothing is read until refresh().
  RecordingIndex(std::filesystem::path directory, std::filesystem::file_time_type since);
  ~RecordingIndex();

  /// Reads what was added to the directory since the last call: new files, new chunks of the
  /// files being written. Damaged chunks are skipped (McapReader). Never throws for a file's
  /// content; a file that cannot be opened is retried at the next call.
  void refresh();

  /// Calls `yield` with each recorded ring payload of `sessionId` whose sequence is in
  /// [first, first + count), in sequence order, and returns how many it yielded. The payload
  /// view is valid during the call only.
  std::uint32_t fetch(std::uint64_t sessionId, std::uint64_t first, std::uint32_t count,
                      const std::function<void(std::string_view payload)>& yield);

  /// Rings indexed so far, over all sessions.
  std::size_t rings() const { return rings_; }
  /// The highest sequence indexed for `sessionId`, or -1 when none.
  std::int64_t lastSequence(std::uint64_t sessionId) const;

 private:
  struct Location {
    std::uint64_t sequence = 0;
    std::uint32_t file = 0;  // index into files_
    std::uint64_t recordOffset = 0;
    std::uint32_t indexInRecord = 0;
  };
  struct File {
    std::filesystem::path path;
    std::unique_ptr<record::McapReader> follower;  // reads on as the file grows
  };
  void follow(std::uint32_t fileIndex);
  void add(std::uint64_t sessionId, const Location& location);

  std::filesystem::path directory_;
  std::filesystem::file_time_type since_;
  std::vector<File> files_;
  std::map<std::uint64_t, std::vector<Location>> sessions_;  // sorted by sequence
  std::size_t rings_ = 0;
};

}  // namespace pipescan::tether
