#include "pipescan/config/daemon_config.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "config/config_overrides.h"
#include "config/toml_reader.h"
#include "pipescan/common/input_error.h"
#include "pipescan/sim/scenario.h"

namespace pipescan::config {

namespace {

constexpr std::int64_t kInt64Max = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
// GPIO line offsets: the largest chips have a few hundred lines; 65535 catches typos only.
constexpr std::int64_t kMaxGpioLine = 65535;
// CPU_SETSIZE: the most cores sched_setaffinity can name.
constexpr std::int64_t kMaxCpu = 1023;

void readSim(TableReader table, SimSourceConfig& sim) {
  table.readChoice("scenario", sim::scenarioNames(), sim.scenario);
  table.readPath("overrides", sim.overrides);
  table.readInteger("seed", sim.seed, 0, kInt64Max);
  table.readBool("paced", sim.paced);
  table.readNumber("fps", sim.fps, 1.0, 1000.0);
  table.readInteger("frames", sim.frames, 0, kInt64Max);
  table.readInteger("prerender", sim.prerender, 0, 4096);
  table.readInteger("render_threads", sim.renderThreads, 1, 8);
  table.finish();
}

void readReplay(TableReader table, ReplaySourceConfig& replay) {
  table.readPath("run", replay.run);
  table.readBool("realtime", replay.realtime);
  table.readBool("loop", replay.loop);
  table.finish();
}

void readSource(TableReader table, DaemonConfig& config) {
  table.readEnum(
      "kind", config.source,
      {{"sim", SourceKind::Sim}, {"replay", SourceKind::Replay}, {"v4l2", SourceKind::V4l2}});
  readSim(table.table("sim"), config.sim);
  readReplay(table.table("replay"), config.replay);
  table.finish();
}

void readCamera(TableReader table, CameraConfig& camera) {
  table.readString("device", camera.device);
  table.readChoice("format", {"GREY", "Y16", "YUYV", "MJPG"}, camera.format);
  table.readInteger("width", camera.width, 16, 8192);
  table.readInteger("height", camera.height, 16, 8192);
  table.readNumber("fps", camera.fps, 1.0, 1000.0);
  table.readInteger("buffers", camera.buffers, 2, 32);
  // 10 s: far beyond any frame period, catches ms/us mix-ups in the other direction only.
  table.readInteger("exposure_us", camera.exposureUs, 0, 10'000'000);
  table.readInteger("gain", camera.gain, -1, kIntMax);
  table.readIntegerTable("controls", camera.controls);
  table.finish();
}

void readCameras(TableReader table, CamerasConfig& cameras) {
  table.readEnum("layout", cameras.layout,
                 {{"separate", CamerasConfig::Layout::Separate},
                  {"side-by-side", CamerasConfig::Layout::SideBySide}});
  table.readNumber("pair_tolerance_ms", cameras.pairToleranceMs, 0.01, 100.0);
  table.readEnum("colour_sync", cameras.colourSync,
                 {{"paired", CamerasConfig::ColourSync::Paired},
                  {"latest", CamerasConfig::ColourSync::Latest}});
  table.readInteger("y16_shift", cameras.y16ShiftBits, 0, 8);
  readCamera(table.table("left"), cameras.left);
  readCamera(table.table("right"), cameras.right);
  readCamera(table.table("stereo"), cameras.stereo);
  readCamera(table.table("colour"), cameras.colour);
  table.finish();
}

void readEncoder(TableReader table, EncoderConfig& encoder) {
  table.readString("chip", encoder.chip);
  table.readInteger("line_a", encoder.lineA, 0, kMaxGpioLine);
  table.readInteger("line_b", encoder.lineB, 0, kMaxGpioLine);
  table.readBool("reverse", encoder.reverse);
  table.finish();
}

void readButton(TableReader table, ButtonConfig& button) {
  table.readString("chip", button.chip);
  table.readInteger("line", button.line, 0, kMaxGpioLine);
  table.readBool("active_low", button.activeLow);
  table.readInteger("debounce_ms", button.debounceMs, 1, 1000);
  table.readInteger("long_press_ms", button.longPressMs, 100, 10000);
  table.readString("unit", button.unit);
  table.finish();
}

void readScan(TableReader table, ScanConfig& scan) {
  table.readInteger("rays", scan.rays, 1000, 12000);
  const std::vector<std::string> planes = laserPlaneSourceNames();
  const std::size_t current = scan.plane == profile::LaserPlaneSource::Estimate ? 1 : 0;
  scan.plane = *laserPlaneSourceNamed(planes[table.readChoice("plane", planes, current)]);
  table.readPath("rig", scan.rigFile);
  table.finish();
}

void readPipeline(TableReader table, PipelineConfig& pipeline) {
  table.readInteger("frame_pool", pipeline.framePool, 6, 256);
  table.readInteger("ring_pool", pipeline.ringPool, 3, 256);
  table.readInteger("queue_depth", pipeline.queueDepth, 1, 128);
  table.readEnum(
      "drop", pipeline.drop,
      {{"drop-oldest", DropPolicy::DropOldest}, {"drop-newest", DropPolicy::DropNewest}});
  table.readInteger("stereo_workers", pipeline.stereoWorkers, 0, 3);
  table.finish();
}

void readThread(TableReader table, ThreadConfig& thread) {
  table.readInteger("cpu", thread.cpu, -1, kMaxCpu);
  table.readEnum("policy", thread.policy,
                 {{"other", SchedPolicy::Other}, {"fifo", SchedPolicy::Fifo}});
  table.readInteger("priority", thread.priority, 0, 99);
  table.finish();
}

void readThreads(TableReader table, ThreadsConfig& threads) {
  readThread(table.table("capture"), threads.capture);
  readThread(table.table("stereo"), threads.stereo);
  readThread(table.table("stereo_worker"), threads.stereoWorker);
  readThread(table.table("fusion"), threads.fusion);
  readThread(table.table("publish"), threads.publish);
  table.finish();
}

void readTether(TableReader table, TetherConfig& tether) {
  table.readString("endpoint", tether.endpoint);
  table.readString("control_endpoint", tether.controlEndpoint);
  table.readString("backfill_endpoint", tether.backfillEndpoint);
  table.readInteger("send_hwm", tether.sendHighWaterMark, 1, 100000);
  table.readNumber("status_hz", tether.statusHz, 0.1, 50.0);
  table.finish();
}

void readRecorder(TableReader table, RecorderConfig& recorder) {
  table.readBool("enabled", recorder.enabled);
  table.readPath("directory", recorder.directory);
  table.readInteger("raw_every_nth", recorder.rawEveryNth, 0, 1000000);
  table.readNumber("rotate_mb", recorder.rotateMb, 1.0, 1e6);
  table.readNumber("rotate_minutes", recorder.rotateMinutes, 0.1, 1440.0);
  table.readNumber("min_free_mb", recorder.minFreeMb, 0.0, 1e6);
  table.finish();
}

void readService(TableReader table, ServiceConfig& service) {
  table.readNumber("stall_timeout_s", service.stallTimeoutS, 0.1, 60.0);
  table.readBool("start_scanning", service.startScanning);
  table.finish();
}

// A level by name into `out` (kept when absent); the error lists the valid names.
void readLevel(TableReader& table, std::string_view key, std::optional<log::Level>& out) {
  std::vector<std::string> names;
  for (const log::Level level : log::kLevels) names.emplace_back(log::levelName(level));
  const std::size_t absent = names.size();
  const std::size_t index = table.readChoice(key, names, absent);
  if (index != absent) out = log::kLevels[index];
}

void readLog(TableReader table, LogConfig& config) {
  std::optional<log::Level> level;
  readLevel(table, "level", level);
  config.level = level.value_or(config.level);
  // One key per category: an unknown name is refused by finish() with the closest one.
  TableReader categories = table.table("categories");
  for (const log::Category category : log::kCategories) {
    readLevel(categories, log::categoryName(category),
              config.categories[static_cast<std::size_t>(category)]);
  }
  categories.finish();
  table.finish();
}

void readDocument(TableReader document, DaemonConfig& config) {
  readSource(document.table("source"), config);
  readCameras(document.table("cameras"), config.cameras);
  readEncoder(document.table("encoder"), config.encoder);
  readButton(document.table("button"), config.button);
  readScan(document.table("scan"), config.scan);
  readPipeline(document.table("pipeline"), config.pipeline);
  readThreads(document.table("threads"), config.threads);
  readTether(document.table("tether"), config.tether);
  readRecorder(document.table("recorder"), config.recorder);
  readService(document.table("service"), config.service);
  readLog(document.table("log"), config.log);
  document.finish();
}

// Checks between keys, after every key passed its own check. Each message is placed at the
// key the user most likely has to change.
class CrossChecks {
 public:
  explicit CrossChecks(const ReadContext& context) : context_(context) {}

  /// Throws "WHERE: KEY WHAT" unless `ok`; WHERE is where `key` was given, else where
  /// `placedAt` was (the key that made `key` matter), else the file.
  void require(bool ok, std::string_view key, const std::string& what,
               std::string_view placedAt = {}) const {
    if (ok) return;
    const bool given = context_.locations.contains(key) || placedAt.empty();
    throw InputError(context_.where(given ? key : placedAt) + ": " + std::string(key) + " " + what);
  }

  void thread(std::string_view name, const ThreadConfig& thread) const {
    const std::string key = "threads." + std::string(name) + ".priority";
    if (thread.policy == SchedPolicy::Fifo) {
      require(thread.priority >= 1 && thread.priority <= 99, key,
              "must be 1..99 for policy \"fifo\", got " + std::to_string(thread.priority),
              "threads." + std::string(name) + ".policy");
    } else {
      require(thread.priority == 0, key,
              "must be 0 for policy \"other\" (a priority needs policy = \"fifo\"), got " +
                  std::to_string(thread.priority));
    }
  }

  void endpoint(std::string_view key, const std::string& endpoint, bool optional) const {
    if (optional && endpoint.empty()) return;
    const std::string got = ", got \"" + endpoint + "\"";
    const std::size_t schemeEnd = endpoint.find("://");
    require(schemeEnd != std::string::npos, key,
            "must be a ZeroMQ endpoint such as \"tcp://*:5560\" or \"ipc:///run/pipescan/ring\"" +
                std::string(optional ? " (or \"\" for none)" : "") + got);
    const std::string_view scheme = std::string_view(endpoint).substr(0, schemeEnd);
    const std::string_view address = std::string_view(endpoint).substr(schemeEnd + 3);
    if (scheme == "tcp") {
      tcpAddress(key, address, got);
    } else if (scheme == "ipc") {
      require(!address.empty(), key,
              "must name a socket file after \"ipc://\" (e.g. \"ipc:///run/pipescan/ring\")" + got);
      require(address.size() <= kMaxIpcPathBytes, key,
              "must have an ipc path of at most " + std::to_string(kMaxIpcPathBytes) +
                  " bytes (a Unix socket address holds no more), got " +
                  std::to_string(address.size()) + " bytes in \"" + endpoint + "\"");
    } else {
      // inproc, pgm and the others cannot serve a station in another process over the tether.
      require(false, key,
              "must use the transport tcp:// (the tether) or ipc:// (this machine)" + got);
    }
  }

 private:
  // A socket path in sockaddr_un::sun_path (108 bytes with the terminating NUL); ZeroMQ
  // refuses longer ones only when binding.
  static constexpr std::size_t kMaxIpcPathBytes = 107;

  // ZeroMQ parses "HOST:PORT" itself but keeps the port's low 16 bits (tcp://*:99999 listens
  // on 34463), so the port is checked here.
  void tcpAddress(std::string_view key, std::string_view address, const std::string& got) const {
    const std::size_t colon = address.rfind(':');
    require(colon != std::string_view::npos, key,
            "must end in :PORT after the interface (\"tcp://*:5560\")" + got);
    const std::string_view host = address.substr(0, colon);
    const std::string_view port = address.substr(colon + 1);
    require(!host.empty(), key,
            "must name the interface before :PORT (\"tcp://*:5560\" for every interface, "
            "\"tcp://127.0.0.1:5560\" for this machine only)" +
                got);
    if (port == "*") return;  // a port the system picks (the daemon logs the one bound)
    unsigned value = 0;
    const auto [end, error] = std::from_chars(port.data(), port.data() + port.size(), value);
    const bool isPort = !port.empty() && error == std::errc() && end == port.data() + port.size() &&
                        value >= 1 && value <= 65535;
    require(isPort, key,
            "must have a TCP port 1..65535 (or * for one the system picks), got \"" +
                std::string(port) + "\" in \"tcp://" + std::string(address) + "\"");
  }

  const ReadContext& context_;
};

void checkConsistency(const DaemonConfig& config, const ReadContext& context) {
  const CrossChecks check(context);
  const std::string sourceNeeds =
      "= " + std::string(config.source == SourceKind::Replay ? "\"replay\"" : "\"v4l2\"") +
      " needs ";
  if (config.source == SourceKind::Replay) {
    check.require(!config.replay.run.empty(), "source.kind",
                  sourceNeeds + "source.replay.run (the RUN directory to play back)");
  }
  if (config.source == SourceKind::V4l2) {
    check.require(!config.scan.rigFile.empty(), "source.kind",
                  sourceNeeds + "scan.rig (the rig.yaml of the cameras, docs/calibration.md)");
    if (config.cameras.layout == CamerasConfig::Layout::Separate) {
      check.require(!config.cameras.left.device.empty(), "source.kind",
                    sourceNeeds + "cameras.left.device (layout \"separate\")");
      check.require(!config.cameras.right.device.empty(), "source.kind",
                    sourceNeeds + "cameras.right.device (layout \"separate\")");
    } else {
      check.require(!config.cameras.stereo.device.empty(), "source.kind",
                    sourceNeeds + "cameras.stereo.device (layout \"side-by-side\")");
      check.require(config.cameras.stereo.width % 2 == 0, "cameras.stereo.width",
                    "must be even (left half | right half), got " +
                        std::to_string(config.cameras.stereo.width));
    }
  }

  const EncoderConfig& encoder = config.encoder;
  check.require(!encoder.chip.empty(), "encoder.chip", "must name a GPIO chip, got \"\"");
  check.require(encoder.lineA != encoder.lineB, "encoder.line_b",
                "must differ from encoder.line_a (both " + std::to_string(encoder.lineB) + ")");
  const ButtonConfig& button = config.button;
  check.require(!button.chip.empty(), "button.chip", "must name a GPIO chip, got \"\"");
  if (button.chip == encoder.chip) {
    check.require(button.line != encoder.lineA && button.line != encoder.lineB, "button.line",
                  "must differ from encoder.line_a and encoder.line_b on the same chip \"" +
                      button.chip + "\", got " + std::to_string(button.line));
  }
  check.require(!button.unit.empty(), "button.unit",
                "must name the systemd unit a press starts and stops, got \"\"");

  check.require(config.pipeline.framePool >= config.pipeline.queueDepth + 5, "pipeline.frame_pool",
                "must be at least pipeline.queue_depth + 5 = " +
                    std::to_string(config.pipeline.queueDepth + 5) +
                    " (the sets in flight besides the queue), got " +
                    std::to_string(config.pipeline.framePool));

  check.thread("capture", config.threads.capture);
  check.thread("stereo", config.threads.stereo);
  check.thread("stereo_worker", config.threads.stereoWorker);
  check.thread("fusion", config.threads.fusion);
  check.thread("publish", config.threads.publish);

  check.endpoint("tether.endpoint", config.tether.endpoint, false);
  check.endpoint("tether.control_endpoint", config.tether.controlEndpoint, true);
  check.require(config.tether.endpoint != config.tether.controlEndpoint, "tether.control_endpoint",
                "must differ from tether.endpoint (both \"" + config.tether.endpoint + "\")");
  check.endpoint("tether.backfill_endpoint", config.tether.backfillEndpoint, true);
  for (const auto& [key, other] :
       {std::pair{"tether.endpoint", &config.tether.endpoint},
        std::pair{"tether.control_endpoint", &config.tether.controlEndpoint}}) {
    check.require(
        config.tether.backfillEndpoint.empty() || config.tether.backfillEndpoint != *other,
        "tether.backfill_endpoint",
        std::string("must differ from ") + key + " (both \"" + *other + "\")");
  }

  check.require(!config.recorder.enabled || !config.recorder.directory.empty(),
                "recorder.directory", "must be set when recorder.enabled = true, got \"\"");
}

DaemonConfig parse(std::string_view text, const std::string& fileName,
                   const std::filesystem::path& baseDirectory,
                   const std::vector<std::string>& overrides, std::vector<std::string>* keysAsked) {
  toml::table document;
  try {
    document = toml::parse(text, fileName);
  } catch (const toml::parse_error& error) {
    throw InputError(describeSource(error.source(), fileName) +
                     ": TOML syntax error: " + std::string(error.description()));
  }
  applyConfigOverrides(document, overrides);

  ReadContext context;
  context.fileName = fileName;
  context.baseDirectory = baseDirectory;
  if (!overrides.empty()) context.overrideDirectory = std::filesystem::current_path();
  context.keysAsked = keysAsked;

  DaemonConfig config;
  config.file = fileName;
  readDocument(TableReader(&document, "", context), config);
  checkConsistency(config, context);
  return config;
}

}  // namespace

DaemonConfig parseDaemonConfig(std::string_view text, const std::string& fileName,
                               const std::filesystem::path& baseDirectory,
                               const std::vector<std::string>& overrides) {
  return parse(text, fileName, baseDirectory, overrides, nullptr);
}

DaemonConfig loadDaemonConfig(const std::filesystem::path& file,
                              const std::vector<std::string>& overrides) {
  // An ifstream opens a directory and reads it as empty, which would pass for the defaults.
  std::error_code error;
  if (std::filesystem::is_directory(file, error)) {
    throw InputError(file.string() +
                     ": is a directory, expected a TOML file; pass the config file itself with "
                     "--config FILE (config/pipescand.toml is the robot's)");
  }
  std::ifstream stream(file, std::ios::binary);
  if (!stream) {
    throw InputError(file.string() + ": cannot read the config file (" + std::strerror(errno) +
                     "); pass an existing one with --config FILE (config/pipescand.toml is the "
                     "robot's)");
  }
  std::ostringstream text;
  text << stream.rdbuf();
  // Absolute, so that paths stay valid when the daemon changes directory (systemd runs it in /).
  const std::filesystem::path base = std::filesystem::absolute(file).parent_path();
  DaemonConfig config = parse(text.str(), file.string(), base, overrides, nullptr);
  config.file = file;
  return config;
}

std::optional<profile::LaserPlaneSource> laserPlaneSourceNamed(std::string_view name) {
  if (name == "rig") return profile::LaserPlaneSource::RigIfPresent;
  if (name == "estimate") return profile::LaserPlaneSource::Estimate;
  return std::nullopt;
}

std::vector<std::string> laserPlaneSourceNames() {
  return {"rig", "estimate"};
}

std::vector<std::string> daemonConfigKeys() {
  std::vector<std::string> keys;
  parse("", "", "", {}, &keys);
  // Tables are asked for too; keep the leaves (a key is a table when another extends it).
  std::vector<std::string> leaves;
  for (const auto& key : keys) {
    const std::string prefix = key + ".";
    if (std::none_of(keys.begin(), keys.end(),
                     [&prefix](const std::string& other) { return other.starts_with(prefix); })) {
      leaves.push_back(key);
    }
  }
  return leaves;
}

}  // namespace pipescan::config
