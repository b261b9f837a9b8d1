#pragma once

#include <vector>

#include <Eigen/Core>

namespace pipescan::profile {

/// Tuning of the pipe-axis estimate.
struct AxisEstimatorOptions {
  double initTravelMm = 40.0;    ///< Travel used to start the estimate (a straight-line fit).
  double sampleSpacingMm = 1.0;  ///< Keep one ring centre per this much travel.
  double maxTiltDeg = 15.0;      ///< Estimates tilted more than this are implausible: fallback.
  double maxSlipDeg = 10.0;      ///< A travel direction further off the heading is not used.
};

/// Estimates the pipe axis in the rig frame from how the ring centre moves with odometry.
/// In the rig frame the axis is the line q + t (theta, 1), theta its (small) slope and q where
/// it crosses z = 0. The crawler drives along its own z axis without slipping, which shifts the
/// line so that dq/ds = theta exactly, however the heading turns; the ring centre, where the
/// axis pierces the laser plane at distance L, is c = q + L theta. Hence q follows c through the
/// first-order filter dq/ds = (c - q) / L (integrated exactly between rings), and
/// theta = (c - q) / L. The filter starts from a straight-line fit of c over the first
/// `initTravelMm` (constant heading); the start-up error decays as exp(-s / L), so after a few
/// L of travel the estimate follows any steering.
/// A crawler that side-slips travels along (beta, 1) rather than its heading (0, 1): the line
/// then shifts by dq/ds = theta - beta, and a no-slip filter would take the ring centre's drift
/// for the axis (its tilt error is beta, ~0.3 mm of diameter at 2 deg in an oblique oval).
/// When the rig's true travel direction is measured (the colour camera's visual odometry of
/// the wall: setTravelDirection), the filter runs dq/ds = (c - q) / L - beta instead; without
/// it, beta = 0 (the no-slip model). Preallocated; no allocation per frame. Bound to one thread.
class AxisEstimator {
 public:
  explicit AxisEstimator(const AxisEstimatorOptions& options);

  /// Adds the ring centre (rig frame, mm) measured at odometry distance `distanceMm`.
  void addRing(double distanceMm, const Eigen::Vector3d& centreMm);
  /// The rig's direction of travel in its own frame (any length, forward z > 0), measured
  /// since the last ring, e.g. the visual odometry's translation between colour frames; it
  /// holds for the following rings until set again or cleared. Ignored when not finite, not
  /// forward, or more than maxSlipDeg off the heading (a tracking failure).
  void setTravelDirection(const Eigen::Vector3d& directionInRig);
  /// Back to the no-slip model (the travel direction is no longer measured).
  void clearTravelDirection() { slip_.setZero(); }
  /// The side-slip in use, (x, y) / z of the travel direction.
  const Eigen::Vector2d& slip() const { return slip_; }
  /// The unit axis (pointing forward), or `fallback` until the estimate has started.
  Eigen::Vector3d axis(const Eigen::Vector3d& fallback) const;
  /// True when axis() comes from the ring motion rather than the fallback.
  bool hasEstimate() const { return started_ && plausible_; }
  void reset();

 private:
  struct Sample {
    double distanceMm;
    Eigen::Vector3d centreMm;
  };
  void start();

  AxisEstimatorOptions options_;
  std::vector<Sample> warmUp_;  // reserved once; only used until the filter starts
  bool started_ = false;
  bool plausible_ = false;
  Eigen::Vector2d q_ = Eigen::Vector2d::Zero();              // axis crossing of z = 0, mm
  Eigen::Vector2d theta_ = Eigen::Vector2d::Zero();          // axis slope
  Eigen::Vector2d slip_ = Eigen::Vector2d::Zero();           // travel direction (x, y) / z: beta
  Eigen::Vector2d warmUpSlipSum_ = Eigen::Vector2d::Zero();  // beta summed over the warm-up
  Sample last_{0.0, Eigen::Vector3d::Zero()};
  bool haveLast_ = false;
};

}  // namespace pipescan::profile
