// `pipescan process RUN --out OUT`: the offline processor. Runs the scan core the daemon runs on
// every frame set of a recording and writes the OUT directory with the shared writer.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/common/input_error.h"
#include "pipescan/config/daemon_config.h"
#include "pipescan/io/run_reader.h"
#include "pipescan/profile/distance_fusion.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/report/scan_output.h"
#include "pipescan/wire/wire_error.h"
#include "progress_line.h"
#include "ring_stream.h"

namespace pipescan::app {

namespace {

constexpr const char* kUsage = R"(usage: pipescan process RUN --out OUT [options]
       pipescan process RECORDING.mcap --out OUT [--overwrite]

Measures every frame set of the recording RUN (see FORMAT.md) and writes OUT: profiles.csv,
defects.csv, map.ply, summary.json, heatmap.png, texture.png, profile.png, report.html.
Given an MCAP file pipescand recorded (docs/wire.md), builds OUT from its ring scans instead
(the station's output, from the log; a file cut short by a power loss is read up to its last
intact chunk, and the cut is reported; damaged chunks are skipped, OUT is built from every
intact one, and what was lost is reported).

options:
  --out OUT        output directory (created; existing output files need --overwrite)
  --rays N         points per ring, 1000..12000 (default 3000)
  --plane SOURCE   laser plane: 'rig' uses rig.yaml's laser_plane when present, else estimates
                   it online from stereo (default); 'estimate' always estimates
  --frames N       process at most the first N frames
  --overwrite      replace the output files of an earlier run in OUT
  --help           this text

exit status: 0 done (also for a recording merely cut short at its end), 3 no measurable ring,
4 the recording is damaged and data was lost (OUT holds everything intact; the loss is printed)
)";

std::string formatDetail(const profile::RingScan& ring, double fps) {
  char text[160];
  if (ring.valid) {
    std::snprintf(text, sizeof text, "%.0f mm  D %.2f mm  ovality %.2f %%  %.0f fps",
                  ring.distanceMm, ring.diameterMm, ring.ovalityPct, fps);
  } else {
    std::snprintf(text, sizeof text, "%.0f mm  (no ring)  %.0f fps", ring.distanceMm, fps);
  }
  return text;
}

// Builds OUT from the ring scans of an MCAP recording of pipescand.
int processRecording(const std::filesystem::path& file, const std::string& out, bool overwrite) {
  const auto started = std::chrono::steady_clock::now();
  record::McapReader reader(file);
  RingStream stream(out, overwrite);
  ProgressLine progress("reading", 0);
  record::McapMessage message;
  std::uint64_t undecodable = 0;
  while (reader.next(message)) {
    try {
      stream.add(message.topic,
                 std::string_view(reinterpret_cast<const char*>(message.payload.data()),
                                  message.payload.size()));
    } catch (const wire::WireError& error) {
      if (undecodable++ == 0)
        std::fprintf(stderr, "warning: skipped a message: %s\n", error.what());
    }
    progress.update(stream.rings(), "rings");
  }
  progress.finish();
  const record::McapReadReport& report = reader.report();
  if (!report.complete) {
    std::fprintf(stderr, "warning: %s\n", report.problem.c_str());
  }
  stream.finish(file.string(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  const bool lost = report.lostData();
  std::printf("read %lld rings (%lld valid) from %s%s\n", static_cast<long long>(stream.rings()),
              static_cast<long long>(stream.validRings()), file.string().c_str(),
              lost && report.cutShort ? " (damaged and cut short: see the warning)"
              : lost                  ? " (damaged: see the warning)"
              : report.cutShort       ? " (cut short: see the warning)"
              : !report.complete      ? " (damaged, nothing lost: see the warning)"
                                      : "");
  std::printf("%zu defects; results in %s\n", stream.output()->defects().size(), out.c_str());
  if (lost) {
    // Exit 4: OUT is written, but the recording lost data (a crash's cut end alone is not that).
    std::fprintf(stderr,
                 "error: %s is damaged and data was lost (see the warning); OUT holds the %llu "
                 "messages that were intact\n",
                 file.string().c_str(), static_cast<unsigned long long>(report.messagesRecovered));
    return 4;
  }
  return stream.rings() > 0 ? 0 : 3;
}

}  // namespace

int runProcessCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("process", arguments, {"out", "rays", "plane", "frames"},
                         {"overwrite", "help"});
  if (line.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  line.requirePositional(1, "one RUN directory");
  const auto out = line.value("out");
  if (!out) throw InputError("pipescan process: --out OUT is required (where to write results)");

  profile::ScanCoreOptions options;
  options.rayCount = static_cast<int>(line.intValue("rays", 3000, 1000, 12000));
  // The names of [scan] plane, so that `process` measures as a daemon with that config does.
  const std::string plane = line.valueOr("plane", "rig");
  const std::optional<profile::LaserPlaneSource> planeSource = config::laserPlaneSourceNamed(plane);
  if (!planeSource) {
    throw InputError("pipescan process: --plane must be 'rig' or 'estimate', got '" + plane + "'");
  }
  options.planeSource = *planeSource;
  const long long frameLimit = line.intValue("frames", -1, 1, 1LL << 40);

  if (std::filesystem::path(line.positional()[0]).extension() == ".mcap") {
    return processRecording(line.positional()[0], *out, line.has("overwrite"));
  }
  io::RunReader reader(line.positional()[0]);
  const geometry::Rig& rig = reader.rig();
  profile::ScanCore core(rig, options);
  // The step after the scan core that the daemon runs too: the encoder fused with the colour
  // camera's visual odometry, wheel slip found and corrected.
  profile::DistanceFusion distance(rig, profile::DistanceFusionOptions{});
  report::ScanOutputOptions outputOptions;
  outputOptions.nominalDiameterMm = rig.nominalDiameterMm;
  outputOptions.overwrite = line.has("overwrite");
  report::ScanOutput output(*out, outputOptions);

  const std::int64_t total = frameLimit > 0
                                 ? std::min<std::int64_t>(frameLimit, reader.frameCount())
                                 : reader.frameCount();
  ProgressLine progress("processing", total);
  profile::RingScan ring;
  std::int64_t frames = 0;
  double processingSeconds = 0.0;
  const auto started = std::chrono::steady_clock::now();
  while (frameLimit < 0 || frames < frameLimit) {
    const auto frame = reader.next();
    if (!frame) break;
    const auto begin = std::chrono::steady_clock::now();
    core.process(*frame, ring);  // colours the ring from frame->rgb too
    distance.update(*frame, ring);
    processingSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    output.addRing(ring);
    ++frames;
    progress.update(frames, formatDetail(ring, frames / std::max(processingSeconds, 1e-9)));
  }
  progress.finish();
  const double wallSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  report::RunStats stats;
  stats.source = reader.directory().string();
  stats.frames = frames;
  stats.framesDropped = reader.framesSkipped();
  // The scan core's own rate (frames per second of measuring), not the PNG decoding's.
  stats.fps = frames > 0 ? frames / std::max(processingSeconds, 1e-9) : 0.0;
  stats.wallTimeS = wallSeconds;
  distance.finish();
  output.setSlipStretches(distance.slipStretches());
  output.finish(stats);

  const report::RunSummary& summary = output.lastSummary();
  std::printf("processed %lld frames of %s in %.1f s (scan core %.0f fps)\n",
              static_cast<long long>(frames), stats.source.c_str(), wallSeconds, stats.fps);
  std::printf("valid rings %lld of %lld", static_cast<long long>(summary.validRings),
              static_cast<long long>(summary.rings));
  if (summary.meanDiameterMm) std::printf(", mean diameter %.2f mm", *summary.meanDiameterMm);
  if (summary.maxOvalityPct) std::printf(", max ovality %.2f %%", *summary.maxOvalityPct);
  std::printf(", %zu defects, %zu wheel-slip stretches\n", output.defects().size(),
              distance.slipStretches().size());
  std::printf("results in %s\n", output.directory().string().c_str());
  if (summary.validRings == 0) {
    std::fprintf(stderr,
                 "error: no frame gave a measurable ring: check that the IR images show the laser "
                 "(try `pipescan detect %s/left/000000.png --overlay ring.png`)\n",
                 stats.source.c_str());
    return 3;
  }
  return 0;
}

}  // namespace pipescan::app
