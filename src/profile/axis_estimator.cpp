#include "pipescan/profile/axis_estimator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pipescan::profile {

AxisEstimator::AxisEstimator(const AxisEstimatorOptions& options) : options_(options) {
  warmUp_.reserve(static_cast<std::size_t>(
                      std::ceil(options.initTravelMm / std::max(options.sampleSpacingMm, 0.01))) +
                  2);
}

void AxisEstimator::reset() {
  warmUp_.clear();
  started_ = false;
  plausible_ = false;
  haveLast_ = false;
  warmUpSlipSum_.setZero();
}

void AxisEstimator::setTravelDirection(const Eigen::Vector3d& directionInRig) {
  if (!directionInRig.allFinite() || !(directionInRig.z() > 0.0)) return;
  const Eigen::Vector2d slip = directionInRig.head<2>() / directionInRig.z();
  const double maxSlope = std::tan(options_.maxSlipDeg * std::numbers::pi / 180.0);
  if (!(slip.norm() <= maxSlope)) return;
  slip_ = slip;
}

void AxisEstimator::start() {
  // Straight-line fit c = a + b s over the warm-up: b is theta - beta for a constant heading.
  double sumS = 0.0, sumSS = 0.0;
  Eigen::Vector2d sumC = Eigen::Vector2d::Zero(), sumSC = Eigen::Vector2d::Zero();
  const double origin = warmUp_.back().distanceMm;
  for (const Sample& sample : warmUp_) {
    const double s = sample.distanceMm - origin;
    sumS += s;
    sumSS += s * s;
    sumC += sample.centreMm.head<2>();
    sumSC += s * sample.centreMm.head<2>();
  }
  const double n = static_cast<double>(warmUp_.size());
  const double denominator = n * sumSS - sumS * sumS;
  if (!(denominator > 0.0)) return;
  theta_ = (n * sumSC - sumS * sumC) / denominator + warmUpSlipSum_ / n;
  const Sample& newest = warmUp_.back();
  q_ = newest.centreMm.head<2>() - newest.centreMm.z() * theta_;
  started_ = true;
}

void AxisEstimator::addRing(double distanceMm, const Eigen::Vector3d& centreMm) {
  if (!centreMm.allFinite() || !std::isfinite(distanceMm) || !(centreMm.z() > 0.0)) return;
  if (haveLast_ && std::abs(distanceMm - last_.distanceMm) < options_.sampleSpacingMm) return;
  const Sample sample{distanceMm, centreMm};
  if (!started_) {
    if (!warmUp_.empty() && distanceMm < warmUp_.back().distanceMm) {  // reversed
      warmUp_.clear();
      warmUpSlipSum_.setZero();
    }
    if (warmUp_.size() < warmUp_.capacity()) {
      warmUp_.push_back(sample);
      warmUpSlipSum_ += slip_;
    }
    last_ = sample;
    haveLast_ = true;
    if (warmUp_.back().distanceMm - warmUp_.front().distanceMm >= options_.initTravelMm) start();
  } else {
    const double ds = distanceMm - last_.distanceMm;
    const double lever = centreMm.z();
    const Eigen::Vector2d c0 = last_.centreMm.head<2>();
    const Eigen::Vector2d c1 = centreMm.head<2>();
    if (ds > 0.0) {
      // Exact solution of dq/ds = (c - q)/L - beta with c linear between the two rings and
      // beta constant.
      const Eigen::Vector2d slope = (c1 - c0) / ds + slip_;
      const double decay = std::exp(-ds / lever);
      q_ = c1 - lever * slope + (q_ - c0 + lever * slope) * decay;
    } else {
      // Reversing: the filter would run unstable backwards; keep the heading and move q along.
      q_ += ds * (theta_ - slip_);
    }
    theta_ = (c1 - q_) / lever;
    last_ = sample;
  }
  const double tiltDeg = std::atan(theta_.norm()) * 180.0 / std::numbers::pi;
  plausible_ = tiltDeg <= options_.maxTiltDeg;
}

Eigen::Vector3d AxisEstimator::axis(const Eigen::Vector3d& fallback) const {
  if (!hasEstimate()) return fallback;
  return Eigen::Vector3d(theta_.x(), theta_.y(), 1.0).normalized();
}

}  // namespace pipescan::profile
