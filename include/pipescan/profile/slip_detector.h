#pragma once

#include <cstdint>
#include <vector>

namespace pipescan::profile {

/// A stretch of the run where the wheels slipped: the encoder ran ahead of the wall's visual
/// travel beyond the noise. Distances are the fused distance along the pipe (profiles.csv's
/// distance_mm); travels are path lengths (forward and back both count). Plain value type.
struct WheelSlip {
  double fromDistanceMm = 0.0;  ///< Where the slipping started.
  double toDistanceMm = 0.0;    ///< Where it ended (the last sample while still slipping).
  std::int64_t fromTimestampNs = 0;
  std::int64_t toTimestampNs = 0;
  double encoderTravelMm = 0.0;  ///< What the encoder counted over the stretch.
  double visualTravelMm = 0.0;   ///< What the colour camera saw the rig travel.
  /// Encoder over-read: 100 (encoder - visual) / visual, %.
  double slipPct() const {
    return visualTravelMm > 0.0 ? 100.0 * (encoderTravelMm - visualTravelMm) / visualTravelMm : 0.0;
  }
  bool open = false;  ///< Still slipping at the last sample (the run ended inside it).
};

/// Tuning of the slip detection; validated at construction (throws InputError naming the key).
struct SlipDetectorOptions {
  /// The smallest over-read called slip, %. Half of it is the detector's allowance for the
  /// visual odometry's scale error and the encoder's noise (CUSUM drift).
  double minSlipPct = 5.0;
  /// CUSUM decision threshold: how far (mm) the encoder must run ahead of the visual travel,
  /// beyond the allowance, before a stretch is called slip (and after, behind, to end it).
  double decisionMm = 6.0;
  double minStretchMm = 40.0;  ///< Shorter stretches (visual travel) are corrected, not reported.
  int maxStretches = 256;      ///< Reported stretches kept (preallocated); more are counted.
};

/// Fuses the encoder's distance with the visual odometry's travel and finds where the wheels
/// slip (pure: numbers in, numbers out). Fed at every colour exposure with the encoder distance
/// then and the visual step since the previous exposure. While the two agree the distance is the
/// encoder's (the better of the two over a run); a two-sided CUSUM on the path lengths detects
/// the encoder running ahead, dates the start back to where the excess began, and from there
/// the distance follows the visual travel until the encoder agrees again (dated back alike).
/// Stops (both still) and reversals (both backwards) agree. Bound to one thread; allocates only
/// at construction.
class SlipDetector {
 public:
  explicit SlipDetector(const SlipDetectorOptions& options);

  /// One colour exposure at `timestampNs`: the encoder distance then (mm, signed, cumulative)
  /// and the visual step along the pipe since the previous exposure (mm, signed), or
  /// `visualValid` false when the colour camera saw no motion (the encoder's step is used,
  /// scaled by the current slip when slipping). The first call sets the origin.
  void addSample(std::int64_t timestampNs, double encoderMm, double visualStepMm, bool visualValid);
  /// The fused distance (mm) of a frame whose encoder distance is `encoderMm`, from the last
  /// sample on (the encoder's step since, scaled by the current slip when slipping).
  double distanceAt(double encoderMm) const;
  /// Closes an open stretch at the last sample (end of run); stretches() then has it, open.
  void finish();
  void reset();

  bool slipping() const { return slipping_; }
  /// The current stretch's over-read so far (0 when not slipping).
  double currentSlipPct() const;
  /// The stretches reported so far, in order (an open one only after finish()).
  const std::vector<WheelSlip>& stretches() const { return stretches_; }
  int droppedStretches() const { return droppedStretches_; }
  const SlipDetectorOptions& options() const { return options_; }

 private:
  struct State {
    std::int64_t timestampNs = 0;
    double encoderMm = 0.0;      // signed cumulative encoder distance
    double visualMm = 0.0;       // signed cumulative visual travel
    double distanceMm = 0.0;     // fused distance
    double encoderPathMm = 0.0;  // encoder path length
    double visualPathMm = 0.0;   // visual path length
  };
  void report(const State& from, const State& to, bool open);
  double overRead() const;  // the current stretch's over-read as a fraction, >= minSlip

  SlipDetectorOptions options_;
  bool started_ = false;
  bool slipping_ = false;
  State now_;
  State candidate_;  // where the CUSUM was last 0: a stretch's start (or end) if it triggers
  State stretchStart_;
  double cusum_ = 0.0;
  std::vector<WheelSlip> stretches_;
  int droppedStretches_ = 0;
};

}  // namespace pipescan::profile
