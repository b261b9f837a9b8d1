#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pipescan/hardware/clock.h"
#include "pipescan/hardware/encoder_source.h"
#include "pipescan/hardware/gpio_chip.h"
#include "pipescan/hardware/quadrature_decoder.h"
#include "pipescan/hardware/retry_backoff.h"

namespace pipescan::hardware {

/// Options of the encoder reader, fixed at construction.
/// Must be valid (the config reader checks them, naming the keys): lineA != lineB.
struct EncoderReaderOptions {
  std::string chip = "gpiochip0";  ///< GPIO chip name or path.
  unsigned lineA = 0;              ///< Line offsets of the A and B channels, distinct.
  unsigned lineB = 1;
  bool reverse = false;             ///< Count the other way.
  double mmPerCount = 1.0;          ///< From rig.yaml: Rig::mmPerCount() (distanceMmAt).
  std::size_t historyEdges = 8192;  ///< EncoderTrack capacity (8192 edges: > 2 s at 4 kHz).
  std::int64_t retryInitialNs = 1'000'000'000;
  std::int64_t retryMaximumNs = 30'000'000'000;
  std::string consumer = "pipescan-encoder";  ///< Shown by gpioinfo / `pipescan devices`.
  /// How a message names the encoder's settings `setting` ("lines"), so that the user finds
  /// what to edit: the daemon's edge names the config keys (daemon/options_from_config.h).
  /// Empty: "encoder setting lines".
  std::function<std::string(const std::string& setting)> nameSetting;
};

/// The wheel encoder on two GPIO lines: requests A and B for both-edge events, decodes them 4x
/// (QuadratureDecoder) and records each edge's count and kernel timestamp (EncoderTrack).
/// It runs its own small thread (start()): each line's kernel queue holds only 16 events, so it
/// must be drained on every edge burst, not at the capture thread's frame rate. The capture
/// thread asks countsAt() (a short mutex-guarded lookup, no allocation). A lost chip (ENODEV,
/// read error) is a fault: reported in health(), retried with back-off (the count carries on
/// from where it stopped; motion while disconnected is lost).
/// Thread-safe: countsAt/health from any thread; open/start/stop/pollOnce from the owner.
class EncoderReader final : public EncoderSource {
 public:
  EncoderReader(GpioChipOpener& opener, EncoderReaderOptions options, Clock& clock);
  ~EncoderReader() override;
  EncoderReader(const EncoderReader&) = delete;
  EncoderReader& operator=(const EncoderReader&) = delete;

  /// Opens the chip and requests the lines; false with health().state saying why (then the
  /// thread retries with back-off).
  bool open();
  /// Starts the reader thread (opens first if needed).
  void start();
  /// Stops and joins the thread; releases the lines.
  void stop();
  /// One round of the thread's work: wait up to `timeout` for edges, decode them. Returns the
  /// number of edges decoded, or -1 on a fault. For tests that drive the reader by hand.
  int pollOnce(std::chrono::nanoseconds timeout);

  EncoderSample countsAt(std::int64_t timestampNs) const override;
  EncoderHealth health() const override;
  /// Distance travelled at `timestampNs`, mm (counts x mmPerCount).
  double distanceMmAt(std::int64_t timestampNs) const {
    return countsAt(timestampNs).counts * options_.mmPerCount;
  }

 private:
  void run();
  void fault(const std::string& why);
  std::string settingName(const std::string& setting) const;

  GpioChipOpener& opener_;
  EncoderReaderOptions options_;
  Clock& clock_;
  std::unique_ptr<GpioChip> chip_;
  std::unique_ptr<GpioLines> lines_;
  std::vector<GpioEdgeEvent> events_;
  std::vector<int> levels_;
  RetryBackoff backoff_;
  bool everOpened_ = false;

  mutable std::mutex mutex_;  // guards decoder_, track_, health_
  QuadratureDecoder decoder_;
  EncoderTrack track_;
  EncoderHealth health_;

  std::atomic<bool> running_{false};
  std::mutex wakeMutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

}  // namespace pipescan::hardware
