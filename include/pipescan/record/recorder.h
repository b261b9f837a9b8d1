#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pipescan/record/mcap_writer.h"

namespace pipescan::record {

/// Free bytes available to this process on the file system holding `directory`, or nullopt when
/// they cannot be measured. The default uses statvfs (f_bavail * f_frsize).
using FreeSpaceQuery = std::function<std::optional<std::uint64_t>(const std::filesystem::path&)>;
/// The wall clock that names files (UTC). The default is std::chrono::system_clock::now.
using WallClock = std::function<std::chrono::system_clock::time_point()>;

/// What the daemon's configuration decides about logging. Validated by the Recorder constructor.
struct RecorderOptions {
  /// false: the Recorder writes nothing and write() returns false (state().enabled == false).
  bool enabled = true;
  /// Where the files go; created (with parents) when missing.
  std::filesystem::path directory;
  /// File names are PREFIX-YYYYMMDDTHHMMSSZ-NNNN.mcap: UTC time of opening and a counter that
  /// continues after the highest one already in the directory. Letters, digits, '-', '_' only.
  std::string filePrefix = "scan";
  /// A file is closed (summary and footer) and the next one opened once it holds this many
  /// bytes (checked when a chunk is written). 0: no size limit.
  std::uint64_t rotateBytes = 1024ull * 1024 * 1024;
  /// ... or once its messages span this much log time (ns). 0: no age limit.
  std::uint64_t rotateAgeNs = 0;
  /// Logging stops before a write could take the free space of the file system below this.
  std::uint64_t minFreeBytes = 512ull * 1024 * 1024;
  /// Logging resumes (in a new file) once the free space is this much above what stopping
  /// needs, so it does not flap around the threshold.
  std::uint64_t resumeMarginBytes = 64ull * 1024 * 1024;
  /// While logging, free space is measured after every chunk; while stopped (low space or an
  /// error), at most once per this much log time (ns) of the messages offered to write().
  std::uint64_t retryIntervalNs = 1'000'000'000;
  /// Chunking and durability of each file.
  McapWriterOptions chunk;
  /// Test seams; empty means the real statvfs / system clock.
  FreeSpaceQuery freeSpace;
  WallClock wallClock;
};

/// What the status page shows about logging; a snapshot.
struct RecorderState {
  bool enabled = false;
  /// True while messages are being written; false when disabled, stopped for disk space or
  /// after an error (then stoppedReason says why).
  bool logging = false;
  std::filesystem::path currentFile;       ///< empty when no file is open
  std::uint64_t bytesWritten = 0;          ///< in all files of this Recorder, closed chunks only
  std::uint64_t messagesWritten = 0;       ///< messages accepted by write() since construction
  std::uint64_t filesWritten = 0;          ///< files closed completely (summary and footer)
  std::string stoppedReason;               ///< empty while logging
  std::optional<std::uint64_t> freeBytes;  ///< last measured free space of the directory
};

/// The daemon's logger: writes messages of registered channels into a series of MCAP files in
/// one directory, rotating by size or age, stopping before the disk gets too full and resuming
/// when space is back. Files are written under their final names (no ".part"): a file cut short
/// by a crash is an ordinary .mcap that McapReader reads up to its last complete chunk and
/// reports as truncated, so every file is found after a crash.
///
/// After construction nothing throws: failures (directory not writable, disk full, write
/// errors) stop logging and are reported in state(); write() then returns false, and opening a
/// new file is retried at most every `retryIntervalNs` of log time. No heap allocation per
/// message in steady state (files are opened, and schemas copied, only on rotation).
///
/// Threads: registerChannel, write, flush and close are bound to one thread (the recorder's);
/// state() may be called from any thread at any time.
class Recorder {
 public:
  /// Validates `options` (InputError naming the option and what is valid) and, when enabled,
  /// opens the first file; failing to open it is not an exception but a state.
  explicit Recorder(RecorderOptions options);
  /// Closes the current file properly.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Registers a channel: `topic`, its schema (`schemaName`, `schemaEncoding` e.g. "protobuf",
  /// `schemaData` e.g. a serialized FileDescriptorSet) and `messageEncoding` (e.g. "protobuf").
  /// Returns the channel id for write() (1, 2, ...; also when not logging); the channel is
  /// written into the current file and again into every file opened later.
  std::uint16_t registerChannel(std::string_view topic, std::string_view schemaName,
                                std::string_view schemaEncoding,
                                std::span<const std::uint8_t> schemaData,
                                std::string_view messageEncoding);

  /// Logs one message of `channelId` (from registerChannel) with times in ns (MCAP Timestamp:
  /// since the Unix epoch). Returns false when it was not logged (disabled, stopped, unknown
  /// channel, write error). May close a chunk, rotate the file or resume logging.
  bool write(std::uint16_t channelId, std::uint64_t logTimeNs, std::uint64_t publishTimeNs,
             std::span<const std::uint8_t> payload);

  /// Writes the open chunk through (call when messages pause so they are not held back).
  void flush();
  /// Closes the current file properly and stops logging ("closed"). Idempotent.
  void close();

  /// A snapshot for status. Thread-safe.
  RecorderState state() const;

 private:
  struct ChannelDefinition {
    std::string topic;
    std::string schemaName;
    std::string schemaEncoding;
    std::vector<std::uint8_t> schemaData;
    std::string messageEncoding;
    std::uint16_t fileChannelId = 0;  // id in the current file; 0 when not in it
    std::uint16_t fileSchemaId = 0;   // its schema's id in the current file; 0: none
  };

  bool openNextFile();
  bool addToFile(ChannelDefinition& channel);
  bool closeFile();
  void stopLogging(std::string reason);
  void afterChunk();
  bool spaceAllowsLogging(bool resuming);
  std::uint64_t reserveBytes() const;
  std::filesystem::path nextFileName();
  void publish(bool logging, std::string reason);

  RecorderOptions options_;
  McapWriter writer_;
  std::vector<ChannelDefinition> channels_;  // Recorder channel id = index + 1
  std::vector<std::uint32_t> sequences_;     // next sequence number per channel
  std::uint32_t fileCounter_ = 0;
  bool logging_ = false;
  bool closed_ = false;
  std::uint64_t lastRetryNs_ = 0;
  std::uint64_t lastLogTimeNs_ = 0;
  bool messageSeen_ = false;
  bool retried_ = false;
  std::uint64_t chunksSeen_ = 0;
  std::uint64_t closedFilesBytes_ = 0;
  std::uint64_t maxMessageBytes_ = 0;

  // Status, readable from other threads: counters as relaxed atomics (written on the hot path),
  // the rest under the mutex (written only when they change).
  std::atomic<std::uint64_t> bytesWritten_{0};
  std::atomic<std::uint64_t> messagesWritten_{0};
  std::atomic<std::uint64_t> filesWritten_{0};
  mutable std::mutex stateMutex_;
  bool stateLogging_ = false;
  std::filesystem::path stateFile_;
  std::string stateReason_;
  std::optional<std::uint64_t> stateFreeBytes_;
};

}  // namespace pipescan::record
