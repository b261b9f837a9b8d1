#include "config_test_text.h"

#include "pipescan/common/input_error.h"

namespace pipescan::config::testing {

const char* const kEveryKeyToml = R"toml(
[source]
kind = "replay"

[source.sim]
scenario = "harsh_300"
overrides = "sim/params.yaml"
seed = 77
paced = false
fps = 12.5
frames = 900
prerender = 64
render_threads = 3

[source.replay]
run = "runs/old"
realtime = true
loop = true

[cameras]
layout = "side-by-side"
pair_tolerance_ms = 0.5
colour_sync = "latest"
y16_shift = 2

[cameras.left]
device = "/dev/video10"
format = "Y16"
width = 640
height = 480
fps = 60
buffers = 6
exposure_us = 1500
gain = 4
controls = { "Exposure, Auto" = 1, Brightness = -3 }

[cameras.right]
device = "/dev/video11"
format = "Y16"
width = 648
height = 488
fps = 59.94
buffers = 7
exposure_us = 1600
gain = 5
controls = { Contrast = 9 }

[cameras.stereo]
device = "/dev/video12"
format = "YUYV"
width = 2560
height = 800
fps = 25
buffers = 8
exposure_us = 1700
gain = 6

[cameras.stereo.controls]
zeta = 1
alpha = 2

[cameras.colour]
device = "/dev/video13"
format = "MJPG"
width = 1920
height = 1080
fps = 15
buffers = 3
exposure_us = 1800
gain = 7
controls = {}

[encoder]
chip = "gpiochip1"
line_a = 5
line_b = 6
reverse = true

[button]
chip = "/dev/gpiochip2"
line = 7
active_low = false
debounce_ms = 50
long_press_ms = 2500
unit = "pipescand-test.service"

[scan]
rays = 6000
plane = "estimate"
rig = "/etc/pipescan/rig.yaml"

[pipeline]
frame_pool = 14
ring_pool = 24
queue_depth = 8
drop = "drop-newest"
stereo_workers = 2

[threads.capture]
cpu = 0
policy = "fifo"
priority = 80

[threads.stereo]
cpu = 1
policy = "fifo"
priority = 60

[threads.stereo_worker]
cpu = 2
policy = "other"
priority = 0

[threads.fusion]
cpu = 3
policy = "fifo"
priority = 1

[threads.publish]
cpu = 4
policy = "fifo"
priority = 99

[tether]
endpoint = "ipc:///run/pipescan/ring"
control_endpoint = ""
backfill_endpoint = "ipc:///run/pipescan/backfill"
send_hwm = 1000
status_hz = 5

[recorder]
enabled = false
directory = "rec"
raw_every_nth = 10
rotate_mb = 256.5
rotate_minutes = 2
min_free_mb = 0

[service]
stall_timeout_s = 0.5
start_scanning = false

[log]
level = "warning"

[log.categories]
daemon = "debug"
record = "notice"
config = "error"
service = "info"
tether = "debug"
pipeline = "warning"
hardware = "notice"
)toml";

DaemonConfig parseTestConfig(const std::string& text, const std::vector<std::string>& overrides) {
  return parseDaemonConfig(text, "test.toml", "/base", overrides);
}

std::string configError(const std::string& text, const std::vector<std::string>& overrides) {
  try {
    parseTestConfig(text, overrides);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

}  // namespace pipescan::config::testing
