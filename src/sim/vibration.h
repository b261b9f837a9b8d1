#pragma once

// High-frequency pose jitter of the crawler (motors, gears, wheels rolling over the wall's
// roughness): a small rig-frame motion, a band of sinusoids per axis drawn from the seed.

#include <array>
#include <cstdint>

#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// Per axis (x, y, z translation; yaw, pitch, roll rotation) the sum of kTones sinusoids of
/// frequencies drawn in [0.6, 1.6] x motion.vibrationHz (one in each quarter of the band) with
/// random phases, scaled so
/// that the rms over time is motion.vibrationMm (translation) or motion.vibrationDeg (rotation).
/// pipe_from_rig(t) = base(s(t)) * jitter(t). Immutable after construction; thread-safe.
class Vibration {
 public:
  static constexpr int kTones = 4;

  Vibration(const MotionParams& motion, std::uint64_t seed);

  bool active() const { return active_; }
  /// The jitter at `timeS` with the amplitudes scaled by `scale` (|speed| / speed, in [0, 1]):
  /// translation mm, rotation from yaw/pitch/roll degrees. Identity when inactive.
  geometry::RigidTransform jitter(double timeS, double scale) const;
  /// One axis' value at `timeS` before scaling (axis 0..2 mm, 3..5 degrees).
  double axis(int axis, double timeS) const;

 private:
  struct Tone {
    double hz;
    double phase;
  };
  bool active_;
  std::array<double, 6> rms_;
  std::array<std::array<Tone, kTones>, 6> tones_;
};

}  // namespace pipescan::sim::detail
