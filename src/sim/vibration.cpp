#include "vibration.h"

#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Stream of the tones' frequencies and phases (see counter_rng.h).
constexpr std::uint64_t kVibrationStream = 0x51B4A7Eull;

}  // namespace

Vibration::Vibration(const MotionParams& motion, std::uint64_t seed)
    : active_(motion.vibrationMm > 0.0 || motion.vibrationDeg > 0.0),
      rms_{motion.vibrationMm,  motion.vibrationMm,  motion.vibrationMm,
           motion.vibrationDeg, motion.vibrationDeg, motion.vibrationDeg},
      tones_{} {
  // Stratified over the band (each tone in its quarter, off its edges): no two tones closer
  // than 1/8 of the frequency, so their beats average out within a few periods.
  std::uint64_t draw = 0;
  for (auto& axisTones : tones_) {
    for (int m = 0; m < kTones; ++m) {
      Tone& tone = axisTones[static_cast<std::size_t>(m)];
      const double u = unitFromHash(streamKey(seed, kVibrationStream, draw++));
      tone.hz = motion.vibrationHz * (0.6 + (m + 0.25 + 0.5 * u) / kTones);
      tone.phase = kTwoPi * unitFromHash(streamKey(seed, kVibrationStream, draw++));
    }
  }
}

double Vibration::axis(int axis, double timeS) const {
  // kTones sinusoids of amplitude sqrt(2 / kTones): unit rms over time.
  const double amplitude = std::sqrt(2.0 / kTones);
  double sum = 0.0;
  for (const Tone& tone : tones_[static_cast<std::size_t>(axis)]) {
    sum += std::sin(kTwoPi * tone.hz * timeS + tone.phase);
  }
  return rms_[static_cast<std::size_t>(axis)] * amplitude * sum;
}

geometry::RigidTransform Vibration::jitter(double timeS, double scale) const {
  geometry::RigidTransform motion;
  if (!active_ || !(scale > 0.0)) return motion;
  motion.translation = scale * Eigen::Vector3d(axis(0, timeS), axis(1, timeS), axis(2, timeS));
  motion.rotation = geometry::rotationFromYawPitchRoll(
      scale * axis(3, timeS), scale * axis(4, timeS), scale * axis(5, timeS));
  return motion;
}

}  // namespace pipescan::sim::detail
