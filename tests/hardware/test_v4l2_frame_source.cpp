// End to end on emulated hardware: simulator frames delivered by emulated V4L2 cameras and an
// emulated quadrature encoder, through the production V4l2FrameSource (and EncoderReader), then
// measured by the scan core; plus an unplug mid-run that recovers without a restart.
#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "emulated_gpio.h"
#include "emulated_v4l2.h"
#include "frame_encoding.h"
#include "manual_clock.h"
#include "pipescan/common/input_error.h"
#include "pipescan/daemon/options_from_config.h"
#include "pipescan/hardware/encoder_reader.h"
#include "pipescan/hardware/v4l2_frame_source.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "quadrature_signal.h"

using namespace pipescan;
using namespace pipescan::hardware;
using namespace pipescan::hardware::testing;
using Catch::Matchers::Contains;

namespace {

constexpr std::int64_t kBaseNs = 7'000'000'000;  // monotonic time of simulator frame 0
constexpr std::int64_t kLeftDelayNs = 100'000;   // per-camera exposure offsets, within 2 ms
constexpr std::int64_t kRightDelayNs = 400'000;
constexpr std::int64_t kColourDelayNs = 900'000;
constexpr int kFrames = 10;

/// The simulator's frames with their truth, rendered once for all tests of this file.
struct Rendered {
  Rendered() : simulator(sim::makeScenario("clean_300")) {
    for (int k = 0; k < kFrames; ++k) {
      FrameSet frame;
      simulator.render(k, frame);
      frames.push_back(FrameSet{frame.index, frame.timestampNs, frame.encoderCounts,
                                frame.left.clone(), frame.right.clone(), frame.rgb.clone()});
      diameters.push_back(simulator.truth(k).meanDiameterMm);
    }
  }
  sim::Simulator simulator;
  std::vector<FrameSet> frames;
  std::vector<double> diameters;
};

/// The simulated rig (sizes, for the tests that deliver no frames: no rendering needed).
const geometry::Rig& simulatedRig() {
  static const geometry::Rig rig = sim::makeRig("standard_300");
  return rig;
}

const Rendered& rendered() {
  static const Rendered instance;
  return instance;
}

/// The robot's devices, emulated: cameras fed frame by frame when the source polls, the
/// encoder's lines moved to each frame's count before its frame is delivered.
struct EmulatedRobot {
  enum class Layout { SeparateGreyYuyv, SideBySideY16Mjpg };

  explicit EmulatedRobot(Layout layout_)
      : layout(layout_),
        gpio(std::make_shared<EmulatedGpio>("gpiochip0", "pinctrl-emulated",
                                            std::vector<std::string>{"ENC_A", "ENC_B"})) {
    opener.add(gpio);
    const geometry::Rig& rig = simulatedRig();
    if (layout == Layout::SeparateGreyYuyv) {
      left = &driver.add("/dev/video0", irCameraSpec(rig.left.widthPx, rig.left.heightPx));
      right = &driver.add("/dev/video2", irCameraSpec(rig.right.widthPx, rig.right.heightPx));
      options.layout = CameraLayout::Separate;
      options.left = cameraConfig("/dev/video0", "GREY", rig.left.widthPx, rig.left.heightPx);
      options.right = cameraConfig("/dev/video2", "GREY", rig.right.widthPx, rig.right.heightPx);
      options.colour = cameraConfig("/dev/video4", "YUYV", rig.rgb.widthPx, rig.rgb.heightPx);
    } else {
      left = &driver.add("/dev/video0", irCameraSpec(2 * rig.left.widthPx, rig.left.heightPx));
      options.layout = CameraLayout::SideBySide;
      options.stereo = cameraConfig("/dev/video0", "Y16", 2 * rig.left.widthPx, rig.left.heightPx);
      options.colour = cameraConfig("/dev/video4", "MJPG", rig.rgb.widthPx, rig.rgb.heightPx);
    }
    colour = &driver.add("/dev/video4", colourCameraSpec());
    left->onIdle = [this] { feed(); };
    options.retryInitialNs = 1'000'000'000;
    options.nameSetting =
        pipescan::daemon::cameraSettingNamer();  // messages name the config's keys
    encoderOptions.chip = "gpiochip0";
    encoder = std::make_unique<EncoderReader>(opener, encoderOptions, clock);
    encoder->start();
  }
  ~EmulatedRobot() { encoder->stop(); }

  static V4l2CameraSettings cameraConfig(const std::string& device, const std::string& format,
                                         int width, int height) {
    V4l2CameraSettings camera;
    camera.device = device;
    camera.format = format;
    camera.width = width;
    camera.height = height;
    camera.fps = 30.0;
    camera.buffers = 4;
    return camera;
  }

  std::int64_t leftTimestamp(int k) const {
    return kBaseNs + rendered().frames[static_cast<std::size_t>(k)].timestampNs + kLeftDelayNs;
  }

  /// The sensors finish frame `next`: encoder edges up to its time first, then the images.
  void feed() {
    if (!feeding || next >= kFrames || !left->plugged()) return;
    if (next == unplugAt) {
      left->unplug();
      unplugAt = -1;
      return;
    }
    const FrameSet& frame = rendered().frames[static_cast<std::size_t>(next)];
    const std::int64_t t = leftTimestamp(next);
    driveQuadrature(*gpio, 0, 1, counts, frame.encoderCounts, t - 30'000'000, t);
    counts = frame.encoderCounts;
    REQUIRE(gpio->waitUntilConsumed());  // the reader thread has seen them, as before a DQBUF
    const std::int64_t sensorNs = kBaseNs + frame.timestampNs;
    if (layout == Layout::SeparateGreyYuyv) {
      const auto l = encodeGrey(frame.left), r = encodeGrey(frame.right);
      const auto c = encodeYuyv(frame.rgb);
      left->deliver(l.data(), l.size(), sensorNs + kLeftDelayNs);
      if (dropRightAt != next) right->deliver(r.data(), r.size(), sensorNs + kRightDelayNs);
      if (next % colourEvery == 0) colour->deliver(c.data(), c.size(), sensorNs + colourDelayNs);
    } else {
      const auto s = encodeY16(sideBySide(frame.left, frame.right));
      const auto c = encodeMjpg(frame.rgb);
      left->deliver(s.data(), s.size(), sensorNs + kLeftDelayNs);
      if (next % colourEvery == 0) colour->deliver(c.data(), c.size(), sensorNs + colourDelayNs);
    }
    ++next;
  }

  Layout layout;
  EmulatedV4l2 driver;
  EmulatedCamera* left = nullptr;
  EmulatedCamera* right = nullptr;
  EmulatedCamera* colour = nullptr;
  std::shared_ptr<EmulatedGpio> gpio;
  EmulatedGpioOpener opener;
  ManualClock clock;
  EncoderReaderOptions encoderOptions;
  std::unique_ptr<EncoderReader> encoder;
  V4l2FrameSourceOptions options;
  int next = 0;
  bool feeding = true;  ///< Deliver frames when the source polls (renders the simulator's).
  int unplugAt = -1;
  int dropRightAt = -1;
  int colourEvery = 1;                          ///< The colour camera delivers every Nth frame.
  std::int64_t colourDelayNs = kColourDelayNs;  ///< Its exposure after the frame's instant.
  std::int64_t counts = 0;
};

/// Which simulator frame a delivered set is (from its timestamp), or -1.
int frameOf(const FrameSet& set) {
  for (int k = 0; k < kFrames; ++k) {
    // V4L2 timestamps have microsecond resolution (struct timeval).
    const std::int64_t expected =
        kBaseNs + rendered().frames[static_cast<std::size_t>(k)].timestampNs + kLeftDelayNs;
    if (std::abs(expected - set.timestampNs) < 1000) {
      return k;
    }
  }
  return -1;
}

/// Measures every delivered set; checks each is the simulator's frame it claims to be.
struct Measured {
  int sets = 0, valid = 0;
  double worstDiameterErrorMm = 0.0;
  std::vector<int> frames;
};

void measure(const FrameSet& set, profile::ScanCore& core, profile::RingScan& ring,
             Measured& measured, bool exactImages) {
  const int k = frameOf(set);
  REQUIRE(k >= 0);
  const FrameSet& truth = rendered().frames[static_cast<std::size_t>(k)];
  measured.frames.push_back(k);
  CHECK(set.encoderCounts == truth.encoderCounts);
  REQUIRE(set.left.type() == CV_8UC1);
  REQUIRE(set.rgb.type() == CV_8UC3);
  REQUIRE(set.rgb.size() == truth.rgb.size());
  if (exactImages) {
    CHECK(cv::norm(set.left, truth.left, cv::NORM_INF) == 0.0);
    CHECK(cv::norm(set.right, truth.right, cv::NORM_INF) == 0.0);
  }
  FrameSet forCore = set;
  forCore.timestampNs -= kBaseNs + kLeftDelayNs;  // the scan core's odometry wants run time
  core.process(forCore, ring);
  ++measured.sets;
  if (!ring.valid) return;
  ++measured.valid;
  measured.worstDiameterErrorMm =
      std::max(measured.worstDiameterErrorMm,
               std::abs(ring.diameterMm - rendered().diameters[static_cast<std::size_t>(k)]));
}

}  // namespace

// One test case with sections: the simulator renders its frames once per process.
TEST_CASE("v4l2 source end to end on emulated cameras and encoder, measured by the scan core") {
  SECTION("separate GREY cameras and YUYV colour; the right camera loses a frame") {
    EmulatedRobot robot(EmulatedRobot::Layout::SeparateGreyYuyv);
    robot.dropRightAt = 5;  // the right camera loses one frame: that set is dropped, not mismatched
    V4l2FrameSource source(robot.driver, rendered().simulator.rig(), robot.options,
                           robot.encoder.get(), robot.clock);
    REQUIRE(source.open());
    CHECK_THAT(source.health().state,
               Contains("streaming (left camera /dev/video0 GREY 1280x720@30, right camera "
                        "/dev/video2 GREY 1280x720@30, colour camera /dev/video4 YUYV "
                        "960x540@30); encoder counting (gpiochip0 lines 0,1), 0 counts, 0 "
                        "illegal transitions"));
    profile::ScanCore core(rendered().simulator.rig(), profile::ScanCoreOptions{});
    profile::RingScan ring;
    FrameSet set;
    Measured measured;
    std::int64_t lastIndex = -1;
    for (int call = 0; call < 100 && robot.next < kFrames; ++call) {
      const auto status = source.next(set, std::chrono::milliseconds(100));
      if (status == source::SourceStatus::Timeout) continue;
      REQUIRE(status == source::SourceStatus::Frame);
      CHECK(set.index > lastIndex);
      lastIndex = set.index;
      measure(set, core, ring, measured, true);
    }
    while (source.next(set, std::chrono::milliseconds(1)) == source::SourceStatus::Frame) {
      measure(set, core, ring, measured, true);
    }
    CHECK(measured.sets == kFrames - 1);
    CHECK(std::find(measured.frames.begin(), measured.frames.end(), 5) == measured.frames.end());
    CHECK(measured.valid >= measured.sets - 2);
    CHECK(measured.worstDiameterErrorMm < 0.5);
    const source::SourceHealth health = source.health();
    CHECK(health.framesDelivered == static_cast<std::uint64_t>(kFrames - 1));
    CHECK(health.framesDropped == 1);
    CHECK(health.faults == 0);
    CHECK(source.assembler().dropped(DropReason::Unpaired) == 2);  // its left and colour frames
    CHECK(source.assembler().droppedFrom(Stream::Left) == 1);
    CHECK(source.assembler().droppedFrom(Stream::Colour) == 1);
  }

  SECTION("side-by-side Y16 stereo and MJPG colour") {
    EmulatedRobot robot(EmulatedRobot::Layout::SideBySideY16Mjpg);
    V4l2FrameSource source(robot.driver, rendered().simulator.rig(), robot.options,
                           robot.encoder.get(), robot.clock);
    profile::ScanCore core(rendered().simulator.rig(), profile::ScanCoreOptions{});
    profile::RingScan ring;
    FrameSet set;
    Measured measured;
    for (int call = 0; call < 100 && measured.sets < 8; ++call) {
      const auto status = source.next(set, std::chrono::milliseconds(100));
      if (status != source::SourceStatus::Frame) continue;
      measure(set, core, ring, measured, true);  // Y16 >> 8 restores the 8-bit frames exactly
    }
    CHECK(measured.sets == 8);
    CHECK(measured.valid >= 6);
    CHECK(measured.worstDiameterErrorMm < 0.5);
  }

  SECTION("a camera unplugged mid-run is reported, retried with back-off, resumed") {
    EmulatedRobot robot(EmulatedRobot::Layout::SeparateGreyYuyv);
    robot.unplugAt = 6;
    V4l2FrameSource source(robot.driver, rendered().simulator.rig(), robot.options,
                           robot.encoder.get(), robot.clock);
    profile::ScanCore core(rendered().simulator.rig(), profile::ScanCoreOptions{});
    profile::RingScan ring;
    FrameSet set;
    Measured measured;
    int faultsSeen = 0;
    std::vector<std::int64_t> retryTimes;
    for (int call = 0; call < 200 && robot.next < kFrames; ++call) {
      const auto status = source.next(set, std::chrono::seconds(10));
      if (status == source::SourceStatus::Fault) {
        ++faultsSeen;
        const source::SourceHealth health = source.health();
        CHECK(health.faulted);
        CHECK_THAT(health.state, Contains("reconnecting: left camera /dev/video0"));
        if (faultsSeen == 1) CHECK_THAT(health.state, Contains("unplugged (ENODEV)"));
        if (faultsSeen > 1) CHECK_THAT(health.state, Contains("is not there"));
        retryTimes.push_back(robot.clock.nowNs());
        if (faultsSeen == 4) robot.left->replug();
        continue;
      }
      if (status == source::SourceStatus::Frame) measure(set, core, ring, measured, true);
    }
    while (source.next(set, std::chrono::milliseconds(1)) == source::SourceStatus::Frame) {
      measure(set, core, ring, measured, true);
    }
    // Fault at the unplug, then failed reopens after 1, 2, 4 s of back-off, the 4th attempt
    // (after 8 s) succeeds.
    REQUIRE(faultsSeen >= 4);
    CHECK(robot.clock.sleptNs() == (1 + 2 + 4 + 8) * 1'000'000'000LL);
    const source::SourceHealth health = source.health();
    CHECK_FALSE(health.faulted);
    CHECK_THAT(health.state, Contains("streaming"));
    CHECK(health.faults == 1);
    CHECK(health.reconnects == 1);
    // No frame was rendered while the camera was away: every frame was delivered and measured.
    CHECK(measured.sets == kFrames);
    CHECK(measured.valid >= measured.sets - 2);
    CHECK(measured.worstDiameterErrorMm < 0.5);
  }
}

TEST_CASE("v4l2 source reports busy, permission denied and unsupported format as faults") {
  EmulatedRobot robot(EmulatedRobot::Layout::SeparateGreyYuyv);
  robot.feeding = false;
  SECTION("busy") {
    robot.right->failOpenWith(EBUSY);
    V4l2FrameSource source(robot.driver, simulatedRig(), robot.options, robot.encoder.get(),
                           robot.clock);
    FrameSet set;
    CHECK(source.next(set, std::chrono::seconds(10)) == source::SourceStatus::Fault);
    CHECK_THAT(source.health().state, Contains("right camera /dev/video2 is busy"));
    CHECK(robot.driver.openFds() == 0);  // the left camera was closed again
    robot.right->failOpenWith(0);
    for (int call = 0; call < 5 && source.health().faulted; ++call) {
      source.next(set, std::chrono::seconds(10));
    }
    CHECK_FALSE(source.health().faulted);
    CHECK(source.health().reconnects == 1);
  }
  SECTION("permission denied") {
    robot.colour->failOpenWith(EACCES);
    V4l2FrameSource source(robot.driver, simulatedRig(), robot.options, robot.encoder.get(),
                           robot.clock);
    FrameSet set;
    CHECK(source.next(set, std::chrono::seconds(10)) == source::SourceStatus::Fault);
    CHECK_THAT(source.health().state, Contains("colour camera /dev/video4: permission denied"));
  }
  SECTION("unsupported format") {
    robot.options.colour.format = "GREY";
    V4l2FrameSource source(robot.driver, simulatedRig(), robot.options, robot.encoder.get(),
                           robot.clock);
    FrameSet set;
    CHECK(source.next(set, std::chrono::seconds(10)) == source::SourceStatus::Fault);
    CHECK_THAT(source.health().state,
               Contains("colour camera /dev/video4 offers YUYV 640x480@30") &&
                   Contains("config asks GREY 960x540@30"));
  }
}

TEST_CASE("v4l2 source rejects camera sizes that contradict the rig") {
  EmulatedRobot robot(EmulatedRobot::Layout::SeparateGreyYuyv);
  robot.options.left.width = 640;
  robot.options.left.height = 480;
  CHECK_THROWS_WITH(
      V4l2FrameSource(robot.driver, simulatedRig(), robot.options, nullptr, robot.clock),
      Contains("[cameras.left] width x height = 640x480 but rig.yaml's left camera "
               "is 1280x720"));
}

TEST_CASE("v4l2 source reuses its buffers and drops the set of a corrupted frame") {
  EmulatedRobot robot(EmulatedRobot::Layout::SeparateGreyYuyv);
  robot.feeding = false;
  const geometry::Rig& rig = simulatedRig();
  // Synthetic frames: frame k is uniformly grey k (left) and 255 - k (right), colour grey.
  const auto colour =
      encodeYuyv(cv::Mat(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3, cv::Scalar(128, 128, 128)));
  int k = 0;
  robot.left->onIdle = [&] {
    if (k >= 30) return;
    const std::int64_t t = kBaseNs + k * 33'333'333LL;
    const auto left =
        encodeGrey(cv::Mat(rig.left.heightPx, rig.left.widthPx, CV_8UC1, cv::Scalar(k)));
    const auto right =
        encodeGrey(cv::Mat(rig.right.heightPx, rig.right.widthPx, CV_8UC1, cv::Scalar(255 - k)));
    if (k == 15) robot.right->corruptNextFrame();
    robot.left->deliver(left.data(), left.size(), t + 100'000);
    robot.right->deliver(right.data(), right.size(), t + 300'000);
    robot.colour->deliver(colour.data(), colour.size(), t + 600'000);
    ++k;
  };
  V4l2FrameSource source(robot.driver, rig, robot.options, nullptr, robot.clock);
  FrameSet frame;
  std::set<const std::uint8_t*> buffers;
  int delivered = 0;
  for (int call = 0; call < 200 && k < 30; ++call) {
    if (source.next(frame, std::chrono::milliseconds(10)) != source::SourceStatus::Frame) {
      continue;
    }
    const int value = frame.left.at<std::uint8_t>(0, 0);
    CHECK(frame.right.at<std::uint8_t>(100, 100) == 255 - value);  // both of one instant
    CHECK(std::abs(frame.rgb.at<cv::Vec3b>(10, 10)[1] - 128) <= 2);
    CHECK(value != 15);  // the corrupted instant is not delivered
    buffers.insert(frame.left.data);
    ++delivered;
  }
  CHECK(delivered == 29);
  // The left images circulate among the 4 staging slots (allocated at open) and the caller's
  // buffer (allocated once, for its first frame): nothing is allocated per frame.
  CHECK(buffers.size() <= 5);
  CHECK(source.health().framesDropped == 1);
  CHECK(source.health().framesDelivered == 29);
}

namespace {

// A colour camera on its own clock at half the IR rate (15 against 30 fps), exposing 11 ms after
// the IR pair: never within the 2 ms pairing tolerance.
void slowColour(EmulatedRobot& robot, ColourSync sync) {
  robot.colourEvery = 2;
  robot.colourDelayNs = 11'000'000;
  robot.options.colourSync = sync;
}

// Runs the robot until every IR frame was fed; the sets delivered.
std::vector<FrameSet> runRobot(EmulatedRobot& robot, V4l2FrameSource& source) {
  std::vector<FrameSet> sets;
  FrameSet set;
  for (int call = 0; call < 100 && robot.next < kFrames; ++call) {
    if (source.next(set, std::chrono::milliseconds(100)) == source::SourceStatus::Frame) {
      sets.push_back(FrameSet{set.index, set.timestampNs, set.encoderCounts, set.left.clone(),
                              set.right.clone(), set.rgb.clone(), set.rgbTimestampNs});
    }
  }
  while (source.next(set, std::chrono::milliseconds(1)) == source::SourceStatus::Frame) {
    sets.push_back(FrameSet{set.index, set.timestampNs, set.encoderCounts, set.left.clone(),
                            set.right.clone(), set.rgb.clone(), set.rgbTimestampNs});
  }
  return sets;
}

}  // namespace

TEST_CASE("A slower colour camera on its own clock: latest colour keeps every IR set") {
  const auto layout =
      GENERATE(EmulatedRobot::Layout::SeparateGreyYuyv, EmulatedRobot::Layout::SideBySideY16Mjpg);
  SECTION("paired colour loses the sets whose colour frame is not within the tolerance") {
    EmulatedRobot robot(layout);
    slowColour(robot, ColourSync::Paired);
    V4l2FrameSource source(robot.driver, rendered().simulator.rig(), robot.options,
                           robot.encoder.get(), robot.clock);
    const std::vector<FrameSet> sets = runRobot(robot, source);
    CHECK(sets.size() < static_cast<std::size_t>(kFrames) / 2);
  }
  SECTION("latest colour: every IR set, each with the newest colour frame and its own time") {
    EmulatedRobot robot(layout);
    slowColour(robot, ColourSync::Latest);
    V4l2FrameSource source(robot.driver, rendered().simulator.rig(), robot.options,
                           robot.encoder.get(), robot.clock);
    const std::vector<FrameSet> sets = runRobot(robot, source);
    REQUIRE(sets.size() == static_cast<std::size_t>(kFrames));
    CHECK(source.health().framesDropped == 0);
    std::set<std::int64_t> colourTimes;
    std::int64_t lastColourNs = 0;
    for (std::size_t i = 0; i < sets.size(); ++i) {
      const FrameSet& set = sets[i];
      INFO("set " << i);
      CHECK(frameOf(set) == static_cast<int>(i));  // IR sets in order, none lost
      if (set.rgb.empty()) {
        CHECK(i == 0);  // only before the first colour frame arrived
        continue;
      }
      REQUIRE(set.rgb.type() == CV_8UC3);
      // The colour frame of an even IR frame j <= i, at its own exposure time.
      bool matched = false;
      for (int j = 0; j <= static_cast<int>(i); j += 2) {
        const std::int64_t exposed =
            kBaseNs + rendered().frames[static_cast<std::size_t>(j)].timestampNs + 11'000'000;
        if (std::abs(set.rgbTimestampNs - exposed) < 1000) {
          matched = true;
          // The pixels are that frame's (lossy YUYV/MJPG: within a few grey levels on average).
          const cv::Mat& truth = rendered().frames[static_cast<std::size_t>(j)].rgb;
          CHECK(cv::norm(set.rgb, truth, cv::NORM_L1) / static_cast<double>(truth.total()) < 30.0);
        }
      }
      CHECK(matched);
      CHECK(set.rgbTimestampNs != set.timestampNs);
      CHECK(set.rgbTimestampNs >= lastColourNs);  // never an older colour frame than before
      lastColourNs = set.rgbTimestampNs;
      colourTimes.insert(set.rgbTimestampNs);
    }
    CHECK(colourTimes.size() >=
          static_cast<std::size_t>(kFrames) / 2 - 1);  // most colour frames used
  }
}
