#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::profile {

/// The pipe wall as the ring scan measured it at a colour exposure: a cylinder in the rig
/// (left IR camera) frame. From RingScan: pointMm = centerMm, axis, radiusMm = diameterMm / 2.
/// Plain value type.
struct WallCylinder {
  Eigen::Vector3d pointMm = Eigen::Vector3d::Zero();  ///< A point on the axis, rig frame.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    ///< Unit axis direction (forward, +z).
  double radiusMm = 0.0;                              ///< 0: unknown (no motion is solved).
  /// Standing water at the invert (RingScan::waterDepthMm), 0: none. The colour camera sees the
  /// water's surface and the wall mirrored in it there, not the wall: no point below the water
  /// line (with a margin) is tracked. "Down" is the rig's +y across the axis.
  double waterDepthMm = 0.0;
};

/// The rig's motion relative to the wall between two consecutive colour exposures, from the
/// wall texture's motion in the colour camera (VisualOdometry). Plain value type.
struct VisualMotion {
  std::int64_t fromTimestampNs = 0;  ///< Exposure of the earlier colour image.
  std::int64_t toTimestampNs = 0;    ///< Exposure of the later one.
  /// Where the rig origin went, in the rig frame at fromTimestampNs, mm: the travel's direction
  /// and size (side-slip shows as its direction departing from +z, the heading).
  Eigen::Vector3d translationMm = Eigen::Vector3d::Zero();
  /// The rig's rotation over the interval as a rotation vector (axis x angle, rad), rig frame
  /// at fromTimestampNs: X_from = rotation(X_to) + translationMm for a rig-frame point X_to.
  Eigen::Vector3d rotationRad = Eigen::Vector3d::Zero();
  double alongAxisMm = 0.0;    ///< translationMm . the wall's axis: travel along the pipe (signed).
  int trackedPoints = 0;       ///< Wall points tracked from one image to the next with a depth.
  int inlierPoints = 0;        ///< Those consistent with the solved motion.
  double rmsResidualPx = 0.0;  ///< Reprojection rms of the inliers, full-size colour pixels.
  /// 1-sigma of alongAxisMm from the solve's covariance and residuals, mm.
  double alongAxisSigmaMm = 0.0;
  bool valid = false;  ///< False: no motion (first image, too few points, no wall, bad fit).
};

/// Tuning of the visual odometry; validated at construction (throws InputError naming the key).
struct VisualOdometryOptions {
  int downscale = 2;               ///< The colour image is tracked at 1/downscale size, 1..8.
  int gridColumns = 16;            ///< Candidate points: the best corner of each grid cell,
  int gridRows = 9;                ///< gridColumns x gridRows cells over the image.
  int pyramidLevels = 3;           ///< Lucas-Kanade pyramid levels above the tracked image.
  int lkWindowPx = 11;             ///< Lucas-Kanade window (tracked image pixels), odd (above ~13
                                   ///< OpenCV's scratch no longer fits its stack buffers).
  double maxWallDepthMm = 700.0;   ///< Farther wall (small in the image, dim lamp) not used.
  double minWallDepthMm = 40.0;    ///< Nearer points (the rig's own shadow, blur) not used.
  int minInliers = 12;             ///< Fewer consistent points: the motion is invalid.
  double inlierPx = 1.5;           ///< Inlier gate on the reprojection error, full-size pixels.
  double maxTranslationMm = 60.0;  ///< A larger step between exposures is a tracking failure.
};

/// Visual odometry from the colour camera on the measured wall (metric: each tracked wall point
/// gets its depth from the ring scan's cylinder along its colour ray). Feed every colour image
/// in exposure order with the wall cylinder measured nearest to it; each call returns the
/// motion since the previous image. Bound to one thread; buffers allocated at construction
/// (OpenCV's Lucas-Kanade allocates its own small scratch per call).
class VisualOdometry {
 public:
  VisualOdometry(const geometry::Rig& rig, const VisualOdometryOptions& options);

  /// Tracks `bgr` (CV_8UC3, the rig's colour image size; anything else resets and returns an
  /// invalid motion) against the previous image and solves the rig's motion between them.
  /// `wall`: the cylinder measured nearest this image's exposure; the points tracked from this
  /// image at the next call get their depths from it. A time that does not increase resets.
  const VisualMotion& addImage(const cv::Mat& bgr, std::int64_t timestampNs,
                               const WallCylinder& wall);
  /// Forgets the previous image (the next addImage returns an invalid motion).
  void reset();
  const VisualMotion& lastMotion() const { return motion_; }
  const VisualOdometryOptions& options() const { return options_; }

 private:
  struct Track {
    Eigen::Vector3d pointInRigMm;  // on the wall, rig frame at the previous exposure
    Eigen::Vector2d rayTo;         // undistorted normalised ray in the colour camera, now
  };
  void toGray(const cv::Mat& bgr, cv::Mat& gray);
  void flattenLighting(const cv::Mat& gray, cv::Mat& flat);
  void detectCandidates(const cv::Mat& gray);
  Eigen::Vector2d fullSizePixel(const cv::Point2f& tracked) const;
  bool underWater(const Eigen::Vector3d& onWallInRig) const;
  void collectTracks();
  void solveMotion();
  double squaredResidualPx(const Track& track, const Eigen::Matrix3d& rotation,
                           const Eigen::Vector3d& translation) const;

  geometry::CameraModel camera_;
  geometry::RigidTransform rgbFromLeft_;
  VisualOdometryOptions options_;
  cv::Mat smallBgr_;                    // this image, tracked size, colour
  cv::Mat grayScratch_;                 // this image, tracked size, before flattenLighting
  std::vector<std::int32_t> integral_;  // its integral image
  cv::Mat gray_[2];                     // tracked-size flattened images, previous / current
  std::vector<cv::Mat> pyramid_[2];     // their LK pyramids
  std::vector<cv::Point2f> fromPx_, toPx_;
  std::vector<Eigen::Vector3d> fromRig_;  // fromPx_'s wall points, rig frame then
  std::vector<unsigned char> status_;
  std::vector<float> error_;
  std::vector<Track> tracks_;
  std::vector<double> residuals_;
  cv::Mat eigen_;  // min-eigenvalue map for the candidates
  int current_ = 0;
  bool havePrevious_ = false;
  std::int64_t previousNs_ = 0;
  WallCylinder previousWall_;
  VisualMotion motion_;
};

/// Depth along a rig-frame ray (origin + s direction, s > 0) to where it meets the inside of
/// `wall`; negative when it does not (parallel to the axis, or outside the cylinder).
double rayCylinderDepth(const Eigen::Vector3d& originMm, const Eigen::Vector3d& direction,
                        const WallCylinder& wall);

}  // namespace pipescan::profile
