#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace pipescan::profile {

/// How a ring point's 3D position was measured.
enum class PointMethod : std::uint8_t {
  Stereo = 0,      ///< Triangulated from the left and right images (disparity).
  LaserPlane = 1,  ///< Left ray intersected with the laser plane (where stereo is ill-posed).
  Fused = 2,       ///< Inverse-variance combination of both along the left ray.
};

/// Why a ray's slot of the ring has no point, or that it has one (docs/outputs.md "Missing
/// wall"). Set where the decision is made: the stripe search (vision), the stereo stage, fusion
/// and the cross-section fit. Values are on the wire: never renumber, only append.
enum class WallReason : std::uint8_t {
  Measured = 0,      ///< The slot has a point on the wall.
  LaserOff = 1,      ///< No ring in the image at all (laser off, or nothing it lights is seen).
  TooFaint = 2,      ///< No stripe above the noise floor on this ray.
  Occluded = 3,      ///< A stripe partly hidden (dimmer than its neighbours, lopsided, split).
  Reflection = 4,    ///< Two stripes on the ray that the ring's continuity cannot tell apart.
  Water = 5,         ///< The laser draws on standing water here, not on the wall.
  Disagreement = 6,  ///< Stereo and the laser plane disagree beyond their errors.
  OutOfView = 7,     ///< The ray leaves the image (or its rectified range) before the stripe.
  Outlier = 8,       ///< A point far off the fitted section: not the wall (debris, glare).
  NoDepth = 9,       ///< A stripe, but neither stereo nor a laser plane gives its depth yet.
};
inline constexpr std::size_t kWallReasonCount = 10;

/// The reason's name in profiles.csv's column names and docs/outputs.md ("water", ...).
constexpr const char* wallReasonName(WallReason reason) {
  constexpr const char* kNames[kWallReasonCount] = {
      "measured", "laser_off",    "too_faint",   "occluded", "reflection",
      "water",    "disagreement", "out_of_view", "outlier",  "no_depth"};
  const auto index = static_cast<std::size_t>(reason);
  return index < kWallReasonCount ? kNames[index] : "unknown";
}

/// One measured point of the laser ring on the pipe wall. Plain value type.
struct RingPoint {
  Eigen::Vector3f positionMm = Eigen::Vector3f::Zero();  ///< In the rig (left IR camera) frame.
  float clockDeg = 0.0f;          ///< Clock position about the fitted centre (FORMAT.md), [0, 360).
  float radiusMm = 0.0f;          ///< Distance from the pipe axis, perpendicular to the axis.
  float deviationMm = 0.0f;       ///< radiusMm - fitted circle radius ("deviation from round", the
                                  ///< map's heat map; +: cavity, -: protrusion).
  float localDeviationMm = 0.0f;  ///< radiusMm - fitted oval (circle + ovality) at this clock
                                  ///< angle: the wall's local defect depth, what defect
                                  ///< segmentation uses (ovality itself is not a defect).
  float sigmaMm = 0.0f;           ///< Expected 1-sigma radial uncertainty of this point.
  float quality = 0.0f;           ///< Stripe quality in [0, 1] (contrast and fit residual).
  PointMethod method = PointMethod::Stereo;
  bool valid = false;      ///< False: this ray found no usable point; other fields undefined.
  bool hasColour = false;  ///< False: the point is outside or behind the colour camera.
  WallReason reason = WallReason::Measured;  ///< Measured when valid; else why not.
  std::uint8_t red = 0;
  std::uint8_t green = 0;
  std::uint8_t blue = 0;
};

/// The robot's pose relative to the pipe, from the cross-section, for the operator.
struct RobotPose {
  double offsetRightMm = 0.0;  ///< Rig origin's offset from the pipe axis: + = right of it.
  double offsetDownMm = 0.0;   ///< + = below the axis.
  double yawDeg = 0.0;         ///< Heading relative to the axis: + = nose turned right.
  double pitchDeg = 0.0;       ///< + = nose up.
};

/// The measured cross-section of the pipe at one frame: the product of the scan core, published
/// on the tether, logged, and accumulated into the map. Points are indexed by ray: index i was
/// cast at clock angle 360 * i / points.size() in the image and keeps that slot whether valid or
/// not, so consecutive rings can be meshed bin to bin. Value type; one writer at a time.
struct RingScan {
  std::int64_t frameIndex = 0;
  std::int64_t timestampNs = 0;
  double distanceMm = 0.0;  ///< Along the pipe from odometry, 0 at the first frame: the
                            ///< encoder fused with visual odometry (DistanceFusion) when run.
  double encoderDistanceMm = 0.0;  ///< The wheel encoder's own distance, 0 at the first frame.
  bool slipping = false;           ///< The wheels slip here (DistanceFusion's slip detector).
  bool valid = false;              ///< A cross-section was fitted (enough points, laser present).

  Eigen::Vector3d centerMm = Eigen::Vector3d::Zero();  ///< Ring centre (axis meets the laser
                                                       ///< plane), rig frame.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     ///< Unit pipe axis direction, rig frame.
  double diameterMm = 0.0;     ///< Robust fitted diameter perpendicular to the axis.
  double minDiameterMm = 0.0;  ///< Through the fitted centre, defects excluded.
  double maxDiameterMm = 0.0;
  double ovalityPct = 0.0;    ///< ASTM F1216: 100 (max - mean) / mean.
  double coveragePct = 0.0;   ///< Share of the rays that gave a valid point.
  double fitRmsMm = 0.0;      ///< RMS radial residual of the inliers.
  double waterDepthMm = 0.0;  ///< Standing water at the invert (its flat surface seen by the
                              ///< laser; those points are not the wall and are invalid), 0: none.
  RobotPose pose;
  /// Share of the ring's slots (rays) by WallReason, percent, summing to 100 (tallyWallShares).
  std::array<float, kWallReasonCount> wallSharePct{};

  std::vector<RingPoint> points;  ///< One slot per ray; reserved once, never reallocated.
};

/// Fills ring.wallSharePct from its points' reasons (a point not valid but marked Measured
/// counts as Outlier: something rejected it without saying why). Allocation-free.
inline void tallyWallShares(RingScan& ring) {
  std::array<int, kWallReasonCount> counts{};
  for (RingPoint& point : ring.points) {
    if (!point.valid && point.reason == WallReason::Measured) point.reason = WallReason::Outlier;
    if (point.valid) point.reason = WallReason::Measured;
    const auto index = static_cast<std::size_t>(point.reason);
    ++counts[index < kWallReasonCount ? index : static_cast<std::size_t>(WallReason::Outlier)];
  }
  // In double, so that a whole ring is exactly 100 and the shares sum to 100 within rounding.
  const double slots = static_cast<double>(ring.points.size());
  for (std::size_t k = 0; k < kWallReasonCount; ++k) {
    ring.wallSharePct[k] = slots > 0.0 ? static_cast<float>(100.0 * counts[k] / slots) : 0.0f;
  }
}

}  // namespace pipescan::profile
