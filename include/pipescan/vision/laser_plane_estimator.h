#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/plane.h"

namespace pipescan::vision {

/// Tuning of the online laser-plane estimate.
struct PlaneEstimatorOptions {
  double forgetting = 0.95;      ///< Weight of the past per frame (0.95: ~20 frames memory).
  int minPointsPerFrame = 50;    ///< Frames with fewer well-conditioned points are ignored.
  double maxPointSigmaMm = 2.0;  ///< Only points at least this precise feed the estimate.
};

/// Estimates the laser plane online from well-conditioned stereo points, so that no field
/// calibration is needed: each frame's points are fitted robustly (Tukey on the residuals
/// normalised by each point's sigma, seeded by the running estimate), and the inliers' weighted
/// moments are accumulated with exponential forgetting. The plane's normal points forward
/// (+z of the rig). Preallocated for `maxPointsPerFrame`; no allocation per frame. Bound to one
/// thread.
class LaserPlaneEstimator {
 public:
  LaserPlaneEstimator(int maxPointsPerFrame, const PlaneEstimatorOptions& options);

  /// Starts collecting a frame's points.
  void beginFrame() { frameCount_ = 0; }
  /// Adds a stereo point (rig frame, mm) with its 1-sigma error (mm).
  void addPoint(const Eigen::Vector3f& pointMm, float sigmaMm);
  /// Fits the frame and folds it into the running estimate. Returns true if it was used.
  bool endFrame();

  /// The current estimate, once a frame has been used.
  const std::optional<geometry::Plane>& plane() const { return plane_; }
  /// 1-sigma uncertainty of the plane's offset along its normal, mm.
  double offsetSigmaMm() const { return offsetSigmaMm_; }
  /// RMS of the last frame's inlier residuals, mm.
  double rmsResidualMm() const { return rmsResidualMm_; }
  std::int64_t framesUsed() const { return framesUsed_; }
  void reset();

 private:
  struct Moments {
    double weight = 0.0;
    double points = 0.0;
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    double weightedResidualSquared = 0.0;
  };
  static std::optional<geometry::Plane> planeFromMoments(const Moments& moments);

  PlaneEstimatorOptions options_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<float> sigmas_;
  std::vector<float> scratch_;
  int frameCount_ = 0;
  Moments accumulated_;
  std::optional<geometry::Plane> plane_;
  double offsetSigmaMm_ = 0.0;
  double rmsResidualMm_ = 0.0;
  std::int64_t framesUsed_ = 0;
};

}  // namespace pipescan::vision
