#include "pipescan/hardware/hardware_frame_source.h"

#include "pipescan/hardware/clock.h"
#include "pipescan/hardware/encoder_reader.h"
#include "pipescan/hardware/libgpiod_chip.h"
#include "pipescan/hardware/libv4l2_device.h"
#include "pipescan/hardware/v4l2_frame_source.h"

namespace pipescan::hardware {

namespace {

/// Owns the production parts and forwards to the V4l2FrameSource. Members are declared in
/// dependency order so that the source is destroyed before the encoder and the device.
class HardwareFrameSource final : public source::FrameSource {
 public:
  HardwareFrameSource(const V4l2FrameSourceOptions& cameras, EncoderReaderOptions encoder,
                      const geometry::Rig& rig)
      : encoder_(opener_, withRigScale(std::move(encoder), rig), clock_),
        source_(device_, rig, cameras, &encoder_, clock_) {
    encoder_.start();
  }
  ~HardwareFrameSource() override {
    source_.close();
    encoder_.stop();
  }

  std::string description() const override { return source_.description(); }
  const geometry::Rig& rig() const override { return source_.rig(); }
  source::SourceStatus next(FrameSet& frame, std::chrono::nanoseconds timeout) override {
    return source_.next(frame, timeout);
  }
  source::SourceHealth health() const override { return source_.health(); }

 private:
  static EncoderReaderOptions withRigScale(EncoderReaderOptions options, const geometry::Rig& rig) {
    options.mmPerCount = rig.mmPerCount();
    return options;
  }

  MonotonicClock clock_;
  LibV4l2Device device_;
  LibgpiodChipOpener opener_;
  EncoderReader encoder_;
  V4l2FrameSource source_;
};

}  // namespace

std::unique_ptr<source::FrameSource> makeHardwareFrameSource(const V4l2FrameSourceOptions& cameras,
                                                             EncoderReaderOptions encoder,
                                                             const geometry::Rig& rig) {
  return std::make_unique<HardwareFrameSource>(cameras, std::move(encoder), rig);
}

}  // namespace pipescan::hardware
