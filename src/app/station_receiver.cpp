#include "station_receiver.h"

#include <time.h>

#include <cstdio>
#include <limits>
#include <vector>

#include "missing_rings.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/tether/backfill_client.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/backfill.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "pipescan/wire/wire_error.h"
#include "station_journal.h"

namespace pipescan::app {

namespace {

using Clock = std::chrono::steady_clock;

// Rings asked for at once: ~4 MB of 3000-point rings, so that a reply never holds the receiver
// (and with it the live stream) for long.
constexpr std::uint64_t kBackfillBatch = 32;
// A request unanswered for this long is asked again.
constexpr auto kBackfillTimeout = std::chrono::seconds(3);
// After "not in the recording yet", ask again after this long.
constexpr auto kBackfillRetryDelay = std::chrono::milliseconds(300);
// Requests unanswered in a row before the station says the daemon does not answer backfill.
constexpr int kBackfillSilenceLimit = 5;
// The journal is written through at least this often, for the map builder that follows it.
constexpr auto kJournalFlushInterval = std::chrono::milliseconds(50);

std::int64_t monotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

std::string_view view(const zmq::message_t& message) {
  return {static_cast<const char*>(message.data()), message.size()};
}

}  // namespace

struct StationReceiver::Parts {
  tether::Subscriber subscriber;
  std::unique_ptr<tether::BackfillClient> backfill;
  JournalWriter journal;
  MissingRings missing;
  wire::RingDecoder decoder;
  profile::RingScan ring;
  LiveState live;  // the receiver's own copy; published to shared_
  std::optional<std::uint64_t> sessionId;
  // The smallest (station clock - daemon stamp) of the session: the offset between the two
  // clocks plus the least transit time; a message's age is its excess over it.
  std::int64_t clockOffsetNs = std::numeric_limits<std::int64_t>::max();
  Clock::time_point lastMessage{};
  // Backfill: at most one request in flight.
  std::optional<MissingRings::Range> asked;
  Clock::time_point askedAt{};
  Clock::time_point nextAsk{};
  int unanswered = 0;
  bool backfillSilenceReported = false;

  Parts(const ReceiverOptions& options)
      : subscriber(options.endpoint, options.receiveQueue), journal(options.journal) {
    if (!options.backfillEndpoint.empty()) {
      backfill = std::make_unique<tether::BackfillClient>(options.backfillEndpoint);
    }
  }

  void observeAge(std::int64_t daemonNs, std::int64_t arrivedNs, bool isRing) {
    const std::int64_t offset = arrivedNs - daemonNs;
    if (offset < clockOffsetNs) clockOffsetNs = offset;
    const std::int64_t ageNs = offset - clockOffsetNs;
    live.ageS = static_cast<double>(ageNs) * 1e-9;
    if (isRing) live.ringAges.add(ageNs);
  }

  void startSession(std::uint64_t id) {
    if (sessionId && *sessionId == id) return;
    sessionId = id;
    ++live.sessions;
    live.status.reset();
    live.ended = false;
    clockOffsetNs = std::numeric_limits<std::int64_t>::max();
  }

  void journalWrite(std::string_view topic, std::string_view payload, std::int64_t daemonNs) {
    if (!journal.write(topic, payload, daemonNs) && live.journalError.empty()) {
      live.journalError = journal.error();
    }
    live.journalMessages = journal.messages();
  }

  // One message of the live stream.
  void onLive(const tether::TetherMessage& message) {
    const std::int64_t arrived = monotonicNs();
    const std::string_view payload = message.payloadView();
    try {
      if (message.topic == wire::kRingTopic) {
        wire::RingMeta meta;
        decoder.decode(payload, ring, meta);
        if (!missing.plausible(meta.sessionId, meta.sequence)) {
          throw wire::WireError("ring scan: sequence " + std::to_string(meta.sequence) +
                                " jumps too far past the session's last ring to be one of its "
                                "rings (damaged or from another sender)");
        }
        startSession(meta.sessionId);
        missing.received(meta.sessionId, meta.sequence);
        observeAge(meta.publishTimeNs, arrived, true);
        live.hasRing = true;
        live.ringValid = ring.valid;
        live.distanceMm = ring.distanceMm;
        if (ring.valid) {
          live.diameterMm = ring.diameterMm;
          live.ovalityPct = ring.ovalityPct;
        }
        ++live.ringsLive;
        journalWrite(message.topic, payload, meta.publishTimeNs);
      } else if (message.topic == wire::kStatusTopic) {
        wire::DaemonStatus status = wire::decodeStatus(payload);
        startSession(status.sessionId);
        missing.published(status.sessionId, status.ringsPublished);
        observeAge(status.timeNs, arrived, false);
        live.ended = status.state == "ended";
        journalWrite(message.topic, payload, status.timeNs);
        live.status = std::move(status);
      } else if (message.topic == wire::kMarkTopic) {
        const wire::PositionMark mark = wire::decodeMark(payload);
        startSession(mark.sessionId);
        journalWrite(message.topic, payload, mark.timeNs);
      }
    } catch (const wire::WireError& error) {
      ++live.refused;
      live.lastRefusal = error.what();
    }
  }

  void onBackfillReply() {
    wire::RingBackfillReply reply;
    std::vector<zmq::message_t> rings;
    try {
      if (!backfill->receive(reply, rings)) return;
    } catch (const wire::WireError& error) {
      ++live.refused;
      live.lastRefusal = error.what();
      return;
    }
    unanswered = 0;
    for (const auto& payload : rings) {
      try {
        wire::RingMeta meta = wire::peekRingMeta(view(payload));
        // Only what was asked for: a ring of another session or range is not ours to add.
        if (meta.sessionId != reply.sessionId || meta.sequence < reply.firstSequence ||
            meta.sequence >= reply.firstSequence + reply.count) {
          throw wire::WireError("backfill: a ring outside the range asked for");
        }
        // Decoded whole once, so that the journal holds only rings the map can take.
        decoder.decode(view(payload), ring, meta);
        missing.received(meta.sessionId, meta.sequence);
        ++live.ringsBackfilled;
        journalWrite(wire::kRingTopic, view(payload), meta.publishTimeNs);
      } catch (const wire::WireError& error) {
        ++live.refused;
        live.lastRefusal = error.what();
      }
    }
    const bool current =
        asked && asked->sessionId == reply.sessionId && asked->first == reply.firstSequence;
    if (current) asked.reset();
    if (reply.missing > 0) {
      live.backfillProblem = reply.problem;
      if (reply.retry) {
        nextAsk = Clock::now() + kBackfillRetryDelay;
      } else {
        // What the daemon never recorded is lost for good: rings of the range that are
        // still missing now.
        missing.giveUp(
            {.sessionId = reply.sessionId, .first = reply.firstSequence, .count = reply.count});
      }
    }
  }

  void maybeAsk() {
    const auto now = Clock::now();
    if (asked && now - askedAt > kBackfillTimeout) {
      asked.reset();
      if (++unanswered >= kBackfillSilenceLimit && !backfillSilenceReported) {
        backfillSilenceReported = true;
        live.backfillProblem =
            "the daemon's backfill channel does not answer (is --backfill the daemon's "
            "tether.backfill_endpoint?); still asking";
      }
    }
    if (asked || now < nextAsk) return;
    const auto range = missing.first(kBackfillBatch);
    if (!range) return;
    const wire::RingBackfillRequest request{.sessionId = range->sessionId,
                                            .firstSequence = range->first,
                                            .count = static_cast<std::uint32_t>(range->count)};
    if (backfill->request(request)) {
      asked = range;
      askedAt = now;
    } else {
      nextAsk = now + kBackfillRetryDelay;  // not connected yet
    }
  }
};

StationReceiver::StationReceiver(ReceiverOptions options)
    : options_(std::move(options)), parts_(std::make_unique<Parts>(options_)) {
  parts_->live.backfillEnabled = parts_->backfill != nullptr;
  shared_ = parts_->live;
}

StationReceiver::~StationReceiver() {
  stop();
}

void StationReceiver::start() {
  thread_ = std::thread([this] { run(); });
}

void StationReceiver::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (parts_) {
    parts_->journal.close();
    const std::lock_guard lock(mutex_);
    shared_ = parts_->live;
  }
}

LiveState StationReceiver::state() const {
  const std::lock_guard lock(mutex_);
  return shared_;
}

void StationReceiver::run() {
  Parts& parts = *parts_;
  tether::TetherMessage message;
  auto nextFlush = Clock::now() + kJournalFlushInterval;
  while (!stop_) {
    zmq::pollitem_t items[2] = {
        {parts.subscriber.socketHandle(), 0, ZMQ_POLLIN, 0},
        {parts.backfill ? parts.backfill->socketHandle() : nullptr, 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, parts.backfill ? 2 : 1, std::chrono::milliseconds(20));
    } catch (const zmq::error_t& error) {
      if (error.num() != EINTR) throw;
      continue;
    }
    // The live stream first: what is queued now, for up to 50 ms, so the view is never behind a
    // backlog of its own making; then one backfill reply.
    const auto drainUntil = Clock::now() + std::chrono::milliseconds(50);
    while (!stop_ && parts.subscriber.receive(message, std::chrono::milliseconds(0))) {
      parts.lastMessage = Clock::now();
      parts.live.linkUp = true;
      parts.onLive(message);
      if (options_.slowdown.count() > 0) std::this_thread::sleep_for(options_.slowdown);
      if (Clock::now() >= drainUntil) break;
    }
    if (parts.backfill) {
      if (items[1].revents & ZMQ_POLLIN) parts.onBackfillReply();
      parts.maybeAsk();
    }
    const auto now = Clock::now();
    if (parts.live.linkUp && now - parts.lastMessage > options_.linkTimeout) {
      parts.live.linkUp = false;
      ++parts.live.linkDrops;
    }
    if (now >= nextFlush) {
      if (!parts.journal.flush() && parts.live.journalError.empty()) {
        parts.live.journalError = parts.journal.error();
      }
      nextFlush = now + kJournalFlushInterval;
    }
    parts.live.backfillPending = parts.missing.pending();
    parts.live.ringsLostForGood = parts.missing.lost();
    const std::lock_guard lock(mutex_);
    shared_ = parts.live;
  }
  parts.journal.flush();
}

}  // namespace pipescan::app
