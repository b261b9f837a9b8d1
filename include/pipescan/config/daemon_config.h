#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pipescan/common/log.h"
#include "pipescan/profile/scan_core_options.h"

namespace pipescan::config {

/// pipescand's configuration: one TOML file, documented key by key in config/README.md. Each
/// member's comment names its TOML key ([table] key). Defaults are the robot's; the shipped
/// files are config/pipescand.toml (robot) and config/pipescand-sim.toml (simulated demo).
/// Every struct is a plain value, compared member by member (operator==).

enum class SourceKind { Sim, Replay, V4l2 };       ///< [source] kind = "sim" | "replay" | "v4l2"
enum class DropPolicy { DropOldest, DropNewest };  ///< "drop-oldest" | "drop-newest"
enum class SchedPolicy { Other, Fifo };            ///< "other" | "fifo"

/// [source.sim]: the built-in simulated rig.
struct SimSourceConfig {
  std::string scenario = "defects_300";  ///< scenario: a `pipescan sim --list` name.
  std::string overrides;    ///< overrides: YAML parameter file (relative to the config file).
  std::uint64_t seed = 1;   ///< seed
  bool paced = true;        ///< paced: at `fps` (camera-like) or free-running.
  double fps = 30.0;        ///< fps: 1..1000 (used when paced).
  std::int64_t frames = 0;  ///< frames: stop after this many; 0 = the scenario's length.
  int renderThreads = 1;  ///< render_threads: threads rendering frames ahead, 1..8 (~150 MB each).
  int prerender = 0;      ///< prerender: render this many frames at start and cycle them (benches,
                          ///< free-running above the renderer's speed); 0 = render live. 0..4096.

  bool operator==(const SimSourceConfig&) const = default;
};

/// [source.replay]: a recorded RUN directory (FORMAT.md).
struct ReplaySourceConfig {
  std::string run;        ///< run: the RUN directory (relative to the config file).
  bool realtime = false;  ///< realtime: at the recorded timestamps; false = as fast as the
                          ///< pipeline takes frames (no frame is dropped).
  bool loop = false;      ///< loop: start again at the end.

  bool operator==(const ReplaySourceConfig&) const = default;
};

/// One V4L2 device ([cameras.left], [cameras.right], [cameras.colour], [cameras.stereo]).
struct CameraConfig {
  std::string device;           ///< device: /dev/videoN or a stable /dev/v4l/by-id|by-path name.
  std::string format = "GREY";  ///< format: "GREY" | "Y16" | "YUYV" | "MJPG".
  int width = 1280;             ///< width, height: pixels (16..8192).
  int height = 720;
  double fps = 30.0;   ///< fps: 1..1000
  int buffers = 4;     ///< buffers: mmap buffers, 2..32
  int exposureUs = 0;  ///< exposure_us: manual exposure; 0 = leave the device's.
  int gain = -1;       ///< gain: -1 = leave the device's.
  /// controls: further V4L2 controls by name ({ "Brightness" = 0, ... }), applied in order.
  std::vector<std::pair<std::string, std::int64_t>> controls;

  bool operator==(const CameraConfig&) const = default;
};

/// [cameras]: the V4L2 source's devices.
struct CamerasConfig {
  enum class Layout { Separate, SideBySide };
  Layout layout = Layout::Separate;  ///< layout: "separate" (left, right) | "side-by-side"
                                     ///< (stereo: one device, left half | right half).
  CameraConfig left;
  CameraConfig right;
  CameraConfig stereo;           ///< The side-by-side device (width = both images).
  CameraConfig colour;           ///< colour.device empty: no colour camera.
  double pairToleranceMs = 2.0;  ///< pair_tolerance_ms: frames of one set, 0.01..100.
  enum class ColourSync { Paired, Latest };
  /// colour_sync: "paired" (the colour frame is one of the set, within pair_tolerance_ms) |
  /// "latest" (IR sets do not wait for colour: each carries the newest colour frame, with its
  /// own exposure time; for a colour camera on its own clock or at a lower rate).
  ColourSync colourSync = ColourSync::Paired;
  int y16ShiftBits = 8;  ///< y16_shift: right shift of Y16 pixels to 8 bit, 0..8 (2: 10-bit).

  bool operator==(const CamerasConfig&) const = default;
};

/// [encoder]: the quadrature wheel encoder (mm per count comes from rig.yaml).
struct EncoderConfig {
  std::string chip = "gpiochip0";  ///< chip: GPIO chip name or path.
  unsigned lineA = 0;              ///< line_a, line_b: line offsets, distinct.
  unsigned lineB = 1;
  bool reverse = false;  ///< reverse: count the other way.

  bool operator==(const EncoderConfig&) const = default;
};

/// [button]: the push button that starts and stops scanning (pipescan-button).
struct ButtonConfig {
  std::string chip = "gpiochip0";
  unsigned line = 2;
  bool activeLow = true;                   ///< active_low
  int debounceMs = 30;                     ///< debounce_ms: 1..1000
  int longPressMs = 1500;                  ///< long_press_ms: 100..10000
  std::string unit = "pipescand.service";  ///< unit: what a press starts and stops.

  bool operator==(const ButtonConfig&) const = default;
};

/// [scan]: the measurement.
struct ScanConfig {
  int rays = 3000;  ///< rays: points per ring, 1000..12000.
  /// plane: "rig" (rig.yaml's laser_plane if any) | "estimate" (laserPlaneSourceNamed).
  profile::LaserPlaneSource plane = profile::LaserPlaneSource::RigIfPresent;
  std::string rigFile;  ///< rig: rig.yaml for the v4l2 source (sim and replay bring their own).

  bool operator==(const ScanConfig&) const = default;
};

/// One thread's placement ([threads.capture], [threads.stereo], ...).
struct ThreadConfig {
  int cpu = -1;                             ///< cpu: core to pin to; -1 = any.
  SchedPolicy policy = SchedPolicy::Other;  ///< policy: "other" | "fifo" (needs CAP_SYS_NICE;
                                            ///< falls back to "other" with a warning).
  int priority = 0;                         ///< priority: 1..99 for "fifo", 0 for "other".

  bool operator==(const ThreadConfig&) const = default;
};

/// [pipeline]: pools and queues between the threads.
struct PipelineConfig {
  int framePool = 10;  ///< frame_pool: frame sets allocated at start, 6..256 and at least
                       ///< queue_depth + 5 (the sets in flight besides the queue).
  int ringPool = 16;   ///< ring_pool: ring scans allocated at start, 3..256.
  int queueDepth = 4;  ///< queue_depth: capacity of each queue between stages, 1..128.
  DropPolicy drop = DropPolicy::DropOldest;  ///< drop: what capture drops when stages lag.
  int stereoWorkers = 0;  ///< stereo_workers: extra threads sharing the stereo rows, 0..3.

  bool operator==(const PipelineConfig&) const = default;
};

/// [threads]: placement of each thread.
struct ThreadsConfig {
  ThreadConfig capture;
  ThreadConfig stereo;
  ThreadConfig stereoWorker;  ///< [threads.stereo_worker]: all stereo workers.
  ThreadConfig fusion;
  ThreadConfig publish;

  bool operator==(const ThreadsConfig&) const = default;
};

/// [tether]: ZeroMQ. Both endpoints are "tcp://HOST:PORT" (HOST non-empty, PORT 1..65535 or
/// "*" for a system-picked port) or "ipc://PATH" (PATH 1..107 bytes, a Unix socket address).
struct TetherConfig {
  std::string endpoint = "tcp://*:5560";         ///< endpoint: the PUB socket (ring, status, mark).
  std::string controlEndpoint = "tcp://*:5561";  ///< control_endpoint: REP socket; "" = none.
  /// backfill_endpoint: ROUTER socket serving recorded rings to stations that missed them
  /// (docs/wire.md "Backfill"); "" = none. Needs the recorder.
  std::string backfillEndpoint = "tcp://*:5562";
  int sendHighWaterMark = 200;  ///< send_hwm: messages queued per subscriber, 1..100000.
  double statusHz = 1.0;        ///< status_hz: status messages per second, 0.1..50.

  bool operator==(const TetherConfig&) const = default;
};

/// [recorder]: the MCAP log.
struct RecorderConfig {
  bool enabled = true;                                     ///< enabled
  std::string directory = "/var/lib/pipescan/recordings";  ///< directory (relative to config).
  int rawEveryNth = 0;          ///< raw_every_nth: also log every Nth raw frame set; 0 = none.
  double rotateMb = 1024.0;     ///< rotate_mb: start a new file beyond this size, 1..1e6.
  double rotateMinutes = 10.0;  ///< rotate_minutes: ... or this age, 0.1..1440.
  double minFreeMb = 500.0;     ///< min_free_mb: stop logging below this free space, 0..1e6.

  bool operator==(const RecorderConfig&) const = default;
};

/// [service]: systemd integration.
struct ServiceConfig {
  double stallTimeoutS = 2.0;  ///< stall_timeout_s: a stage with work waiting and no progress
                               ///< for this long stops the watchdog, 0.1..60.
  bool startScanning = true;   ///< start_scanning: measure from start; false = wait for START.

  bool operator==(const ServiceConfig&) const = default;
};

/// [log]: what the daemon logs (pipescan/common/log.h). Levels are "error" | "warning" |
/// "notice" | "info" | "debug"; a category logs its level and everything more severe.
struct LogConfig {
  log::Level level = log::kDefaultLevel;  ///< level: of every category not named below.
  /// [log.categories] CATEGORY = LEVEL: one category's level ("tether" = "debug"), indexed by
  /// log::Category; unset ones follow `level`.
  std::array<std::optional<log::Level>, log::kCategoryCount> categories{};

  /// The level `category` logs at: its own, else `level`.
  log::Level levelOf(log::Category category) const {
    return categories[static_cast<std::size_t>(category)].value_or(level);
  }

  bool operator==(const LogConfig&) const = default;
};

struct DaemonConfig {
  std::filesystem::path file;           ///< The file it was read from (messages name it).
  SourceKind source = SourceKind::Sim;  ///< [source] kind
  SimSourceConfig sim;
  ReplaySourceConfig replay;
  CamerasConfig cameras;
  EncoderConfig encoder;
  ButtonConfig button;
  ScanConfig scan;
  PipelineConfig pipeline;
  ThreadsConfig threads;
  TetherConfig tether;
  RecorderConfig recorder;
  ServiceConfig service;
  LogConfig log;

  bool operator==(const DaemonConfig&) const = default;
};

/// Reads and validates `file`, then applies `overrides` (see below) before validation. Relative
/// paths inside the file (source.sim.overrides, source.replay.run, recorder.directory, scan.rig)
/// are resolved against the file's directory, made absolute; relative paths given by an
/// override against the current directory (where the user typed the command). Nothing is
/// checked on disk here beyond reading `file`: the daemon opens those paths at start.
///
/// `overrides` are `pipescand --set` arguments, "KEY=VALUE" with KEY a dotted TOML key and VALUE
/// in TOML syntax (pipeline.queue_depth=8, tether.endpoint="tcp://127.0.0.1:5560",
/// cameras.left.controls={ Brightness = 3 }), applied in order (a later one wins). A dotted
/// table value merges into the file's table; an inline table `{...}` replaces it.
///
/// Throws InputError with one message "WHERE: WHAT", WHERE being FILE:LINE:COLUMN of the value
/// (or FILE alone for a missing key, or "--set KEY=VALUE" for an override), for: a syntax error
/// (toml++'s description), an unknown table or key (with the table's closest known key), a
/// wrong type, a value out of range or not among the listed values, a tether endpoint ZeroMQ
/// would not bind as written (see TetherConfig), and inconsistent values (equal encoder lines, a
/// "fifo" thread without priority 1..99, a source without what it needs). `file` being a
/// directory is an InputError too (an ifstream would read it as an empty file).
/// Pure function of its inputs and the current directory; thread-safe.
DaemonConfig loadDaemonConfig(const std::filesystem::path& file,
                              const std::vector<std::string>& overrides = {});

/// The same from `text`; `fileName` names it in messages, `baseDirectory` resolves its relative
/// paths (an empty one leaves them as written).
DaemonConfig parseDaemonConfig(std::string_view text, const std::string& fileName,
                               const std::filesystem::path& baseDirectory,
                               const std::vector<std::string>& overrides = {});

/// The laser plane source named `name` as [scan] plane and `pipescan process --plane` name it:
/// "rig" (RigIfPresent) or "estimate"; nothing for any other name. The one table of these names.
std::optional<profile::LaserPlaneSource> laserPlaneSourceNamed(std::string_view name);
/// Those names, in order ("rig", "estimate"), for messages and the reader's choice list.
std::vector<std::string> laserPlaneSourceNames();

/// Every key the parser reads, as full dotted keys ("pipeline.queue_depth",
/// "cameras.left.controls"), in the order it reads them. For documentation checks and
/// `--help`; config/README.md documents each of them.
std::vector<std::string> daemonConfigKeys();

}  // namespace pipescan::config
