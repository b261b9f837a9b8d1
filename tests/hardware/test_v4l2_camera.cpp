// V4l2Camera against the emulated driver: stable names, capability and format negotiation with
// the offers in the error, controls, mmap streaming with EAGAIN, timestamps, drops and faults.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <vector>

#include <catch2/catch.hpp>

#include "emulated_v4l2.h"
#include "frame_encoding.h"
#include "pipescan/daemon/options_from_config.h"
#include "pipescan/hardware/device_path.h"
#include "pipescan/hardware/v4l2_camera.h"
#include "support/temp_dir.h"

using namespace pipescan::hardware;
using namespace pipescan::hardware::testing;
using Catch::Matchers::Contains;

namespace {

V4l2CameraOptions irOptions(const std::string& device, const std::string& format = "GREY",
                            int width = 1280, int height = 720, double fps = 30.0) {
  V4l2CameraOptions options;
  options.role = "left";
  options.nameSetting = pipescan::daemon::cameraSettingNamer();  // the daemon's key names
  options.settings.device = device;
  options.settings.format = format;
  options.settings.width = width;
  options.settings.height = height;
  options.settings.fps = fps;
  options.settings.buffers = 4;
  return options;
}

std::vector<std::uint8_t> frameBytes(int width, int height, std::uint8_t value) {
  return std::vector<std::uint8_t>(static_cast<std::size_t>(width * height), value);
}

}  // namespace

TEST_CASE("camera opens, negotiates GREY 1280x720@30 and streams with EAGAIN between frames") {
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add("/dev/video0", irCameraSpec());
  V4l2Camera camera(driver, irOptions("/dev/video0"));
  const CameraResult opened = camera.open();
  INFO(opened.message);
  REQUIRE(opened.ok());
  CHECK(camera.layout().width == 1280);
  CHECK(camera.layout().bytesPerLine == 1280);
  CHECK(camera.fps() == Approx(30.0));
  CHECK(emulated.fps() == Approx(30.0));
  CHECK(camera.bufferCount() == 4);
  REQUIRE(camera.start().ok());
  CHECK(emulated.queuedBuffers() == 4);

  CapturedFrame frame;
  CHECK(camera.dequeue(frame) == DequeueStatus::Again);
  const auto bytes = frameBytes(1280, 720, 77);
  REQUIRE(emulated.deliver(bytes.data(), bytes.size(), 12'345'678'000));
  REQUIRE(camera.dequeue(frame) == DequeueStatus::Frame);
  CHECK(frame.timestampNs == 12'345'678'000);
  CHECK(frame.bytesUsed == bytes.size());
  CHECK(frame.data[1000] == 77);
  CHECK(frame.lostBefore == 0);
  CHECK(emulated.queuedBuffers() == 3);
  REQUIRE(camera.requeue(frame));
  CHECK(emulated.queuedBuffers() == 4);
  camera.close();
  CHECK(driver.openFds() == 0);
  CHECK(driver.mappedBuffers() == 0);
}

TEST_CASE("camera counts the frames the driver dropped (sequence gaps)") {
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add("/dev/video0", irCameraSpec());
  V4l2Camera camera(driver, irOptions("/dev/video0"));
  REQUIRE(camera.open().ok());
  REQUIRE(camera.start().ok());
  const auto bytes = frameBytes(1280, 720, 1);
  // Nobody dequeues: four buffers fill, the next two frames find no buffer and are lost.
  for (int k = 0; k < 6; ++k) emulated.deliver(bytes.data(), bytes.size(), 1'000'000 * (k + 1));
  CapturedFrame frame;
  for (int k = 0; k < 4; ++k) {
    REQUIRE(camera.dequeue(frame) == DequeueStatus::Frame);
    REQUIRE(camera.requeue(frame));
  }
  emulated.deliver(bytes.data(), bytes.size(), 7'000'000);
  REQUIRE(camera.dequeue(frame) == DequeueStatus::Frame);
  CHECK(frame.sequence == 6);
  CHECK(frame.lostBefore == 2);
  CHECK(camera.framesLost() == 2);
}

TEST_CASE("camera stamps frames itself when the driver's timestamps are not monotonic") {
  EmulatedV4l2 driver;
  EmulatedCameraSpec spec = irCameraSpec();
  spec.monotonicTimestamps = false;
  EmulatedCamera& emulated = driver.add("/dev/video0", spec);
  V4l2Camera camera(driver, irOptions("/dev/video0"));
  REQUIRE(camera.open().ok());
  REQUIRE(camera.start().ok());
  const auto bytes = frameBytes(1280, 720, 1);
  emulated.deliver(bytes.data(), bytes.size(), 42);
  CapturedFrame frame;
  REQUIRE(camera.dequeue(frame) == DequeueStatus::Frame);
  CHECK(frame.timestampNs > 1'000'000);  // CLOCK_MONOTONIC now, not the driver's 42
  CHECK(camera.clockFallbacks() == 1);
}

TEST_CASE("camera says what the device offers when the format is not offered") {
  EmulatedV4l2 driver;
  driver.add("/dev/video2", colourCameraSpec());
  V4l2Camera camera(driver, irOptions("/dev/video2", "GREY", 1280, 720, 60.0));
  const CameraResult result = camera.open();
  CHECK(result.error == EINVAL);
  CHECK_THAT(result.message,
             Contains("left camera /dev/video2 offers YUYV 640x480@30, YUYV 960x540@30, MJPG "
                      "1280x720@30, MJPG 960x540@30; config asks GREY 1280x720@60"));
  CHECK_FALSE(camera.isOpen());
  CHECK(driver.openFds() == 0);
  // An offered size at a rate it does not offer fails the same way.
  V4l2Camera fast(driver, irOptions("/dev/video2", "YUYV", 640, 480, 60.0));
  CHECK_THAT(fast.open().message, Contains("config asks YUYV 640x480@60"));
  // The right one opens.
  V4l2Camera good(driver, irOptions("/dev/video2", "MJPG", 1280, 720, 30.0));
  CHECK(good.open().ok());
}

TEST_CASE("camera negotiates Y16 and 60 fps where offered") {
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add("/dev/video0", irCameraSpec());
  V4l2Camera y16(driver, irOptions("/dev/video0", "Y16"));
  REQUIRE(y16.open().ok());
  CHECK(y16.layout().format == PixelFormat::Y16);
  CHECK(y16.layout().bytesPerLine == 2560);
  y16.close();
  V4l2Camera fast(driver, irOptions("/dev/video0", "GREY", 1280, 720, 60.0));
  REQUIRE(fast.open().ok());
  CHECK(emulated.fps() == Approx(60.0));
}

TEST_CASE("camera rejects a node that cannot stream video capture") {
  EmulatedV4l2 driver;
  EmulatedCameraSpec metadata = irCameraSpec();
  metadata.capabilities = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  driver.add("/dev/video1", metadata);
  V4l2Camera camera(driver, irOptions("/dev/video1"));
  const CameraResult result = camera.open();
  CHECK(result.error == ENOTTY);
  CHECK_THAT(result.message, Contains("metadata node"));
}

TEST_CASE("camera applies manual exposure, gain and named controls") {
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add("/dev/video0", irCameraSpec());
  V4l2CameraOptions options = irOptions("/dev/video0");
  options.settings.exposureUs = 2500;
  options.settings.gain = 12;
  options.settings.controls = {{"Brightness", -10}};
  V4l2Camera camera(driver, options);
  const CameraResult result = camera.open();
  INFO(result.message);
  REQUIRE(result.ok());
  CHECK(emulated.control(V4L2_CID_EXPOSURE_AUTO) == V4L2_EXPOSURE_MANUAL);
  CHECK(emulated.control(V4L2_CID_EXPOSURE_ABSOLUTE) == 25);  // 100 us units
  CHECK(emulated.control(V4L2_CID_GAIN) == 12);
  CHECK(emulated.control(V4L2_CID_BRIGHTNESS) == -10);
}

TEST_CASE("camera names unknown controls and out-of-range values") {
  EmulatedV4l2 driver;
  driver.add("/dev/video0", irCameraSpec());
  SECTION("unknown") {
    V4l2CameraOptions options = irOptions("/dev/video0");
    options.settings.controls = {{"sharpness", 3}};
    V4l2Camera camera(driver, options);
    const CameraResult result = camera.open();
    CHECK(result.error == EINVAL);
    CHECK_THAT(result.message, Contains("[cameras.left] controls.sharpness"));
    CHECK_THAT(result.message, Contains("has no control 'sharpness' (it has: brightness, gain, "
                                        "auto_exposure, exposure_time_absolute)"));
  }
  SECTION("out of range") {
    V4l2CameraOptions options = irOptions("/dev/video0");
    options.settings.gain = 400;
    V4l2Camera camera(driver, options);
    const CameraResult result = camera.open();
    CHECK(result.error == ERANGE);
    CHECK_THAT(result.message, Contains("[cameras.left] gain = 400 is out of range for control "
                                        "'gain' of left camera /dev/video0: 0..255 step 1"));
  }
}

TEST_CASE("camera reports busy, permission denied and a missing device") {
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add("/dev/video0", irCameraSpec());
  V4l2Camera camera(driver, irOptions("/dev/video0"));
  emulated.failOpenWith(EBUSY);
  CameraResult result = camera.open();
  CHECK(result.error == EBUSY);
  CHECK_THAT(result.message, Contains("is busy") && Contains("fuser /dev/video0"));
  emulated.failOpenWith(EACCES);
  result = camera.open();
  CHECK(result.error == EACCES);
  CHECK_THAT(result.message, Contains("permission denied") && Contains("video"));
  emulated.failOpenWith(0);
  V4l2Camera missing(driver, irOptions("/dev/video9"));
  result = missing.open();
  CHECK(result.error == ENOENT);
  CHECK_THAT(result.message, Contains("check the USB cable"));
  // Another program streaming from the node: the driver refuses its buffers (EBUSY).
  V4l2Camera first(driver, irOptions("/dev/video0"));
  REQUIRE(first.open().ok());
  V4l2Camera second(driver, irOptions("/dev/video0"));
  result = second.open();
  CHECK(result.error == EBUSY);
  CHECK_THAT(result.message, Contains("busy"));
}

TEST_CASE("camera reports ENODEV when unplugged while streaming and reopens after a replug") {
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add("/dev/video0", irCameraSpec());
  V4l2Camera camera(driver, irOptions("/dev/video0"));
  REQUIRE(camera.open().ok());
  REQUIRE(camera.start().ok());
  emulated.unplug();
  CapturedFrame frame;
  CHECK(camera.dequeue(frame) == DequeueStatus::Lost);
  camera.close();
  CHECK(driver.openFds() == 0);
  CHECK(camera.open().error == ENOENT);
  emulated.replug();
  REQUIRE(camera.open().ok());
  REQUIRE(camera.start().ok());
  const auto bytes = frameBytes(1280, 720, 5);
  emulated.deliver(bytes.data(), bytes.size(), 99'000);
  REQUIRE(camera.dequeue(frame) == DequeueStatus::Frame);
  CHECK(frame.sequence == 0);
}

TEST_CASE("camera opens by stable name and says what it resolved") {
  pipescan::testing::TempDir dir("pipescan-v4l");
  std::filesystem::create_directories(dir.path() / "v4l" / "by-id");
  const std::string node = (dir.path() / "video3").string();
  const std::string stable = (dir.path() / "v4l" / "by-id" / "usb-Acme_IR-video-index0").string();
  std::filesystem::create_symlink("../../video3", stable);  // relative, as udev makes
  const ResolvedDevicePath resolved = resolveDevicePath(stable);
  CHECK(resolved.node == node);
  CHECK(resolved.describe() == stable + " -> " + node);
  EmulatedV4l2 driver;
  EmulatedCamera& emulated = driver.add(node, irCameraSpec());
  V4l2Camera camera(driver, irOptions(stable));
  REQUIRE(camera.open().ok());
  CHECK(camera.path().node == node);
  CHECK_THAT(camera.name(), Contains("-> " + node));
  CHECK(emulated.opens() == 1);
  CHECK(resolveDevicePath("/dev/video0").describe() == "/dev/video0");
}
