// `pipescan devices`' listing over the emulated cameras and GPIO chip, in a stand-in /dev.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "emulated_gpio.h"
#include "emulated_v4l2.h"
#include "pipescan/hardware/device_report.h"
#include "support/temp_dir.h"

using namespace pipescan::hardware;
using namespace pipescan::hardware::testing;
using Catch::Matchers::Contains;

namespace fs = std::filesystem;

TEST_CASE("device report lists cameras with stable names, formats, controls, and GPIO lines") {
  pipescan::testing::TempDir dev("pipescan-dev");
  for (const char* node : {"video0", "video1", "video10", "video2", "gpiochip0", "videox"}) {
    std::ofstream(dev.path() / node);
  }
  fs::create_directories(dev.path() / "v4l" / "by-id");
  fs::create_symlink("../../video2", dev.path() / "v4l" / "by-id" / "usb-Acme_Colour-video-index0");
  EmulatedV4l2 driver;
  driver.add((dev.path() / "video0").string(), irCameraSpec());
  EmulatedCameraSpec metadata = irCameraSpec();
  metadata.capabilities = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  driver.add((dev.path() / "video1").string(), metadata);
  EmulatedCamera& colour = driver.add((dev.path() / "video2").string(), colourCameraSpec());
  colour.failOpenWith(0);
  EmulatedCamera& busy = driver.add((dev.path() / "video10").string(), irCameraSpec());
  busy.failOpenWith(EACCES);
  auto chip = std::make_shared<EmulatedGpio>("gpiochip0", "pinctrl-emulated",
                                             std::vector<std::string>{"ENC_A", "ENC_B", ""});
  chip->holdLine(1, "pipescan-encoder");
  EmulatedGpioOpener opener;
  opener.add(chip);
  std::ostringstream out;
  // The emulated opener knows the chip by name; the report opens it by its path in `dev`.
  const int cameras = writeDeviceReport(out, driver, opener, dev.path());
  const std::string text = out.str();
  INFO(text);
  CHECK(cameras == 2);
  // Natural order: video0, video1, video2, video10; "videox" is no node.
  const auto at = [&](const std::string& what) { return text.find(what); };
  CHECK(at("/video0\n") < at("/video1\n"));
  CHECK(at("/video1\n") < at("/video2\n"));
  CHECK(at("/video2\n") < at("/video10\n"));
  CHECK(at("videox") == std::string::npos);
  CHECK_THAT(text,
             Contains("also " + (dev.path() / "v4l/by-id/usb-Acme_Colour-video-index0").string()));
  CHECK_THAT(text, Contains("format GREY (8-bit Greyscale)\n    1280x720 @ 60 30 fps"));
  CHECK_THAT(text, Contains("format MJPG (Motion-JPEG)"));
  CHECK_THAT(text, Contains("exposure_time_absolute (int) 1..5000 default 166 value 166"));
  CHECK_THAT(text, Contains("auto_exposure (menu) 0..3 default 3 value 3\n        1: Manual Mode\n"
                            "        3: Aperture Priority Mode"));
  CHECK_THAT(text, Contains("privacy (bool) 0..1 default 0 value 0 read-only"));
  CHECK_THAT(text, Contains("metadata capture, streaming  (not usable as a camera)"));
  CHECK_THAT(text, Contains("cannot open: Permission denied (add yourself to group 'video')"));
  CHECK_THAT(text,
             Contains("[pinctrl-emulated] 3 lines\n  line 0: \"ENC_A\" free\n"
                      "  line 1: \"ENC_B\" used by \"pipescan-encoder\"\n  line 2: unnamed free"));
  CHECK(driver.openFds() == 0);
}

TEST_CASE("device report says what to check when there are no devices") {
  pipescan::testing::TempDir dev("pipescan-dev");
  EmulatedV4l2 driver;
  EmulatedGpioOpener opener;
  std::ostringstream out;
  CHECK(writeDeviceReport(out, driver, opener, dev.path()) == 0);
  CHECK_THAT(out.str(), Contains("no cameras found (no " + (dev.path() / "video*").string() +
                                 " device): check the USB cable and `dmesg`"));
  CHECK_THAT(out.str(), Contains("no GPIO chips found"));
}
