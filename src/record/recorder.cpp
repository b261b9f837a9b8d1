#include "pipescan/record/recorder.h"

#include <sys/statvfs.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <ctime>
#include <system_error>

#include "pipescan/common/input_error.h"

namespace pipescan::record {
namespace {

// Room for the MessageIndex records of a chunk and for what a new file writes before its first
// chunk (magic, Header, Channel records), beyond the chunk itself.
constexpr std::uint64_t kSlackBytes = 64 * 1024;

std::optional<std::uint64_t> statvfsFreeBytes(const std::filesystem::path& directory) {
  struct statvfs info {};
  if (::statvfs(directory.c_str(), &info) != 0) {
    return std::nullopt;
  }
  return std::uint64_t{info.f_bavail} * std::uint64_t{info.f_frsize};
}

std::string mebibytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

bool validPrefix(const std::string& prefix) {
  return !prefix.empty() && std::all_of(prefix.begin(), prefix.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_';
  });
}

// The counter of a file named PREFIX-YYYYMMDDTHHMMSSZ-NNNN.mcap, or 0 for any other name.
std::uint32_t counterOf(const std::string& name, const std::string& prefix) {
  constexpr std::size_t kStampBytes = 16;  // "YYYYMMDDTHHMMSSZ"
  const std::string suffix = ".mcap";
  if (name.size() < prefix.size() + 1 + kStampBytes + 2 + suffix.size() ||
      name.compare(0, prefix.size() + 1, prefix + "-") != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0 ||
      name[prefix.size() + 1 + kStampBytes] != '-') {
    return 0;
  }
  const char* first = name.data() + prefix.size() + 1 + kStampBytes + 1;
  const char* last = name.data() + name.size() - suffix.size();
  std::uint32_t counter = 0;
  const auto [end, error] = std::from_chars(first, last, counter);
  return error == std::errc() && end == last ? counter : 0;
}

}  // namespace

Recorder::Recorder(RecorderOptions options)
    : options_(std::move(options)), writer_(options_.chunk) {
  if (options_.enabled && options_.directory.empty()) {
    throw InputError("recorder: directory is empty; give the directory the MCAP files go to");
  }
  if (!validPrefix(options_.filePrefix)) {
    throw InputError("recorder: file prefix '" + options_.filePrefix +
                     "' is not valid; use letters, digits, '-' and '_' only (e.g. \"scan\")");
  }
  if (options_.chunk.chunkBytes == 0) {
    throw InputError("recorder: chunk bytes is 0; give the chunk size in bytes (e.g. 262144)");
  }
  if (!options_.freeSpace) {
    options_.freeSpace = statvfsFreeBytes;
  }
  if (!options_.wallClock) {
    options_.wallClock = [] { return std::chrono::system_clock::now(); };
  }
  if (!options_.enabled) {
    publish(false, "logging is disabled in the configuration");
    return;
  }
  std::error_code error;
  std::filesystem::create_directories(options_.directory, error);
  if (error) {
    stopLogging("cannot create the log directory " + options_.directory.string() + ": " +
                error.message() + "; create it writable for the service user");
    return;
  }
  for (const auto& entry : std::filesystem::directory_iterator(options_.directory, error)) {
    fileCounter_ =
        std::max(fileCounter_, counterOf(entry.path().filename().string(), options_.filePrefix));
  }
  if (spaceAllowsLogging(false)) {
    openNextFile();
  }
}

Recorder::~Recorder() {
  close();
}

void Recorder::publish(bool logging, std::string reason) {
  const std::lock_guard lock(stateMutex_);
  stateLogging_ = logging;
  stateReason_ = std::move(reason);
  stateFile_ = writer_.isOpen() ? writer_.path() : std::filesystem::path();
}

RecorderState Recorder::state() const {
  RecorderState state;
  state.enabled = options_.enabled;
  state.bytesWritten = bytesWritten_.load(std::memory_order_relaxed);
  state.messagesWritten = messagesWritten_.load(std::memory_order_relaxed);
  state.filesWritten = filesWritten_.load(std::memory_order_relaxed);
  const std::lock_guard lock(stateMutex_);
  state.logging = stateLogging_;
  state.currentFile = stateFile_;
  state.stoppedReason = stateReason_;
  state.freeBytes = stateFreeBytes_;
  return state;
}

std::filesystem::path Recorder::nextFileName() {
  const std::time_t now = std::chrono::system_clock::to_time_t(options_.wallClock());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  char counter[16];
  std::snprintf(counter, sizeof counter, "%04u", ++fileCounter_);
  return options_.directory / (options_.filePrefix + "-" + stamp + "-" + counter + ".mcap");
}

bool Recorder::addToFile(ChannelDefinition& channel) {
  channel.fileSchemaId = 0;
  const bool hasSchema =
      !channel.schemaEncoding.empty() || !channel.schemaData.empty() || !channel.schemaName.empty();
  if (hasSchema) {
    // Channels sharing a schema share its record in the file.
    for (const ChannelDefinition& other : channels_) {
      if (&other != &channel && other.fileSchemaId != 0 && other.schemaName == channel.schemaName &&
          other.schemaEncoding == channel.schemaEncoding &&
          other.schemaData == channel.schemaData) {
        channel.fileSchemaId = other.fileSchemaId;
        break;
      }
    }
    if (channel.fileSchemaId == 0) {
      channel.fileSchemaId =
          writer_.addSchema(channel.schemaName, channel.schemaEncoding, channel.schemaData);
      if (channel.fileSchemaId == 0) {
        return false;
      }
    }
  }
  channel.fileChannelId =
      writer_.addChannel(channel.fileSchemaId, channel.topic, channel.messageEncoding);
  return channel.fileChannelId != 0;
}

bool Recorder::openNextFile() {
  if (!writer_.open(nextFileName())) {
    stopLogging(writer_.error());
    return false;
  }
  for (ChannelDefinition& channel : channels_) {
    if (!addToFile(channel)) {
      stopLogging(writer_.error());
      return false;
    }
  }
  chunksSeen_ = 0;
  logging_ = true;
  bytesWritten_.store(closedFilesBytes_ + writer_.fileBytes(), std::memory_order_relaxed);
  publish(true, "");
  return true;
}

bool Recorder::closeFile() {
  if (!writer_.isOpen()) {
    return true;
  }
  const bool ok = writer_.close();
  closedFilesBytes_ += writer_.fileBytes();
  bytesWritten_.store(closedFilesBytes_, std::memory_order_relaxed);
  if (ok) {
    filesWritten_.fetch_add(1, std::memory_order_relaxed);
  }
  for (ChannelDefinition& channel : channels_) {
    channel.fileChannelId = 0;
    channel.fileSchemaId = 0;
  }
  return ok;
}

void Recorder::stopLogging(std::string reason) {
  if (!closeFile() && !writer_.error().empty()) {
    reason += "; closing " + writer_.path().string() + " failed too: " + writer_.error();
  }
  logging_ = false;
  retried_ = messageSeen_;  // before the first message, its write() retries at once
  lastRetryNs_ = lastLogTimeNs_;
  publish(false, std::move(reason));
}

std::uint64_t Recorder::reserveBytes() const {
  std::uint64_t bytes = options_.chunk.chunkBytes + maxMessageBytes_ + kSlackBytes;
  if (writer_.isOpen()) {
    bytes += writer_.closingBytesBound();
  } else {
    for (const ChannelDefinition& channel : channels_) {
      bytes += 2 * (channel.schemaData.size() + channel.topic.size() + channel.schemaName.size() +
                    64);  // a new file's definitions, in the data section and the summary
    }
  }
  return bytes;
}

bool Recorder::spaceAllowsLogging(bool resuming) {
  const std::optional<std::uint64_t> freeBytes = options_.freeSpace(options_.directory);
  {
    const std::lock_guard lock(stateMutex_);
    stateFreeBytes_ = freeBytes;
  }
  if (!freeBytes) {
    return true;  // unmeasurable (e.g. statvfs unsupported): write errors will still stop us
  }
  const std::uint64_t stopBelow = options_.minFreeBytes + reserveBytes();
  const std::uint64_t resumeAbove = stopBelow + options_.resumeMarginBytes;
  if (*freeBytes >= (resuming ? resumeAbove : stopBelow)) {
    return true;
  }
  stopLogging("low disk space on " + options_.directory.string() + ": " +
              std::to_string(*freeBytes) + " bytes free (" + mebibytes(*freeBytes) +
              "), logging needs " + std::to_string(stopBelow) + " (minFreeBytes " +
              std::to_string(options_.minFreeBytes) + " + " +
              std::to_string(stopBelow - options_.minFreeBytes) +
              " for the next chunk and the file's summary); it resumes in a new file above " +
              std::to_string(resumeAbove) + " bytes free; free space on the disk");
  return false;
}

void Recorder::afterChunk() {
  chunksSeen_ = writer_.chunkCount();
  bytesWritten_.store(closedFilesBytes_ + writer_.fileBytes(), std::memory_order_relaxed);
  if (!spaceAllowsLogging(false)) {
    return;
  }
  if (options_.rotateBytes > 0 && writer_.fileBytes() >= options_.rotateBytes) {
    if (!closeFile()) {
      stopLogging(writer_.error());
      return;
    }
    openNextFile();
  }
}

std::uint16_t Recorder::registerChannel(std::string_view topic, std::string_view schemaName,
                                        std::string_view schemaEncoding,
                                        std::span<const std::uint8_t> schemaData,
                                        std::string_view messageEncoding) {
  ChannelDefinition channel;
  channel.topic = topic;
  channel.schemaName = schemaName;
  channel.schemaEncoding = schemaEncoding;
  channel.schemaData.assign(schemaData.begin(), schemaData.end());
  channel.messageEncoding = messageEncoding;
  channels_.push_back(std::move(channel));
  sequences_.push_back(0);
  if (logging_ && writer_.isOpen() && !addToFile(channels_.back())) {
    stopLogging(writer_.error());
  }
  return static_cast<std::uint16_t>(channels_.size());
}

bool Recorder::write(std::uint16_t channelId, std::uint64_t logTimeNs, std::uint64_t publishTimeNs,
                     std::span<const std::uint8_t> payload) {
  if (!options_.enabled || closed_ || channelId == 0 || channelId > channels_.size()) {
    return false;
  }
  lastLogTimeNs_ = logTimeNs;
  messageSeen_ = true;
  if (!logging_) {
    // Retry at most once per retryIntervalNs of log time (a clock stepping back retries too).
    if (retried_ && logTimeNs >= lastRetryNs_ &&
        logTimeNs - lastRetryNs_ < options_.retryIntervalNs) {
      return false;
    }
    retried_ = true;
    lastRetryNs_ = logTimeNs;
    if (!spaceAllowsLogging(true) || !openNextFile()) {
      return false;
    }
  }
  if (options_.rotateAgeNs > 0 && writer_.messageCount() > 0 &&
      logTimeNs >= writer_.firstLogTimeNs() &&
      logTimeNs - writer_.firstLogTimeNs() >= options_.rotateAgeNs) {
    if (!closeFile()) {
      stopLogging(writer_.error());
      return false;
    }
    if (!openNextFile()) {
      return false;
    }
  }
  ChannelDefinition& channel = channels_[channelId - 1u];
  if (!writer_.write(channel.fileChannelId, sequences_[channelId - 1u]++, logTimeNs, publishTimeNs,
                     payload)) {
    stopLogging(writer_.error());
    return false;
  }
  messagesWritten_.fetch_add(1, std::memory_order_relaxed);
  maxMessageBytes_ = std::max<std::uint64_t>(maxMessageBytes_, payload.size());
  if (writer_.chunkCount() != chunksSeen_) {
    afterChunk();
  }
  return true;
}

void Recorder::flush() {
  if (!logging_ || !writer_.isOpen()) {
    return;
  }
  if (!writer_.flush()) {
    stopLogging(writer_.error());
    return;
  }
  if (writer_.chunkCount() != chunksSeen_) {
    afterChunk();
  }
}

void Recorder::close() {
  if (closed_) {
    return;
  }
  closed_ = true;
  const bool ok = closeFile();
  logging_ = false;
  publish(false,
          ok ? "closed" : "closing " + writer_.path().string() + " failed: " + writer_.error());
}

}  // namespace pipescan::record
