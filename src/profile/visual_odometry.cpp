#include "pipescan/profile/visual_odometry.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "pipescan/common/input_error.h"

namespace pipescan::profile {

namespace {

void requireRange(const std::string& key, double value, double min, double max) {
  if (!(value >= min && value <= max)) {
    throw InputError("visual odometry option '" + key + "' must be in [" + std::to_string(min) +
                     ", " + std::to_string(max) + "], got " + std::to_string(value));
  }
}

const VisualOdometryOptions& validated(const VisualOdometryOptions& options) {
  requireRange("downscale", options.downscale, 1, 8);
  requireRange("grid_columns", options.gridColumns, 2, 64);
  requireRange("grid_rows", options.gridRows, 2, 64);
  requireRange("pyramid_levels", options.pyramidLevels, 0, 6);
  requireRange("lk_window_px", options.lkWindowPx, 5, 51);
  requireRange("min_wall_depth_mm", options.minWallDepthMm, 1.0, 10000.0);
  requireRange("max_wall_depth_mm", options.maxWallDepthMm, options.minWallDepthMm + 1.0, 20000.0);
  requireRange("min_inliers", options.minInliers, 6, 10000);
  requireRange("inlier_px", options.inlierPx, 0.1, 20.0);
  requireRange("max_translation_mm", options.maxTranslationMm, 1.0, 1000.0);
  return options;
}

Eigen::Matrix3d rotationFromVector(const Eigen::Vector3d& rotationRad) {
  const double angle = rotationRad.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotationRad / angle).toRotationMatrix();
}

// Gauss-Newton on a handful of parameters: a numerical Jacobian costs 7 projections per point,
// nothing next to the tracking, and keeps the model (rig motion, then the colour camera's
// extrinsics) in one place.
constexpr double kJacobianStep = 1e-6;
constexpr int kHuberIterations = 6;
constexpr int kGatedIterations = 4;
constexpr double kMadToSigma = 1.4826;
// The lighting flattening: local mean over (2 r + 1)^2 tracked pixels; contrast x gain + 128.
constexpr int kFlattenRadiusPx = 8;
constexpr float kFlattenFloorDn = 6.0f;
constexpr float kFlattenGain = 400.0f;
// Above the measured water line too: the meniscus, wet glints and a wavy surface.
constexpr double kWaterMarginMm = 15.0;

}  // namespace

double rayCylinderDepth(const Eigen::Vector3d& originMm, const Eigen::Vector3d& direction,
                        const WallCylinder& wall) {
  // |w - (w.a) a|^2 = r^2 with w = origin + s direction - point: a quadratic in s.
  const Eigen::Vector3d& axis = wall.axis;
  const Eigen::Vector3d offset = originMm - wall.pointMm;
  const Eigen::Vector3d offsetAcross = offset - offset.dot(axis) * axis;
  const Eigen::Vector3d directionAcross = direction - direction.dot(axis) * axis;
  const double a = directionAcross.squaredNorm();
  const double b = 2.0 * offsetAcross.dot(directionAcross);
  const double c = offsetAcross.squaredNorm() - wall.radiusMm * wall.radiusMm;
  if (a < 1e-12 || c >= 0.0) return -1.0;  // along the axis, or the origin outside the wall
  const double discriminant = b * b - 4.0 * a * c;  // > 0 since c < 0
  return (-b + std::sqrt(discriminant)) / (2.0 * a);
}

VisualOdometry::VisualOdometry(const geometry::Rig& rig, const VisualOdometryOptions& options)
    : camera_(rig.rgb), rgbFromLeft_(rig.rgbFromLeft), options_(validated(options)) {
  const int width = camera_.widthPx / options_.downscale;
  const int height = camera_.heightPx / options_.downscale;
  if (width < 32 || height < 32) {
    throw InputError("visual odometry: the colour camera (" + std::to_string(camera_.widthPx) +
                     "x" + std::to_string(camera_.heightPx) + " px) at downscale " +
                     std::to_string(options_.downscale) + " is too small to track; lower it");
  }
  const cv::Size winSize(options_.lkWindowPx, options_.lkWindowPx);
  for (int i = 0; i < 2; ++i) {
    gray_[i].create(height, width, CV_8UC1);
    gray_[i].setTo(0);
    // Builds the pyramids' buffers once; later frames of the same size reuse them.
    cv::buildOpticalFlowPyramid(gray_[i], pyramid_[i], winSize, options_.pyramidLevels, false);
  }
  eigen_.create(height, width, CV_32FC1);
  grayScratch_.create(height, width, CV_8UC1);
  smallBgr_.create(height, width, CV_8UC3);
  integral_.assign(static_cast<std::size_t>((width + 1) * (height + 1)), 0);
  const auto cells = static_cast<std::size_t>(options_.gridColumns * options_.gridRows);
  fromPx_.reserve(cells);
  toPx_.reserve(cells);
  status_.reserve(cells);
  error_.reserve(cells);
  tracks_.reserve(cells);
  residuals_.reserve(cells);
  fromRig_.reserve(cells);
}

void VisualOdometry::reset() {
  havePrevious_ = false;
  motion_ = VisualMotion{};
}

void VisualOdometry::toGray(const cv::Mat& bgr, cv::Mat& gray) {
  // Box-average downscale, then grey: OpenCV's vectorised paths, into buffers allocated at
  // construction (a scalar loop over the full image cost twice as much as all the rest).
  cv::resize(bgr, smallBgr_, gray.size(), 0.0, 0.0, cv::INTER_AREA);
  cv::cvtColor(smallBgr_, gray, cv::COLOR_BGR2GRAY);
}

void VisualOdometry::flattenLighting(const cv::Mat& gray, cv::Mat& flat) {
  // The head-lamp moves with the camera: its fall-off over the wall (bright near, dark far)
  // stays put in the image while the texture flows, and pulls Lucas-Kanade's flow towards zero
  // (~8 % short in the simulator). The texture's contrast against its local mean does not.
  const int width = gray.cols;
  const int height = gray.rows;
  const int stride = width + 1;
  for (int x = 0; x <= width; ++x) integral_[static_cast<std::size_t>(x)] = 0;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = gray.ptr<std::uint8_t>(y);
    std::int32_t rowSum = 0;
    std::int32_t* above = &integral_[static_cast<std::size_t>(y * stride)];
    std::int32_t* out = above + stride;
    out[0] = 0;
    for (int x = 0; x < width; ++x) {
      rowSum += row[x];
      out[x + 1] = above[x + 1] + rowSum;
    }
  }
  const int radius = kFlattenRadiusPx;
  for (int y = 0; y < height; ++y) {
    const int y0 = std::max(0, y - radius);
    const int y1 = std::min(height, y + radius + 1);
    const std::uint8_t* row = gray.ptr<std::uint8_t>(y);
    auto* out = flat.ptr<std::uint8_t>(y);
    const std::int32_t* top = &integral_[static_cast<std::size_t>(y0 * stride)];
    const std::int32_t* bottom = &integral_[static_cast<std::size_t>(y1 * stride)];
    for (int x = 0; x < width; ++x) {
      const int x0 = std::max(0, x - radius);
      const int x1 = std::min(width, x + radius + 1);
      const std::int32_t sum = bottom[x1] - bottom[x0] - top[x1] + top[x0];
      const float mean = static_cast<float>(sum) / static_cast<float>((x1 - x0) * (y1 - y0));
      const float contrast = (static_cast<float>(row[x]) - mean) / (mean + kFlattenFloorDn);
      out[x] = cv::saturate_cast<std::uint8_t>(128.0f + kFlattenGain * contrast);
    }
  }
}

void VisualOdometry::detectCandidates(const cv::Mat& gray) {
  // The best corner of each grid cell (not the best corners overall): points spread around the
  // wall and over its depths separate the travel from the turn.
  fromPx_.clear();
  fromRig_.clear();
  cv::cornerMinEigenVal(gray, eigen_, 3);
  double maxEigen = 0.0;
  cv::minMaxLoc(eigen_, nullptr, &maxEigen);
  const double minEigen = 0.01 * maxEigen;
  const int margin = options_.lkWindowPx / 2 + 2;
  const int cellWidth = (gray.cols - 2 * margin) / options_.gridColumns;
  const int cellHeight = (gray.rows - 2 * margin) / options_.gridRows;
  const Eigen::Matrix3d leftFromRgb = rgbFromLeft_.rotation.transpose();
  const Eigen::Vector3d rgbOriginInRig = -(leftFromRgb * rgbFromLeft_.translation);
  for (int row = 0; row < options_.gridRows; ++row) {
    for (int column = 0; column < options_.gridColumns; ++column) {
      const cv::Rect cell(margin + column * cellWidth, margin + row * cellHeight, cellWidth,
                          cellHeight);
      double best = 0.0;
      cv::Point bestAt;
      cv::minMaxLoc(eigen_(cell), nullptr, &best, nullptr, &bestAt);
      if (best <= minEigen) continue;
      const cv::Point2f at(static_cast<float>(cell.x + bestAt.x),
                           static_cast<float>(cell.y + bestAt.y));
      // The point's full-size pixel (pixel centres at integers), its ray and its wall depth.
      const std::optional<Eigen::Vector2d> ray = camera_.unproject(fullSizePixel(at));
      if (!ray) continue;
      const Eigen::Vector3d direction = leftFromRgb * Eigen::Vector3d(ray->x(), ray->y(), 1.0);
      const double depth = rayCylinderDepth(rgbOriginInRig, direction, previousWall_);
      if (depth < options_.minWallDepthMm || depth > options_.maxWallDepthMm) continue;
      const Eigen::Vector3d onWall = rgbOriginInRig + depth * direction;
      if (underWater(onWall)) continue;
      fromPx_.push_back(at);
      fromRig_.push_back(onWall);
    }
  }
}

bool VisualOdometry::underWater(const Eigen::Vector3d& onWallInRig) const {
  // Measured through the surface the water would be 1.3x too far, and what is seen on it is the
  // wall's mirror image, which moves the other way: 20 mm of water cost 18 % of the scale.
  const WallCylinder& wall = previousWall_;
  if (wall.waterDepthMm <= 0.0) return false;
  const Eigen::Vector3d down = (Eigen::Vector3d::UnitY() - wall.axis.y() * wall.axis).normalized();
  const double belowAxisMm = (onWallInRig - wall.pointMm).dot(down);
  return belowAxisMm > wall.radiusMm - wall.waterDepthMm - kWaterMarginMm;
}

Eigen::Vector2d VisualOdometry::fullSizePixel(const cv::Point2f& tracked) const {
  // Pixel centres at integers in both images: a tracked pixel covers downscale full ones.
  const double scale = options_.downscale;
  return {(static_cast<double>(tracked.x) + 0.5) * scale - 0.5,
          (static_cast<double>(tracked.y) + 0.5) * scale - 0.5};
}

void VisualOdometry::collectTracks() {
  tracks_.clear();
  for (std::size_t i = 0; i < toPx_.size(); ++i) {
    if (!status_[i]) continue;
    const cv::Point2f& at = toPx_[i];
    const Eigen::Vector2d pixel = fullSizePixel(at);
    if (!camera_.contains(pixel, 1.0)) continue;
    const std::optional<Eigen::Vector2d> ray = camera_.unproject(pixel);
    if (!ray) continue;
    tracks_.push_back(Track{fromRig_[i], *ray});
  }
}

double VisualOdometry::squaredResidualPx(const Track& track, const Eigen::Matrix3d& rotation,
                                         const Eigen::Vector3d& translation) const {
  // X_from = rotation X_to + translation, so the point in the rig frame now, then the camera.
  const Eigen::Vector3d inRigTo = rotation.transpose() * (track.pointInRigMm - translation);
  const Eigen::Vector3d inCamera = rgbFromLeft_ * inRigTo;
  if (inCamera.z() <= 1e-6) return 1e12;
  const double ex = camera_.fx * (inCamera.x() / inCamera.z() - track.rayTo.x());
  const double ey = camera_.fy * (inCamera.y() / inCamera.z() - track.rayTo.y());
  return ex * ex + ey * ey;
}

void VisualOdometry::solveMotion() {
  // Parameters: rotation vector (applied on the right of the estimate) and translation.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  const auto residualsOf = [&](const Track& track, const Eigen::Matrix3d& r,
                               const Eigen::Vector3d& t, Eigen::Vector2d& out) {
    const Eigen::Vector3d inCamera = rgbFromLeft_ * (r.transpose() * (track.pointInRigMm - t));
    const double z = std::max(inCamera.z(), 1e-6);
    out = {camera_.fx * (inCamera.x() / z - track.rayTo.x()),
           camera_.fy * (inCamera.y() / z - track.rayTo.y())};
  };
  double gatePx = 1e9;
  double huberPx = options_.inlierPx;
  Eigen::Matrix<double, 6, 6> normal;
  Eigen::Matrix<double, 6, 1> gradient;
  for (int iteration = 0; iteration < kHuberIterations + kGatedIterations; ++iteration) {
    normal.setZero();
    gradient.setZero();
    for (const Track& track : tracks_) {
      Eigen::Vector2d residual;
      residualsOf(track, rotation, translation, residual);
      const double norm = residual.norm();
      if (norm > gatePx) continue;
      const double weight = norm <= huberPx ? 1.0 : huberPx / norm;
      Eigen::Matrix<double, 2, 6> jacobian;
      for (int k = 0; k < 6; ++k) {
        Eigen::Vector3d step = Eigen::Vector3d::Zero();
        step[k % 3] = kJacobianStep;
        Eigen::Vector2d moved;
        if (k < 3) {
          residualsOf(track, rotation * rotationFromVector(step), translation, moved);
        } else {
          residualsOf(track, rotation, translation + step, moved);
        }
        jacobian.col(k) = (moved - residual) / kJacobianStep;
      }
      normal += weight * jacobian.transpose() * jacobian;
      gradient += weight * jacobian.transpose() * residual;
    }
    const Eigen::Matrix<double, 6, 1> delta = -normal.ldlt().solve(gradient);
    if (!delta.allFinite()) return;
    rotation = rotation * rotationFromVector(delta.head<3>());
    translation += delta.tail<3>();
    if (iteration + 1 == kHuberIterations || iteration + 1 > kHuberIterations) {
      // From here on a hard gate from the residuals' robust spread: the wrong tracks go.
      residuals_.clear();
      for (const Track& track : tracks_) {
        residuals_.push_back(std::sqrt(squaredResidualPx(track, rotation, translation)));
      }
      auto middle = residuals_.begin() + static_cast<std::ptrdiff_t>(residuals_.size() / 2);
      std::nth_element(residuals_.begin(), middle, residuals_.end());
      gatePx = std::max(options_.inlierPx, 3.0 * kMadToSigma * *middle);
      huberPx = 1e9;
    }
  }
  int inliers = 0;
  double sumSquares = 0.0;
  for (const Track& track : tracks_) {
    const double squared = squaredResidualPx(track, rotation, translation);
    if (squared > gatePx * gatePx) continue;
    ++inliers;
    sumSquares += squared;
  }
  motion_.inlierPoints = inliers;
  if (inliers < options_.minInliers) return;
  const double rmsPx = std::sqrt(sumSquares / inliers);
  const Eigen::AngleAxisd angleAxis(rotation);
  motion_.rotationRad = angleAxis.angle() * angleAxis.axis();
  motion_.translationMm = translation;
  motion_.rmsResidualPx = rmsPx;
  const Eigen::Vector3d& axis = previousWall_.axis;
  motion_.alongAxisMm = translation.dot(axis);
  // Covariance of the parameters: rms^2 (J^T J)^-1 (from the last, gated iteration).
  const Eigen::Matrix<double, 6, 6> covariance =
      rmsPx * rmsPx * normal.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  const double variance = axis.transpose() * covariance.bottomRightCorner<3, 3>() * axis;
  motion_.alongAxisSigmaMm = std::sqrt(std::max(variance, 0.0));
  motion_.valid = translation.allFinite() && translation.norm() <= options_.maxTranslationMm;
}

const VisualMotion& VisualOdometry::addImage(const cv::Mat& bgr, std::int64_t timestampNs,
                                             const WallCylinder& wall) {
  const bool usable = !bgr.empty() && bgr.type() == CV_8UC3 && bgr.cols == camera_.widthPx &&
                      bgr.rows == camera_.heightPx;
  if (!usable || (havePrevious_ && timestampNs <= previousNs_)) reset();
  motion_ = VisualMotion{};
  if (!usable) return motion_;
  const int previous = current_;
  const int now = 1 - current_;
  toGray(bgr, grayScratch_);
  flattenLighting(grayScratch_, gray_[now]);
  const cv::Size winSize(options_.lkWindowPx, options_.lkWindowPx);
  cv::buildOpticalFlowPyramid(gray_[now], pyramid_[now], winSize, options_.pyramidLevels, false);
  const bool wallKnown = previousWall_.radiusMm > 0.0 && wall.radiusMm > 0.0;
  if (havePrevious_ && wallKnown) {
    motion_.fromTimestampNs = previousNs_;
    motion_.toTimestampNs = timestampNs;
    detectCandidates(gray_[previous]);
    if (static_cast<int>(fromPx_.size()) >= options_.minInliers) {
      toPx_.assign(fromPx_.begin(), fromPx_.end());
      cv::calcOpticalFlowPyrLK(
          pyramid_[previous], pyramid_[now], fromPx_, toPx_, status_, error_, winSize,
          options_.pyramidLevels,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03),
          cv::OPTFLOW_USE_INITIAL_FLOW, 1e-4);
      collectTracks();
      motion_.trackedPoints = static_cast<int>(tracks_.size());
      if (motion_.trackedPoints >= options_.minInliers) solveMotion();
    }
  }
  current_ = now;
  havePrevious_ = true;
  previousNs_ = timestampNs;
  previousWall_ = wall;
  return motion_;
}

}  // namespace pipescan::profile
