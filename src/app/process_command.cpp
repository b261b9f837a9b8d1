// `pipescan process RUN --out OUT`: the offline processor. Runs the scan core the daemon runs on
// every frame set of a recording and writes the OUT directory with the shared writer.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/run_reader.h"
#include "pipescan/map/ring_colourizer.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/report/scan_output.h"
#include "progress_line.h"

namespace pipescan::app {

namespace {

constexpr const char* kUsage = R"(usage: pipescan process RUN --out OUT [options]

Measures every frame set of the recording RUN (see FORMAT.md) and writes OUT: profiles.csv,
defects.csv, map.ply, summary.json, heatmap.png, texture.png, profile.png, report.html.

options:
  --out OUT        output directory (created; existing output files need --overwrite)
  --rays N         points per ring, 1000..12000 (default 3000)
  --plane SOURCE   laser plane: 'rig' uses rig.yaml's laser_plane when present, else estimates
                   it online from stereo (default); 'estimate' always estimates
  --frames N       process at most the first N frames
  --overwrite      replace the output files of an earlier run in OUT
  --help           this text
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
  const std::string plane = line.valueOr("plane", "rig");
  if (plane == "rig") {
    options.planeSource = profile::LaserPlaneSource::RigIfPresent;
  } else if (plane == "estimate") {
    options.planeSource = profile::LaserPlaneSource::Estimate;
  } else {
    throw InputError("pipescan process: --plane must be 'rig' or 'estimate', got '" + plane + "'");
  }
  const long long frameLimit = line.intValue("frames", -1, 1, 1LL << 40);

  io::RunReader reader(line.positional()[0]);
  const geometry::Rig& rig = reader.rig();
  profile::ScanCore core(rig, options);
  const map::RingColourizer colourizer(rig);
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
    core.process(*frame, ring);
    colourizer.colour(ring, frame->rgb);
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
  output.finish(stats);

  const report::RunSummary& summary = output.lastSummary();
  std::printf("processed %lld frames of %s in %.1f s (scan core %.0f fps)\n",
              static_cast<long long>(frames), stats.source.c_str(), wallSeconds, stats.fps);
  std::printf("valid rings %lld of %lld", static_cast<long long>(summary.validRings),
              static_cast<long long>(summary.rings));
  if (summary.meanDiameterMm) std::printf(", mean diameter %.2f mm", *summary.meanDiameterMm);
  if (summary.maxOvalityPct) std::printf(", max ovality %.2f %%", *summary.maxOvalityPct);
  std::printf(", %zu defects\n", output.defects().size());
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
