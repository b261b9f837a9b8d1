#include "daemon.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "pipescan/common/input_error.h"
#include "pipescan/common/log.h"
#include "pipescan/common/monotonic_clock.h"
#include "pipescan/daemon/options_from_config.h"
#include "pipescan/pipeline/pipeline.h"
#include "pipescan/pipeline/stage_table.h"
#include "pipescan/pipeline/tether_sink.h"
#include "pipescan/record/recorder.h"
#include "pipescan/service/service_notifier.h"
#include "pipescan/service/shutdown_signals.h"
#include "pipescan/service/stage_supervisor.h"
#include "pipescan/service/stall_injector.h"
#include "pipescan/tether/backfill_server.h"
#include "pipescan/tether/control_server.h"
#include "pipescan/tether/publisher.h"
#include "pipescan/wire/control.h"
#include "pipescan/wire/wire_error.h"

namespace pipescan::daemon {

namespace {

// PIPESCAN_FAULT_TETHER_OUTAGE=START@DURATION (seconds after start; tests only): nothing goes on
// the tether for DURATION seconds from START on, as in a tether outage; the recorder still gets
// everything, so a station can backfill it.
constexpr const char* kOutageVariable = "PIPESCAN_FAULT_TETHER_OUTAGE";

void armTetherOutage(pipeline::TetherSinkOptions& options) {
  const char* value = std::getenv(kOutageVariable);
  if (!value || !*value) return;
  const std::string text = value;
  const auto at = text.find('@');
  char* end = nullptr;
  const double startS = at == std::string::npos ? -1.0 : std::strtod(text.c_str(), &end);
  const bool startOk = at != std::string::npos && end == text.c_str() + at && startS >= 0.0;
  const double durationS = startOk ? std::strtod(text.c_str() + at + 1, &end) : -1.0;
  if (!startOk || *end != '\0' || !(durationS > 0.0) || startS > 1e6 || durationS > 1e6) {
    throw InputError(std::string(kOutageVariable) + " must be START@DURATION in seconds (e.g. " +
                     "\"2@5\"), got \"" + text + "\"");
  }
  options.tetherOutageStartNs = options.startNs + static_cast<std::int64_t>(startS * 1e9);
  options.tetherOutageEndNs =
      options.tetherOutageStartNs + static_cast<std::int64_t>(durationS * 1e9);
  PIPESCAN_LOG(Service, Notice, "fault injection armed: %s=%s", kOutageVariable, text.c_str());
}

// After a finite source (sim, replay) ends, stations may still be fetching the rings they
// missed: the daemon answers while they ask (a request in the last 2 s), at most this long,
// and keeps publishing its final status so that a station that lost the first one learns it.
constexpr auto kBackfillLinger = std::chrono::seconds(60);
constexpr auto kBackfillQuiet = std::chrono::seconds(2);

void lingerForBackfill(const tether::BackfillServer& backfill, pipeline::TetherSink& sink,
                       tether::ControlServer* control, service::ShutdownSignals& signals) {
  const auto ended = std::chrono::steady_clock::now();
  bool said = false;
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    const auto quietSince = std::max(ended, backfill.lastRequest());
    if (now - quietSince >= kBackfillQuiet || now - ended >= kBackfillLinger) break;
    if (!said && backfill.lastRequest() > ended) {
      PIPESCAN_LOG(Tether, Info, "backfill: a station is still fetching rings; waiting for it");
      said = true;
    }
    if (control) {
      control->poll(50);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    sink.tick();  // the final status again, once per status period
    if (signals.wait(std::chrono::nanoseconds(0))) break;
  }
}

// The stall injector as the pipeline's per-item hook (PIPESCAN_FAULT_STALL, tests only).
void stallHook(const char* stage, void* context) {
  static_cast<service::StallInjector*>(context)->maybeStall(stage);
}

std::string controlReply(const std::string& bytes, pipeline::Pipeline& pipe,
                         pipeline::TetherSink& sink, bool& measuring) {
  wire::ControlReply reply;
  try {
    const wire::ControlRequest request = wire::decodeControlRequest(bytes);
    if (const auto problem = wire::validateControlRequest(request)) {
      reply.ok = false;
      reply.message = *problem;
    } else {
      reply.ok = true;
      switch (request.command) {
        case wire::Command::Start:
          pipe.setMeasuring(true);
          measuring = true;
          sink.setState("scanning");
          reply.message = "scanning";
          break;
        case wire::Command::Stop:
          pipe.setMeasuring(false);
          measuring = false;
          sink.setState("paused");
          reply.message = "paused: send START to resume";
          break;
        case wire::Command::Mark:
          reply.markDistanceMm = sink.queueMark(request.label);
          reply.message = "marked '" + request.label + "'";
          break;
        case wire::Command::Status:
        case wire::Command::Unspecified:
          reply.message = "status";
          break;
      }
      PIPESCAN_LOG(Tether, Info, "control: %s: %s", wire::commandName(request.command).c_str(),
                   reply.message.c_str());
    }
  } catch (const wire::WireError& error) {
    reply.ok = false;
    reply.message = std::string("request refused: ") + error.what();
  }
  // A bad request is the station's problem, answered to it: logged for debugging only, so
  // that a misbehaving peer cannot flood the journal.
  if (!reply.ok) PIPESCAN_LOG(Tether, Debug, "control: refused: %s", reply.message.c_str());
  reply.status = sink.latestStatus();
  return wire::encodeControlReply(reply);
}

std::string statusLine(const wire::DaemonStatus& status) {
  char text[200];
  double fps = 0.0;
  for (const auto& stage : status.stages) {
    if (stage.name == pipeline::stageName(pipeline::StageId::Fusion)) fps = stage.fps;
  }
  std::uint64_t drops = status.publishDropped;
  for (const auto& stage : status.stages) drops += stage.dropped;
  std::snprintf(text, sizeof text, "%s: %.0f mm, %.1f fps, D %.2f mm, ovality %.2f %%, drops %llu",
                status.state.c_str(), status.distanceMm, fps, status.diameterMm, status.ovalityPct,
                static_cast<unsigned long long>(drops));
  return text;
}

// Logs each change of the recorder's state once: a stop with its reason, logging again, each
// new file. The publish thread drives the recorder; the main loop polls its state() snapshot,
// so a stop and a resume within one poll (50 ms) show as the new file only.
class RecorderStateLog {
 public:
  /// Takes the state at start-up as known (the daemon has logged "logging into DIR"), except a
  /// recorder that could not start (directory, disk space), which is logged now.
  explicit RecorderStateLog(const record::Recorder* recorder) : recorder_(recorder) {
    if (!recorder_) return;
    last_ = recorder_->state();
    if (!last_.logging) logStopped(last_.stoppedReason);
  }

  void poll() {
    if (!recorder_) return;
    record::RecorderState now = recorder_->state();
    if (now.logging && !last_.logging) {
      PIPESCAN_LOG(Record, Notice, "recorder: logging again into %s", now.currentFile.c_str());
    } else if (now.logging && now.currentFile != last_.currentFile) {
      PIPESCAN_LOG(Record, Info, "recorder: rotated into %s", now.currentFile.c_str());
    } else if (!now.logging &&
               (last_.logging || wordsOf(now.stoppedReason) != wordsOf(last_.stoppedReason))) {
      logStopped(now.stoppedReason);
    }
    last_ = std::move(now);
  }

 private:
  // Measuring goes on without the recording: a warning, not an error.
  static void logStopped(const std::string& reason) {
    PIPESCAN_LOG(Record, Warning, "recorder: stopped: %s", reason.c_str());
  }

  // A reason without its numbers: each retry while the disk is low restates the free bytes,
  // which is no new state.
  static std::string wordsOf(std::string reason) {
    std::erase_if(reason, [](char c) { return c >= '0' && c <= '9'; });
    return reason;
  }

  const record::Recorder* recorder_;
  record::RecorderState last_;
};

// The config's levels, set before any thread starts; the levels themselves at debug, so that a
// run's log says what it leaves out.
void applyLogLevels(const config::LogConfig& levels) {
  for (const log::Category category : log::kCategories) {
    log::setLevel(category, levels.levelOf(category));
  }
  if (!log::enabled(log::Category::Daemon, log::Level::Debug)) return;
  std::string described;
  for (const log::Category category : log::kCategories) {
    described += (described.empty() ? "" : " ") + std::string(log::categoryName(category)) + "=" +
                 std::string(log::levelName(levels.levelOf(category)));
  }
  PIPESCAN_LOG(Daemon, Debug, "log levels: %s", described.c_str());
}

}  // namespace

int runDaemon(const config::DaemonConfig& config) {
  applyLogLevels(config.log);
  service::ShutdownSignals signals;  // before any thread starts
  service::ServiceNotifier notifier;
  const std::int64_t startNs = monotonicNs();
  PIPESCAN_LOG(Config, Info, "config %s", config.file.c_str());
  PIPESCAN_LOG(Service, Info, "%s", notifier.describe().c_str());

  std::unique_ptr<source::FrameSource> source = makeFrameSource(config);
  PIPESCAN_LOG(Daemon, Info, "source: %s", source->description().c_str());

  std::unique_ptr<tether::Publisher> publisher;
  if (!config.tether.endpoint.empty()) {
    publisher = std::make_unique<tether::Publisher>(config.tether.endpoint,
                                                    config.tether.sendHighWaterMark);
    PIPESCAN_LOG(Tether, Info, "tether: publishing on %s", publisher->boundEndpoint().c_str());
  }
  std::unique_ptr<record::Recorder> recorder;
  if (config.recorder.enabled) {
    recorder = std::make_unique<record::Recorder>(recorderOptions(config));
    PIPESCAN_LOG(Record, Info, "recorder: logging into %s", config.recorder.directory.c_str());
  }

  std::random_device entropy;
  pipeline::TetherSinkOptions sinkOptions;
  sinkOptions.statusHz = config.tether.statusHz;
  sinkOptions.sessionId = (static_cast<std::uint64_t>(entropy()) << 32) ^ entropy();
  sinkOptions.startNs = startNs;
  armTetherOutage(sinkOptions);
  pipeline::TetherSink sink(publisher.get(), recorder.get(), sinkOptions);

  // Rings a station missed are served from this run's recording (not from earlier runs' files:
  // indexing them would compete with the recorder for the disk).
  std::unique_ptr<tether::BackfillServer> backfill;
  if (!config.tether.backfillEndpoint.empty()) {
    if (recorder) {
      backfill = std::make_unique<tether::BackfillServer>(tether::BackfillServerOptions{
          .endpoint = config.tether.backfillEndpoint,
          .recordingDirectory = config.recorder.directory,
          .since = std::filesystem::file_time_type::clock::now() - std::chrono::seconds(1)});
      PIPESCAN_LOG(Tether, Info, "backfill: answering on %s from the recording",
                   backfill->boundEndpoint().c_str());
    } else {
      PIPESCAN_LOG(Tether, Notice,
                   "backfill: off (it serves the recording, and the recorder is disabled)");
    }
  }

  service::StallInjector injector;
  pipeline::PipelineOptions options = pipelineOptions(config);  // raw sets: for the recorder only
  if (injector.armFromEnvironment(std::chrono::steady_clock::now())) {
    injector.validateStage(pipeline::stageNames());
    PIPESCAN_LOG(Service, Notice, "fault injection armed: %s",
                 service::StallInjector::kEnvironmentVariable);
    options.itemHook = stallHook;
    options.itemHookContext = &injector;
  }
  pipeline::Pipeline pipe(*source, sink, options);
  sink.attach(&pipe);
  bool measuring = config.service.startScanning;
  sink.setState(measuring ? "scanning" : "paused");

  std::unique_ptr<tether::ControlServer> control;
  if (!config.tether.controlEndpoint.empty()) {
    control = std::make_unique<tether::ControlServer>(
        config.tether.controlEndpoint,
        [&](const std::string& request) { return controlReply(request, pipe, sink, measuring); });
    PIPESCAN_LOG(Tether, Info, "control: answering on %s", control->boundEndpoint().c_str());
  }

  service::StageSupervisor supervisor(
      {.stallTimeout = std::chrono::nanoseconds(
           static_cast<std::int64_t>(config.service.stallTimeoutS * 1e9))});
  // Each stage beats its own heartbeat; the supervisor reads them where they are.
  for (const pipeline::StageInfo& stage : pipeline::kStages) {
    supervisor.watchStage(stage.name, pipe.heartbeat(stage.id));
  }

  for (const auto& [name, placement] : pipe.threadTable()) {
    PIPESCAN_LOG(Pipeline, Info, "thread %s: %s", name.c_str(), placement.c_str());
  }
  for (const auto& warning : pipe.start()) {
    PIPESCAN_LOG(Pipeline, Warning, "%s", warning.c_str());
  }
  notifier.ready();
  PIPESCAN_LOG(Daemon, Info, "ready");

  const auto petInterval = notifier.watchdogPetInterval();
  auto nextPet = std::chrono::steady_clock::now();
  auto nextStatusLine = std::chrono::steady_clock::now();
  std::optional<int> signal;
  bool wasHealthy = true;
  RecorderStateLog recorderLog(recorder.get());
  while (!pipe.finished()) {
    if (control) {
      control->poll(50);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    signal = signals.wait(std::chrono::nanoseconds(0));
    if (signal) break;
    recorderLog.poll();

    // The watchdog: petted only while every stage with work waiting moves (its heartbeat).
    const auto now = std::chrono::steady_clock::now();
    const service::SupervisorVerdict verdict = supervisor.check(now);
    if (verdict.healthy()) {
      if (!wasHealthy) PIPESCAN_LOG(Service, Notice, "pipeline healthy again");
      sink.setHealthProblem("");
      if (petInterval && now >= nextPet) {
        notifier.watchdog();
        nextPet = now + *petInterval;
      }
    } else {
      if (wasHealthy) {
        PIPESCAN_LOG(Service, Warning, "watchdog withheld: %s", verdict.describe().c_str());
      }
      sink.setHealthProblem(verdict.describe());
      notifier.status("STALLED: " + verdict.describe());
    }
    wasHealthy = verdict.healthy();
    if (now >= nextStatusLine && verdict.healthy()) {
      const std::string line = statusLine(sink.latestStatus());
      notifier.status(line);
      PIPESCAN_LOG(Service, Debug, "status: %s", line.c_str());
      nextStatusLine = now + std::chrono::seconds(1);
    }
  }

  if (signal) {
    PIPESCAN_LOG(Daemon, Notice, "received %s: stopping",
                 *signal == SIGTERM ? "SIGTERM" : "SIGINT");
  } else {
    PIPESCAN_LOG(Daemon, Notice, "source ended: stopping");
  }
  notifier.stopping();
  injector.release();
  const auto stopStarted = std::chrono::steady_clock::now();
  pipe.requestStop();
  pipe.join();
  const wire::DaemonStatus status = sink.latestStatus();
  std::uint64_t drops = status.publishDropped;
  for (const auto& stage : status.stages) drops += stage.dropped;
  char summary[240];
  std::snprintf(
      summary, sizeof summary,
      "stopped in %.2f s: %llu frames captured, %llu rings published, %llu dropped, "
      "%.0f mm",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stopStarted).count(),
      static_cast<unsigned long long>(status.framesCaptured),
      static_cast<unsigned long long>(status.ringsPublished),
      static_cast<unsigned long long>(drops), status.distanceMm);
  PIPESCAN_LOG(Daemon, Info, "%s", summary);
  if (recorder) {
    const record::RecorderState state = recorder->state();
    PIPESCAN_LOG(Record, Info, "recorder: %llu messages, %llu files in %s",
                 static_cast<unsigned long long>(state.messagesWritten),
                 static_cast<unsigned long long>(state.filesWritten),
                 config.recorder.directory.c_str());
  }
  if (backfill && !signal) lingerForBackfill(*backfill, sink, control.get(), signals);
  if (backfill) {
    const tether::BackfillCounters served = backfill->counters();
    if (served.requests > 0) {
      PIPESCAN_LOG(Tether, Info,
                   "backfill: %llu rings served in %llu requests, %llu asked for but not in the "
                   "recording",
                   static_cast<unsigned long long>(served.ringsServed),
                   static_cast<unsigned long long>(served.requests),
                   static_cast<unsigned long long>(served.ringsMissing));
    }
  }
  return 0;
}

}  // namespace pipescan::daemon
