#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "pipescan/record/mcap_writer.h"

namespace pipescan::app {

/// The station's journal: every message received from the tether or by backfill, appended as
/// it arrives to OUT/.pipescan-journal.mcap (an ordinary pipescan MCAP recording: topics ring,
/// status and mark, log time = when the station received it). It is what the station knows,
/// whatever happens to the station: after a crash `pipescan station --resume OUT` builds OUT
/// from it; a run whose rings arrived out of order (backfill) is built from it in order. A
/// closed chunk survives a crash of the process. Bound to one thread (the receiver's).
class JournalWriter {
 public:
  /// Creates `path` (which must not exist). Throws std::runtime_error naming it on failure.
  explicit JournalWriter(const std::filesystem::path& path);
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  /// Appends one message of `topic` ("ring", "status" or "mark"); `daemonTimeNs`: the
  /// daemon's own time of it (publish time, CLOCK_MONOTONIC of the robot). False (and error())
  /// on a write error; the journal then stays failed.
  bool write(std::string_view topic, std::string_view payload, std::int64_t daemonTimeNs);
  /// Writes the open chunk through, so a reader of the file (the map builder) sees it.
  bool flush();
  /// Closes the file properly (summary and footer). Idempotent.
  bool close();
  const std::string& error() const { return error_; }
  std::uint64_t messages() const { return messages_; }

 private:
  record::McapWriter writer_;
  std::uint16_t ringChannel_ = 0;
  std::uint16_t statusChannel_ = 0;
  std::uint16_t markChannel_ = 0;
  std::uint64_t messages_ = 0;
  std::string error_;
};

/// The journal's name inside OUT.
inline constexpr const char* kJournalFile = ".pipescan-journal.mcap";

/// What rebuildFromJournal did.
struct JournalRebuild {
  std::int64_t rings = 0;       ///< Distinct rings fed to the map, in order.
  std::int64_t duplicates = 0;  ///< Rings received twice (live and by backfill), fed once.
  std::int64_t undecodable = 0;
  bool journalComplete = false;  ///< The journal was closed properly (false after a crash).
  std::string journalProblem;    ///< What the reader found, when not complete.
};

/// Reads the journal and hands every message to `add` in the daemon's order: sessions in the
/// order they were first seen, within a session by the daemon's time (rings by sequence), each
/// ring once. Two passes over the file (an index of ~40 bytes per message, then the messages
/// in order with a seek wherever backfilled rings belong); `progress(done, total)` is called
/// as it goes. Throws InputError naming the file when it is not a journal.
JournalRebuild replayJournalInOrder(
    const std::filesystem::path& journal,
    const std::function<void(std::string_view topic, std::string_view payload)>& add,
    const std::function<void(std::int64_t done, std::int64_t total)>& progress);

}  // namespace pipescan::app
