// `pipescan station --connect ENDPOINT --out OUT`: the surface station. Subscribes to the
// daemon's tether, builds the map as ring scans arrive and writes OUT (the same writer as
// `pipescan process`) periodically and at the end.
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/common/input_error.h"
#include "pipescan/service/shutdown_signals.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/control.h"
#include "pipescan/wire/wire_error.h"
#include "progress_line.h"
#include "ring_stream.h"

namespace pipescan::app {

namespace {

constexpr const char* kUsage = R"(usage: pipescan station --connect ENDPOINT --out OUT [options]

Receives the ring scans pipescand publishes (docs/wire.md), shows progress, and writes OUT as
`pipescan process` does (profiles.csv, defects.csv, map.ply, summary.json, pictures, report.html,
plus marks.csv). Survives tether drops and daemon restarts (ZeroMQ reconnects; lost rings and
restarts are counted). Ends when the daemon says its source ended, on Ctrl-C / SIGTERM, or after
--duration; OUT is complete in every case.

options:
  --connect ENDPOINT   the daemon's publisher, e.g. tcp://robot:5560
  --out OUT            output directory (existing output files need --overwrite)
  --start ENDPOINT     once the tether is up, send START to the daemon's control channel
                       (e.g. tcp://robot:5561): for a daemon configured to wait for the station
  --snapshot-s S       rewrite OUT's files every S seconds while scanning, 0: only at the end
                       (default 10; map.ply only at the end)
  --duration-s S       stop after S seconds (default: until the daemon's source ends)
  --link-timeout-s S   no message for this long: the link is shown as down (default 3)
  --overwrite          replace the output files of an earlier run in OUT
  --help               this text
)";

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

}  // namespace

int runStationCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("station", arguments,
                         {"connect", "out", "start", "snapshot-s", "duration-s", "link-timeout-s"},
                         {"overwrite", "help"});
  if (line.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  line.requirePositional(0, "no positional arguments");
  const auto endpoint = line.value("connect");
  if (!endpoint) throw InputError("pipescan station: --connect ENDPOINT is required");
  const auto out = line.value("out");
  if (!out) throw InputError("pipescan station: --out OUT is required (where to write results)");
  const double snapshotS = line.doubleValue("snapshot-s", 10.0, 0.0, 86400.0);
  const double durationS = line.doubleValue("duration-s", 0.0, 0.0, 1e7);
  const double linkTimeoutS = line.doubleValue("link-timeout-s", 3.0, 0.1, 3600.0);
  const auto startEndpoint = line.value("start");

  // Ctrl-C and SIGTERM are taken by the loop (sigtimedwait), never by a handler: blocked here,
  // before ZeroMQ starts its threads, so they inherit the mask and no system call of ours or
  // theirs is interrupted. The loop then ends as on any other reason and OUT is finished.
  service::ShutdownSignals signals;
  RingStream stream(*out, line.has("overwrite"));
  tether::Subscriber subscriber(*endpoint);

  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  auto lastMessage = Clock::time_point{};
  auto nextSnapshot = started + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(snapshotS));
  bool linkUp = false;
  bool startSent = !startEndpoint;
  std::uint64_t linkDrops = 0;
  std::uint64_t undecodable = 0;
  std::uint64_t sessionsSeen = 0;
  ProgressLine progress("station", 0);
  tether::TetherMessage message;
  std::fprintf(stderr, "station: connecting to %s, writing %s\n", endpoint->c_str(), out->c_str());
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
      if (subscriber.receive(message, std::chrono::milliseconds(100))) {
        lastMessage = Clock::now();
        if (!linkUp) {
          linkUp = true;
          std::fprintf(stderr, "\nstation: link up\n");
        }
        try {
          stream.add(message.topic, message.payloadView());
        } catch (const wire::WireError& error) {
          if (undecodable++ == 0)
            std::fprintf(stderr, "\nstation: skipped a message: %s\n", error.what());
        }
        if (stream.sessions() != sessionsSeen) {
          if (sessionsSeen > 0)
            std::fprintf(stderr, "\nstation: the daemon restarted (new session)\n");
          sessionsSeen = stream.sessions();
        }
        if (!startSent && message.topic == "status") {
          // The tether carries our subscription now: nothing the daemon measures will be missed.
          std::string reply;
          const bool ok = sendStart(*startEndpoint, reply);
          std::fprintf(stderr, "\nstation: START -> %s: %s\n", startEndpoint->c_str(),
                       reply.c_str());
          if (!ok) throw std::runtime_error("the daemon refused START: " + reply);
          startSent = true;
        }
        if (stream.ended()) {
          endReason = "the daemon's source ended";
          break;
        }
      }
      if (linkUp && Clock::now() - lastMessage > std::chrono::duration<double>(linkTimeoutS)) {
        linkUp = false;
        ++linkDrops;
        std::fprintf(stderr, "\nstation: link down (no message for %.1f s); waiting\n",
                     linkTimeoutS);
      }
      if (snapshotS > 0 && Clock::now() >= nextSnapshot && stream.rings() > 0) {
        stream.snapshot(*endpoint, std::chrono::duration<double>(Clock::now() - started).count());
        nextSnapshot = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(snapshotS));
      }
      char detail[240];
      const auto& ring = stream.lastRing();
      const auto& status = stream.lastStatus();
      const double fps = [&] {
        if (!status) return 0.0;
        for (const auto& stage : status->stages) {
          if (stage.name == "fusion") return stage.fps;
        }
        return 0.0;
      }();
      long long defects = 0;
      if (stream.output()) defects = stream.output()->lastSummary().defects;
      std::snprintf(
          detail, sizeof detail,
          "rings | %.0f mm  %.1f fps  D %.2f mm  ovality %.2f %%  defects %lld  lost %llu  "
          "drops %llu  link %s",
          ring.distanceMm, fps, ring.valid ? ring.diameterMm : 0.0,
          ring.valid ? ring.ovalityPct : 0.0, defects,
          static_cast<unsigned long long>(stream.ringsLost()),
          static_cast<unsigned long long>(stream.daemonDrops()), linkUp ? "up" : "DOWN");
      progress.update(stream.rings(), detail);
    }
  } catch (...) {
    failure = std::current_exception();
    endReason = "failed";
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  stream.finish(*endpoint, wall);
  if (failure) {
    std::fprintf(stderr, "station: OUT %s written from the %lld rings received before the error\n",
                 out->c_str(), static_cast<long long>(stream.rings()));
    std::rethrow_exception(failure);
  }
  const report::RunSummary& summary = stream.output()->lastSummary();
  std::printf(
      "station: %s; %lld rings (%lld valid) from %llu session(s), %llu lost on the tether, "
      "%llu dropped by the daemon, %llu link drops\n",
      endReason.c_str(), static_cast<long long>(stream.rings()),
      static_cast<long long>(stream.validRings()),
      static_cast<unsigned long long>(stream.sessions()),
      static_cast<unsigned long long>(stream.ringsLost()),
      static_cast<unsigned long long>(stream.daemonDrops()),
      static_cast<unsigned long long>(linkDrops));
  if (summary.meanDiameterMm) std::printf("mean diameter %.2f mm", *summary.meanDiameterMm);
  if (summary.maxOvalityPct) std::printf(", max ovality %.2f %%", *summary.maxOvalityPct);
  std::printf(", %zu defects, %llu marks\n", stream.output()->defects().size(),
              static_cast<unsigned long long>(stream.marks()));
  std::printf("results in %s (report: %s/report.html)\n", out->c_str(), out->c_str());
  if (undecodable > 0) {
    std::fprintf(stderr, "warning: %llu messages could not be decoded and were skipped\n",
                 static_cast<unsigned long long>(undecodable));
  }
  return stream.rings() > 0 ? 0 : 3;
}

}  // namespace pipescan::app
