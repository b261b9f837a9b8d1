#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <poll.h>

#include <opencv2/core/mat.hpp>

#include "pipescan/hardware/clock.h"
#include "pipescan/hardware/encoder_source.h"
#include "pipescan/hardware/frame_converter.h"
#include "pipescan/hardware/frame_set_assembler.h"
#include "pipescan/hardware/retry_backoff.h"
#include "pipescan/hardware/v4l2_camera.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::hardware {

/// Options of the camera source, fixed at construction.
/// How the colour camera joins a set: Paired - its frame is one of the set, within the pairing
/// tolerance (a camera triggered with the IR pair); a set without one is dropped. Latest - the
/// IR sets do not wait for colour: each carries the newest colour frame (at most
/// colourMaxAgeNs old, else none) with its own exposure time in FrameSet::rgbTimestampNs (a
/// camera on its own clock, or slower than the IR pair).
enum class ColourSync { Paired, Latest };

/// How the IR pair is connected: two devices, or one side-by-side device (left half | right half).
enum class CameraLayout { Separate, SideBySide };

/// Options of the camera source, fixed at construction. Must be valid (the config reader checks
/// every range, naming the key; the sizes against the rig are checked here).
struct V4l2FrameSourceOptions {
  CameraLayout layout = CameraLayout::Separate;
  V4l2CameraSettings left;       ///< Separate layout.
  V4l2CameraSettings right;      ///< Separate layout.
  V4l2CameraSettings stereo;     ///< Side-by-side layout: width = both images.
  V4l2CameraSettings colour;     ///< colour.device empty: no colour camera.
  double pairToleranceMs = 2.0;  ///< Frames of one set, 0.01..100 (FrameSetAssembler).
  ColourSync colourSync = ColourSync::Paired;
  std::int64_t colourMaxAgeNs = 1'000'000'000;  ///< Latest: an older colour frame is not used.
  int y16ShiftBits = 8;                         ///< Y16 -> 8 bit shift (FrameConverter), 0..8.
  int slotsPerStream = 4;  ///< Staging images per stream (FrameSetAssembler), 2..8.
  std::int64_t retryInitialNs = 1'000'000'000;   ///< Back-off after a fault: 1, 2, 4 ... s
  std::int64_t retryMaximumNs = 30'000'000'000;  ///< ... capped here.
  CameraSettingNamer nameSetting;  ///< How messages name a setting (V4l2CameraOptions).
};

/// The robot's frame source: the IR pair (two devices, or one side-by-side device) and the
/// optional colour camera over V4L2, paired into frame sets by timestamp (FrameSetAssembler),
/// with the encoder count interpolated at each set's timestamp (EncoderSource).
/// Pixels: each dequeued buffer is converted (GREY copy, Y16 shift, YUYV/MJPG decode) once into
/// a staging image and requeued at once; a completed set's staging images are swapped into the
/// caller's FrameSet (cv::Mat swap: no second copy, and the caller's buffers become staging
/// buffers, so steady state allocates nothing). Measured choice (this 2-core x86 box, one core,
/// median of 200, docs/hardware.md): the copy out of the driver's buffer costs 0.017 ms for a
/// 1280x720 GREY frame (cache-warm; ~0.1-0.2 ms at DRAM speed for a cold DMA buffer), 0.05 ms
/// for a 2560x720 side-by-side split, 0.21 ms for Y16 >> 8, 0.30 ms for 960x540 YUYV -> BGR,
/// 2.5 ms for a 960x540 MJPG decode - all but GREY need a pass over the pixels anyway. Lending
/// the driver's buffers to the pipeline's pool instead would keep them out of the driver's
/// queue for as long as the stages hold a set (up to the pool size, 8), so a lagging stage would
/// starve the camera of buffers and make the driver drop frames.
/// Faults (device missing, busy, permission denied, unsupported format, unplugged mid-run,
/// any streaming error): next() returns Fault and health() says why in words; every camera is
/// closed, and reopened after a back-off of 1, 2, 4 ... s (capped; on `clock`, injectable), so
/// the daemon resumes by itself when the camera comes back. Counts faults and reconnects.
/// Bound to the capture thread.
class V4l2FrameSource final : public source::FrameSource {
 public:
  /// Throws InputError when the configured sizes contradict the rig (each IR image must be the
  /// rig's left/right size, a side-by-side frame twice the width, colour the rig's rgb size).
  /// `encoder` may be null (counts stay 0). Opens nothing yet (see open()).
  V4l2FrameSource(V4l2Device& device, const geometry::Rig& rig, V4l2FrameSourceOptions options,
                  const EncoderSource* encoder, Clock& clock);
  ~V4l2FrameSource() override;

  /// Opens and starts every camera now (next() does it on first use otherwise). False when one
  /// failed: health() says why and next() retries after the back-off.
  bool open();
  /// Stops and closes every camera.
  void close();

  std::string description() const override;
  const geometry::Rig& rig() const override { return rig_; }
  source::SourceStatus next(FrameSet& frame, std::chrono::nanoseconds timeout) override;
  source::SourceHealth health() const override;

  const FrameSetAssembler& assembler() const { return assembler_; }
  /// The message of the last fault ("" when none yet).
  const std::string& lastFault() const { return lastFault_; }

 private:
  struct Device {
    std::unique_ptr<V4l2Camera> camera;
    std::optional<FrameConverter> converter;
    Stream first = Stream::Left;
    bool sideBySide = false;  // also delivers Stream::Right
    ImageTarget target = ImageTarget::Grey;
  };
  source::SourceStatus faultStatus(const std::string& why);
  bool openAll();
  bool drain(Device& device, std::string& fault);
  void deliver(const AssembledSet& set, FrameSet& frame);
  bool latestColour() const { return options_.colourSync == ColourSync::Latest; }
  std::string streamingState() const;

  V4l2Device& v4l2_;
  geometry::Rig rig_;
  V4l2FrameSourceOptions options_;
  const EncoderSource* encoder_;
  Clock& clock_;
  std::vector<Device> devices_;
  std::vector<pollfd> pollFds_;
  FrameSetAssembler assembler_;
  std::array<std::array<cv::Mat, 8>, kStreamCount> staging_;
  std::array<std::int64_t, 8> stagingIndex_{};  // left stream: frame number of each slot
  // ColourSync::Latest: the newest colour frame, copied into every set while it is the newest
  // (a slower colour camera's frame serves several sets, so it cannot be swapped out).
  cv::Mat latestColour_;
  std::int64_t latestColourNs_ = 0;
  bool hasLatestColour_ = false;
  RetryBackoff backoff_;
  bool opened_ = false;
  bool faulted_ = false;
  std::int64_t leftFrameNumber_ = 0;  // every left frame seen or known lost, across reconnects
  std::uint64_t leftLost_ = 0;        // lost in the driver (sequence gaps) or undecodable
  std::string lastFault_;
  source::SourceHealth health_;
};

}  // namespace pipescan::hardware
