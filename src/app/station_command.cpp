// `pipescan station --connect ENDPOINT --out OUT`: the surface station. A receiver thread takes
// every message off the tether into a journal and keeps the live view; the map builder (this
// thread) follows the journal into OUT (the same writer as `pipescan process`), periodically
// and at the end. `--resume OUT` completes the OUT of a station that was killed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "command_line.h"
#include "pipescan/common/input_error.h"
#include "pipescan/pipeline/stage_table.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/service/shutdown_signals.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/backfill.h"
#include "pipescan/wire/control.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"
#include "progress_line.h"
#include "ring_stream.h"
#include "station_journal.h"
#include "station_receiver.h"

namespace pipescan::app {

namespace {

constexpr const char* kUsage = R"(usage: pipescan station --connect ENDPOINT --out OUT [options]
       pipescan station --resume OUT

Receives the ring scans pipescand publishes (docs/wire.md), shows the live state, and writes OUT
as `pipescan process` does (profiles.csv, defects.csv, map.ply, summary.json, pictures,
report.html, plus marks.csv). Every message received is kept in OUT/.pipescan-journal.mcap until
OUT is complete. Rings that did not arrive (tether drop, a slow station) are asked for again on
the daemon's backfill channel, so OUT has no hole. Survives tether drops and daemon restarts.
Ends when the daemon says its source ended, on Ctrl-C / SIGTERM, or after --duration; OUT is
complete in every case (exit 0). After a crash or kill -9 of the station, --resume OUT completes
OUT from its journal.

options:
  --connect ENDPOINT   the daemon's publisher, e.g. tcp://robot:5560
  --out OUT            output directory (existing output files need --overwrite)
  --backfill ENDPOINT  the daemon's backfill channel (tether.backfill_endpoint), e.g.
                       tcp://robot:5562: rings lost on the way are fetched from its recording
  --backfill-wait-s S  when the daemon's source ends, wait at most this long for missing rings
                       (default 30)
  --start ENDPOINT     once the tether is up, send START to the daemon's control channel
                       (e.g. tcp://robot:5561): for a daemon configured to wait for the station
  --snapshot-s S       rewrite OUT's files every S seconds while scanning, 0: only at the end
                       (default 10; map.ply only at the end)
  --duration-s S       stop after S seconds (default: until the daemon's source ends)
  --link-timeout-s S   no message for this long: the link is shown as down (default 3)
  --receive-queue N    messages the tether may hold for the station (default 300, ~10 s at
                       30 fps): past it the daemon refuses them, and backfill brings them later
  --overwrite          replace the output files (and an unfinished journal) in OUT
  --resume OUT         complete the OUT of a station that was killed, from its journal
  --help               this text
)";

using Clock = std::chrono::steady_clock;

// The live view says "behind" once the newest message was older than this when it arrived.
constexpr double kBehindS = 1.0;

bool sendStart(const std::string& endpoint, std::string& message) {
  wire::ControlRequest request;
  request.command = wire::Command::Start;
  std::string reply;
  std::string error;
  if (!tether::requestControl(endpoint, wire::encodeControlRequest(request), reply,
                              std::chrono::seconds(3), error)) {
    message = error;
    return false;
  }
  const wire::ControlReply decoded = wire::decodeControlReply(reply);
  message = decoded.message;
  return decoded.ok;
}

double fusionFps(const std::optional<wire::DaemonStatus>& status) {
  if (!status) return 0.0;
  for (const auto& stage : status->stages) {
    if (stage.name == pipeline::stageName(pipeline::StageId::Fusion)) return stage.fps;
  }
  return 0.0;
}

std::string_view text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// Builds OUT from the journal in the daemon's order (after backfill, or to resume), replacing
// what the live map builder wrote.
std::unique_ptr<RingStream> rebuildInOrder(const std::filesystem::path& journal,
                                           const std::filesystem::path& out,
                                           std::optional<double> nominalDiameterMm) {
  auto stream = std::make_unique<RingStream>(out, true, nominalDiameterMm);
  std::optional<ProgressLine> progress;  // its total is known once the journal is indexed
  const JournalRebuild rebuilt = replayJournalInOrder(
      journal,
      [&](std::string_view topic, std::string_view payload) {
        try {
          stream->add(topic, payload);
        } catch (const wire::WireError&) {
          // Checked when it was received; cannot fail here unless the file was damaged.
        }
      },
      [&](std::int64_t done, std::int64_t total) {
        if (!progress) progress.emplace("station: building OUT in the daemon's order", total);
        progress->update(done, "messages");
      });
  if (progress) progress->finish();
  if (!rebuilt.journalComplete && !rebuilt.journalProblem.empty()) {
    std::fprintf(stderr, "station: journal: %s\n", rebuilt.journalProblem.c_str());
  }
  if (rebuilt.duplicates > 0) {
    std::fprintf(stderr, "station: %lld rings came twice (live and backfilled); used once\n",
                 static_cast<long long>(rebuilt.duplicates));
  }
  return stream;
}

void printSummary(const RingStream& stream, const std::string& endReason,
                  const std::filesystem::path& out, const LiveState* live) {
  const report::RunSummary& summary = stream.output()->lastSummary();
  std::printf(
      "station: %s; %lld rings (%lld valid) from %llu session(s), %llu lost on the tether, "
      "%llu dropped by the daemon",
      endReason.c_str(), static_cast<long long>(stream.rings()),
      static_cast<long long>(stream.validRings()),
      static_cast<unsigned long long>(stream.sessions()),
      static_cast<unsigned long long>(stream.ringsLost()),
      static_cast<unsigned long long>(stream.daemonDrops()));
  if (live) {
    std::printf(", %lld backfilled, %llu link drops", static_cast<long long>(live->ringsBackfilled),
                static_cast<unsigned long long>(live->linkDrops));
  }
  std::printf("\n");
  if (summary.meanDiameterMm) std::printf("mean diameter %.2f mm", *summary.meanDiameterMm);
  if (summary.maxOvalityPct) std::printf(", max ovality %.2f %%", *summary.maxOvalityPct);
  std::printf(", %zu defects, %llu marks\n", stream.output()->defects().size(),
              static_cast<unsigned long long>(stream.marks()));
  if (live && live->ringAges.count() > 0) {
    std::printf(
        "live view: ring age at arrival p50 %.1f ms, p99 %.1f ms, max %.1f ms (%llu rings)\n",
        static_cast<double>(live->ringAges.quantileNs(0.5)) * 1e-6,
        static_cast<double>(live->ringAges.quantileNs(0.99)) * 1e-6,
        static_cast<double>(live->ringAges.maxNs()) * 1e-6,
        static_cast<unsigned long long>(live->ringAges.count()));
  }
  std::printf("results in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
}

int resumeStation(const std::filesystem::path& out) {
  const auto journal = out / kJournalFile;
  if (!std::filesystem::exists(journal)) {
    throw InputError("pipescan station --resume: " + out.string() + " has no unfinished run (no " +
                     kJournalFile + "): nothing to complete");
  }
  std::optional<double> nominal;
  {
    record::McapReader reader(journal);
    record::McapMessage message;
    while (!nominal && reader.next(message)) {
      if (message.topic != wire::kStatusTopic) continue;
      try {
        const auto status = wire::decodeStatus(text(message.payload));
        if (status.nominalDiameterMm > 0.0) nominal = status.nominalDiameterMm;
      } catch (const wire::WireError&) {
      }
    }
  }
  const auto started = Clock::now();
  auto stream = rebuildInOrder(journal, out, nominal);
  stream->finish(journal.string(), std::chrono::duration<double>(Clock::now() - started).count());
  std::filesystem::remove(journal);
  printSummary(*stream, "resumed from the journal", out, nullptr);
  return stream->rings() > 0 ? 0 : 3;
}

// The map builder's place in the journal: follows the file as the receiver writes it.
class JournalFollower {
 public:
  explicit JournalFollower(const std::filesystem::path& journal) : reader_(journal) {}

  // Feeds the messages written since the last call to `stream`, for at most `budget`. A ring
  // that is not the next of its session (a backfilled one) is left for the rebuild in order.
  // Returns the messages read.
  int follow(RingStream& stream, Clock::duration budget, std::uint64_t& undecodable) {
    const auto until = Clock::now() + budget;
    int read = 0;
    record::McapMessage message;
    for (;;) {
      if (!reader_.next(message)) {
        if (!reader_.resume() || !reader_.next(message)) break;
      }
      ++read;
      const std::string_view payload = text(message.payload);
      try {
        if (message.topic == wire::kRingTopic) {
          const wire::RingMeta meta = wire::peekRingMeta(payload);
          const bool inOrder = !session_ || meta.sessionId != *session_ || meta.sequence > last_;
          const bool oldSession =
              session_ && meta.sessionId != *session_ &&
              std::find(ended_.begin(), ended_.end(), meta.sessionId) != ended_.end();
          if (!inOrder || oldSession) {
            outOfOrder_ = true;
          } else {
            if (session_ && meta.sessionId != *session_) ended_.push_back(*session_);
            session_ = meta.sessionId;
            last_ = meta.sequence;
            stream.add(message.topic, payload);
          }
        } else {
          stream.add(message.topic, payload);
        }
      } catch (const wire::WireError&) {
        ++undecodable;
      }
      if ((read & 15) == 0 && Clock::now() >= until) break;
    }
    return read;
  }
  /// A ring came out of order: the final OUT is built from the journal in order.
  bool outOfOrder() const { return outOfOrder_; }

 private:
  record::McapReader reader_;
  std::optional<std::uint64_t> session_;
  std::vector<std::uint64_t> ended_;
  std::uint64_t last_ = 0;
  bool outOfOrder_ = false;
};

std::chrono::milliseconds faultSlowdown() {
  const char* value = std::getenv("PIPESCAN_FAULT_STATION_SLOW_MS");
  if (!value || !*value) return std::chrono::milliseconds(0);
  char* end = nullptr;
  const long ms = std::strtol(value, &end, 10);
  if (*end != '\0' || ms < 0 || ms > 60000) {
    throw InputError("PIPESCAN_FAULT_STATION_SLOW_MS must be 0..60000 (ms), got '" +
                     std::string(value) + "'");
  }
  std::fprintf(stderr, "station: fault injection: %ld ms more per message received\n", ms);
  return std::chrono::milliseconds(ms);
}

}  // namespace

int runStationCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("station", arguments,
                         {"connect", "out", "start", "snapshot-s", "duration-s", "link-timeout-s",
                          "backfill", "backfill-wait-s", "receive-queue", "resume"},
                         {"overwrite", "help"});
  if (line.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  line.requirePositional(0, "no positional arguments");
  // Ctrl-C and SIGTERM are taken by the loop (sigtimedwait), never by a handler: blocked here,
  // before any thread starts (ZeroMQ's, the receiver), so they inherit the mask and no system
  // call is interrupted. The loop then ends as on any other reason and OUT is finished.
  service::ShutdownSignals signals;
  if (const auto resume = line.value("resume")) return resumeStation(*resume);

  const auto endpoint = line.value("connect");
  if (!endpoint) throw InputError("pipescan station: --connect ENDPOINT is required");
  const auto outValue = line.value("out");
  if (!outValue)
    throw InputError("pipescan station: --out OUT is required (where to write results)");
  const std::filesystem::path out = *outValue;
  const double snapshotS = line.doubleValue("snapshot-s", 10.0, 0.0, 86400.0);
  const double durationS = line.doubleValue("duration-s", 0.0, 0.0, 1e7);
  const double linkTimeoutS = line.doubleValue("link-timeout-s", 3.0, 0.1, 3600.0);
  const double backfillWaitS = line.doubleValue("backfill-wait-s", 30.0, 0.0, 3600.0);
  const auto receiveQueue = static_cast<int>(line.intValue("receive-queue", 300, 1, 100000));
  const auto startEndpoint = line.value("start");
  const bool overwrite = line.has("overwrite");

  const auto journal = out / kJournalFile;
  if (std::filesystem::exists(journal)) {
    if (!overwrite) {
      throw InputError("pipescan station: " + out.string() +
                       " holds the journal of a run that did not finish: `pipescan station "
                       "--resume " +
                       out.string() + "` completes it; --overwrite discards it");
    }
    std::filesystem::remove(journal);
  }
  auto stream = std::make_unique<RingStream>(out, overwrite);  // refuses an occupied OUT now
  ReceiverOptions receiverOptions;
  receiverOptions.endpoint = *endpoint;
  receiverOptions.backfillEndpoint = line.valueOr("backfill", "");
  receiverOptions.journal = journal;
  receiverOptions.receiveQueue = receiveQueue;
  receiverOptions.linkTimeout =
      std::chrono::milliseconds(static_cast<std::int64_t>(linkTimeoutS * 1000.0));
  receiverOptions.slowdown = faultSlowdown();
  StationReceiver receiver(receiverOptions);
  JournalFollower follower(journal);
  receiver.start();

  const auto started = Clock::now();
  auto nextSnapshot = started + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(snapshotS));
  // When both the receiver and the map builder had seen the source's end (epoch: not yet).
  Clock::time_point endedAt{};
  bool startSent = !startEndpoint;
  LiveState shown;  // what the log lines last said
  Clock::time_point nextBehindLine{};
  std::uint64_t undecodable = 0;
  ProgressLine progress("station", 0);
  std::fprintf(stderr, "station: connecting to %s%s, writing %s\n", endpoint->c_str(),
               receiverOptions.backfillEndpoint.empty()
                   ? " (no backfill: rings lost on the way stay lost)"
                   : (", backfill from " + receiverOptions.backfillEndpoint).c_str(),
               out.c_str());
  std::string endReason = "stopped";
  // An error inside the loop (a refused START, a file that cannot be written) still finishes
  // OUT from what arrived before it is reported.
  std::exception_ptr failure;
  try {
    for (;;) {
      if (const auto signal = signals.wait(std::chrono::nanoseconds(0))) {
        endReason = *signal == SIGTERM ? "stopped by SIGTERM" : "interrupted (Ctrl-C)";
        break;
      }
      const auto now = Clock::now();
      if (durationS > 0 && now - started > std::chrono::duration<double>(durationS)) {
        endReason = "duration reached";
        break;
      }
      const LiveState live = receiver.state();
      if (!live.journalError.empty()) {
        throw std::runtime_error("the journal " + journal.string() +
                                 " cannot be written: " + live.journalError);
      }
      if (live.linkUp != shown.linkUp) {
        if (live.linkUp) {
          std::fprintf(stderr, "\nstation: link up\n");
        } else {
          std::fprintf(stderr, "\nstation: link down (no message for %.1f s); waiting\n",
                       linkTimeoutS);
        }
      }
      if (live.sessions > 1 && live.sessions != shown.sessions) {
        std::fprintf(stderr, "\nstation: the daemon restarted (new session)\n");
      }
      const bool behind = live.ageS > kBehindS;
      if (behind && (shown.ageS <= kBehindS || now >= nextBehindLine)) {
        std::fprintf(stderr, "\nstation: behind by %.1f s (the station cannot keep up)\n",
                     live.ageS);
        nextBehindLine = now + std::chrono::seconds(10);  // said again while it lasts
      } else if (!behind && shown.ageS > kBehindS) {
        std::fprintf(stderr, "\nstation: caught up (data %.0f ms old)\n", live.ageS * 1e3);
      }
      if (live.refused > shown.refused && shown.refused == 0) {
        std::fprintf(stderr, "\nstation: skipped a message: %s\n", live.lastRefusal.c_str());
      }
      if (!live.backfillProblem.empty() && live.backfillProblem != shown.backfillProblem) {
        std::fprintf(stderr, "\nstation: backfill: %s\n", live.backfillProblem.c_str());
      }
      if (!startSent && live.status) {
        // The tether carries our subscription now: nothing the daemon measures will be missed.
        std::string reply;
        const bool ok = sendStart(*startEndpoint, reply);
        std::fprintf(stderr, "\nstation: START -> %s: %s\n", startEndpoint->c_str(), reply.c_str());
        if (!ok) throw std::runtime_error("the daemon refused START: " + reply);
        startSent = true;
      }
      shown = live;

      const int read = follower.follow(*stream, std::chrono::milliseconds(50), undecodable);
      if (stream->ended() && live.ended) {
        if (endedAt == Clock::time_point{}) endedAt = now;
        // Without a backfill channel nothing more will come: missing rings stay missing.
        const bool settled = !live.backfillEnabled || live.backfillPending == 0 ||
                             now - endedAt > std::chrono::duration<double>(backfillWaitS);
        if (settled && read == 0) {
          endReason = "the daemon's source ended";
          break;
        }
      } else {
        endedAt = {};
      }
      if (snapshotS > 0 && Clock::now() >= nextSnapshot && stream->rings() > 0) {
        stream->snapshot(*endpoint, std::chrono::duration<double>(Clock::now() - started).count());
        nextSnapshot = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(snapshotS));
      }
      char detail[320];
      long long defects = stream->output() ? stream->output()->lastSummary().defects : 0;
      const std::int64_t received = live.ringsLive + live.ringsBackfilled;
      std::snprintf(detail, sizeof detail,
                    "rings | %.0f mm  %.1f fps  D %.2f mm  ovality %.2f %%  defects %lld  "
                    "age %.0f ms  missing %llu  lost %llu  map %lld/%lld  link %s",
                    live.distanceMm, fusionFps(live.status), live.hasRing ? live.diameterMm : 0.0,
                    live.hasRing ? live.ovalityPct : 0.0, defects, live.ageS * 1e3,
                    static_cast<unsigned long long>(live.backfillPending),
                    static_cast<unsigned long long>(live.ringsLostForGood),
                    static_cast<long long>(stream->rings()), static_cast<long long>(received),
                    live.linkUp ? "up" : "DOWN");
      progress.update(received, detail);
      if (read == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  } catch (...) {
    failure = std::current_exception();
    endReason = "failed";
  }
  progress.finish();

  receiver.stop();  // the journal is closed: everything received is in it
  const LiveState live = receiver.state();
  follower.follow(*stream, std::chrono::hours(24), undecodable);
  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  if (follower.outOfOrder()) {
    // Backfilled rings came after their neighbours: the map is built again in order.
    const auto status = stream->lastStatus();
    std::optional<double> nominal;
    if (status && status->nominalDiameterMm > 0.0) nominal = status->nominalDiameterMm;
    stream.reset();  // first: its scratch files are the ones the rebuild writes
    stream = rebuildInOrder(journal, out, nominal);
  }
  stream->finish(*endpoint, wall);
  std::filesystem::remove(journal);
  if (failure) {
    std::fprintf(stderr, "station: OUT %s written from the %lld rings received before the error\n",
                 out.c_str(), static_cast<long long>(stream->rings()));
    std::rethrow_exception(failure);
  }
  printSummary(*stream, endReason, out, &live);
  if (live.backfillPending > 0 || live.ringsLostForGood > 0) {
    std::fprintf(
        stderr, "warning: %llu rings are missing from OUT (%s)\n",
        static_cast<unsigned long long>(live.backfillPending + live.ringsLostForGood),
        live.backfillEnabled ? "the daemon could not give them" : "no --backfill channel given");
  }
  const std::uint64_t skipped = undecodable + live.refused;
  if (skipped > 0) {
    std::fprintf(stderr, "warning: %llu messages could not be decoded and were skipped (%s)\n",
                 static_cast<unsigned long long>(skipped), live.lastRefusal.c_str());
  }
  return stream->rings() > 0 ? 0 : 3;
}

}  // namespace pipescan::app
