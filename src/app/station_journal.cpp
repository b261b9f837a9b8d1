#include "station_journal.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <span>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "pipescan/common/input_error.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/wire/backfill.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/schema.h"
#include "pipescan/wire/wire_error.h"

namespace pipescan::app {

namespace {

std::span<const std::uint8_t> bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

std::string_view text(std::span<const std::uint8_t> data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

std::uint64_t unixNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

record::McapWriterOptions journalOptions() {
  record::McapWriterOptions options;
  // The map builder follows the file: chunks written through within 100 ms of arrival. A
  // crash of the station keeps every closed chunk; syncing each to the disk would only guard
  // against a power loss of the station's computer, at a cost on every chunk.
  options.chunkMaxAgeNs = 100'000'000;
  options.syncEveryChunk = false;
  options.library = "pipescan station journal";
  return options;
}

// Where one journal message belongs in the daemon's order, and where it is in the file.
struct Entry {
  std::uint32_t session = 0;  // ordinal of first appearance
  bool ring = false;
  std::uint64_t ringSequence = 0;
  std::int64_t daemonTimeNs = 0;
  std::uint64_t fileOrder = 0;
  std::uint64_t recordOffset = 0;
  std::uint32_t indexInRecord = 0;
};

struct Key {
  std::uint64_t sessionId = 0;
  std::int64_t daemonTimeNs = 0;
  std::optional<std::uint64_t> ringSequence;
};

std::optional<Key> keyOf(std::string_view topic, std::string_view payload) {
  if (topic == wire::kRingTopic) {
    const wire::RingMeta meta = wire::peekRingMeta(payload);
    return Key{meta.sessionId, meta.publishTimeNs, meta.sequence};
  }
  if (topic == wire::kStatusTopic) {
    const wire::DaemonStatus status = wire::decodeStatus(payload);
    return Key{status.sessionId, status.timeNs, std::nullopt};
  }
  if (topic == wire::kMarkTopic) {
    const wire::PositionMark mark = wire::decodeMark(payload);
    return Key{mark.sessionId, mark.timeNs, std::nullopt};
  }
  return std::nullopt;
}

}  // namespace

JournalWriter::JournalWriter(const std::filesystem::path& path) : writer_(journalOptions()) {
  if (!writer_.open(path)) {
    throw std::runtime_error("cannot create the station's journal " + path.string() + ": " +
                             writer_.error());
  }
  const std::string schema = wire::schemaFileDescriptorSet();
  const auto channel = [&](std::string_view topic, std::string_view schemaName) {
    const std::uint16_t schemaId =
        writer_.addSchema(schemaName, wire::kMcapSchemaEncoding, bytes(schema));
    return writer_.addChannel(schemaId, topic, wire::kMcapMessageEncoding);
  };
  ringChannel_ = channel(wire::kRingTopic, wire::kRingSchemaName);
  statusChannel_ = channel(wire::kStatusTopic, wire::kStatusSchemaName);
  markChannel_ = channel(wire::kMarkTopic, wire::kMarkSchemaName);
  if (ringChannel_ == 0 || statusChannel_ == 0 || markChannel_ == 0) {
    throw std::runtime_error("cannot write the station's journal " + path.string() + ": " +
                             writer_.error());
  }
}

JournalWriter::~JournalWriter() {
  close();
}

bool JournalWriter::write(std::string_view topic, std::string_view payload,
                          std::int64_t daemonTimeNs) {
  const std::uint16_t channel = topic == wire::kRingTopic     ? ringChannel_
                                : topic == wire::kStatusTopic ? statusChannel_
                                : topic == wire::kMarkTopic   ? markChannel_
                                                              : 0;
  if (channel == 0) return false;
  if (!writer_.write(channel, static_cast<std::uint32_t>(messages_), unixNs(),
                     static_cast<std::uint64_t>(std::max<std::int64_t>(daemonTimeNs, 0)),
                     bytes(payload))) {
    error_ = writer_.error();
    return false;
  }
  ++messages_;
  return true;
}

bool JournalWriter::flush() {
  if (writer_.flush()) return true;
  error_ = writer_.error();
  return false;
}

bool JournalWriter::close() {
  if (writer_.close()) return true;
  error_ = writer_.error();
  return false;
}

JournalRebuild replayJournalInOrder(
    const std::filesystem::path& journal,
    const std::function<void(std::string_view topic, std::string_view payload)>& add,
    const std::function<void(std::int64_t done, std::int64_t total)>& progress) {
  JournalRebuild result;
  record::McapReader reader(journal);
  if (reader.profile() != "pipescan") {
    throw InputError(journal.string() + ": not a pipescan journal (MCAP profile '" +
                     reader.profile() + "')");
  }

  // Pass 1: where every message belongs.
  std::vector<Entry> entries;
  std::unordered_map<std::uint64_t, std::uint32_t> sessionOrdinals;
  record::McapMessage message;
  std::uint64_t fileOrder = 0;
  while (reader.next(message)) {
    const std::uint64_t order = fileOrder++;
    std::optional<Key> key;
    try {
      key = keyOf(message.topic, text(message.payload));
    } catch (const wire::WireError&) {
      ++result.undecodable;
      continue;
    }
    if (!key) continue;
    const auto [session, added] = sessionOrdinals.try_emplace(
        key->sessionId, static_cast<std::uint32_t>(sessionOrdinals.size()));
    entries.push_back({.session = session->second,
                       .ring = key->ringSequence.has_value(),
                       .ringSequence = key->ringSequence.value_or(0),
                       .daemonTimeNs = key->daemonTimeNs,
                       .fileOrder = order,
                       .recordOffset = message.recordOffset,
                       .indexInRecord = message.indexInRecord});
  }
  result.journalComplete = reader.report().complete;
  result.journalProblem = reader.report().problem;

  // The daemon's order: its publish thread stamps rings, statuses and marks from one clock,
  // and a backfilled ring carries its original stamp. A ring received twice (live and by
  // backfill: the same bytes, recorded once by the daemon) is fed once.
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.session != b.session) return a.session < b.session;
    if (a.daemonTimeNs != b.daemonTimeNs) return a.daemonTimeNs < b.daemonTimeNs;
    if (a.ring != b.ring) return a.ring;
    return a.ringSequence < b.ringSequence;
  });
  std::vector<Entry> ordered;
  ordered.reserve(entries.size());
  for (const Entry& entry : entries) {
    const bool duplicate = entry.ring && !ordered.empty() && ordered.back().ring &&
                           ordered.back().session == entry.session &&
                           ordered.back().ringSequence == entry.ringSequence;
    if (duplicate) {
      ++result.duplicates;
      continue;
    }
    ordered.push_back(entry);
  }

  // Pass 2: the messages in that order. Where the order follows the file, read on; elsewhere
  // (a backfilled ring, the message after it) seek to its chunk.
  std::optional<std::uint64_t> lastRead;
  const auto total = static_cast<std::int64_t>(ordered.size());
  std::int64_t done = 0;
  for (const Entry& entry : ordered) {
    bool found = false;
    if (lastRead && entry.fileOrder == *lastRead + 1) {
      found = reader.next(message);
    } else if (reader.seek(entry.recordOffset)) {
      while (reader.next(message)) {
        if (message.recordOffset != entry.recordOffset) break;
        if (message.indexInRecord == entry.indexInRecord) {
          found = true;
          break;
        }
      }
    }
    if (!found || message.recordOffset != entry.recordOffset ||
        message.indexInRecord != entry.indexInRecord) {
      throw std::runtime_error(journal.string() +
                               ": changed while it was read back (a message moved); is another "
                               "station writing into this OUT?");
    }
    lastRead = entry.fileOrder;
    add(message.topic, text(message.payload));
    if (entry.ring) ++result.rings;
    if (++done % 64 == 0 || done == total) progress(done, total);
  }
  return result;
}

}  // namespace pipescan::app
