// The production seams (libv4l2, libgpiod) on this machine, which has neither cameras nor GPIO:
// every failure must come back as a message, not a crash; and the daemon's factory builds a
// source that reports the missing cameras as a retried fault.
#include <cerrno>
#include <chrono>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/config/daemon_config.h"
#include "pipescan/daemon/options_from_config.h"
#include "pipescan/hardware/device_report.h"
#include "pipescan/hardware/hardware_frame_source.h"
#include "pipescan/hardware/libgpiod_chip.h"
#include "pipescan/hardware/libv4l2_device.h"
#include "pipescan/hardware/v4l2_camera.h"
#include "pipescan/sim/scenario.h"
#include "support/temp_dir.h"

using namespace pipescan;
using namespace pipescan::hardware;
using Catch::Matchers::Contains;

TEST_CASE("libv4l2 device: a missing node and a node that is no V4L2 device") {
  LibV4l2Device device;
  CHECK(device.open("/nonexistent/video0", 0) == -1);
  CHECK(errno == ENOENT);
  V4l2CameraOptions options;
  options.settings.device = "/dev/null";
  V4l2Camera camera(device, options);
  const CameraResult result = camera.open();
  CHECK(result.error == ENOTTY);
  CHECK_THAT(result.message, Contains("left camera /dev/null is no V4L2 device"));
  CHECK_FALSE(camera.isOpen());
}

TEST_CASE("libgpiod opener: a missing chip is an error message") {
  LibgpiodChipOpener opener;
  std::string error;
  CHECK_FALSE(opener.open("/nonexistent/gpiochip7", error));
  CHECK_THAT(error, Contains("cannot open GPIO chip '/nonexistent/gpiochip7'"));
}

TEST_CASE("device report over the production seams on files that are no devices") {
  testing::TempDir dev("pipescan-dev");
  std::ofstream(dev.path() / "video0");
  std::ofstream(dev.path() / "gpiochip0");
  LibV4l2Device v4l2;
  LibgpiodChipOpener gpio;
  std::ostringstream out;
  CHECK(writeDeviceReport(out, v4l2, gpio, dev.path()) == 0);
  INFO(out.str());
  CHECK_THAT(out.str(), Contains("/video0\n  no V4L2 device"));
  CHECK_THAT(out.str(), Contains("cannot open GPIO chip '" + (dev.path() / "gpiochip0").string()));
}

TEST_CASE("hardware frame source from the daemon's config reports missing cameras") {
  config::DaemonConfig config;
  config.source = config::SourceKind::V4l2;
  config.cameras.left.device = "/nonexistent/v4l/by-id/usb-left";
  config.cameras.right.device = "/nonexistent/v4l/by-id/usb-right";
  config.encoder.chip = "/nonexistent/gpiochip0";
  const geometry::Rig rig = sim::makeRig("standard_300");
  auto source = makeHardwareFrameSource(pipescan::daemon::cameraSourceOptions(config.cameras),
                                        pipescan::daemon::encoderOptions(config.encoder), rig);
  CHECK_THAT(source->description(), Contains("left=/nonexistent/v4l/by-id/usb-left"));
  FrameSet frame;
  CHECK(source->next(frame, std::chrono::milliseconds(1)) == source::SourceStatus::Fault);
  const source::SourceHealth health = source->health();
  CHECK(health.faulted);
  CHECK(health.faults == 1);
  CHECK_THAT(health.state, Contains("reconnecting: left camera /nonexistent/v4l/by-id/usb-left "
                                    "is not there") &&
                               Contains("next in 1 s"));
  // The config's cameras must match the rig: the factory refuses before anything opens.
  config.cameras.left.width = 640;
  CHECK_THROWS_AS(makeHardwareFrameSource(pipescan::daemon::cameraSourceOptions(config.cameras),
                                          pipescan::daemon::encoderOptions(config.encoder), rig),
                  InputError);
}
