#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/calibration/chessboard.h"
#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::calibration {

/// How a printed board and its surroundings look to a camera. Grey levels are 8-bit digital
/// numbers (DN) of the rendered image before noise. Plain value type.
struct BoardAppearance {
  double darkLevel = 35.0;        ///< Dark squares, DN.
  double lightLevel = 205.0;      ///< Light squares and the white paper margin, DN.
  double backgroundLevel = 95.0;  ///< Everything that is not the board, DN.
  double marginSquares = 1.0;     ///< Width of the white margin around the pattern, in squares.
  double blurSigmaPx = 0.7;       ///< Optical blur: Gaussian point spread, sigma in px (0: none).
  double noiseSigmaDn = 2.0;      ///< Additive Gaussian sensor noise, sigma in DN (0: none).
  int supersamplesPerAxis = 8;    ///< Edge pixels are integrated with n x n samples.
};

/// True raw-pixel positions of the board's inner corners seen by `camera` at `cameraFromBoard`
/// (board frame -> camera frame, mm), in corner index order. Thread-safe.
std::vector<Eigen::Vector2d> projectBoardCorners(const geometry::CameraModel& camera,
                                                 const Chessboard& board,
                                                 const geometry::RigidTransform& cameraFromBoard);

/// True when `camera` sees the whole board, its white margin included: in front of the camera,
/// inside the image at least `borderPx` from its edge, and nowhere seen through the fold of the
/// lens polynomial (where a point outside the field of view would project inside the image).
/// Thread-safe.
bool seesWholeBoard(const geometry::CameraModel& camera, const Chessboard& board,
                    const geometry::RigidTransform& cameraFromBoard,
                    const BoardAppearance& appearance, double borderPx);

/// Renders chessboard views through one camera (geometry::CameraModel, OpenCV's lens model)
/// with known corner truth, for testing calibration without hardware.
///
/// Every pixel is the mean of the scene over its square footprint (a box filter), then the
/// optical blur and the sensor noise are applied and the result is rounded to 8 bits. Pixels
/// whose four corners see the same region of one square are uniform and evaluated once; pixels
/// that an edge crosses are integrated on an n x n grid of samples, so the edges are
/// anti-aliased and the corners' true positions are projectBoardCorners(): with n = 8 the
/// detected corners lie within 0.01 px RMS of those rendered with n = 32, a fraction of the
/// 0.03 px the detector's own noise and bias give. The camera's undistorted ray at every pixel
/// corner is computed once at construction (about 15 MB for 1280 x 720).
///
/// Immutable after construction; render() is const and thread-safe.
class BoardViewRenderer {
 public:
  /// Prepares rendering through `camera` (its size must be positive).
  explicit BoardViewRenderer(const geometry::CameraModel& camera);

  const geometry::CameraModel& camera() const { return camera_; }

  /// The raw (distorted) image of `board` at `cameraFromBoard` (board frame -> this camera's
  /// frame, mm): CV_8UC1, or CV_8UC3 (grey on all channels, BGR) when `colour`. `noiseSeed`
  /// makes the noise reproducible.
  cv::Mat render(const Chessboard& board, const geometry::RigidTransform& cameraFromBoard,
                 const BoardAppearance& appearance, std::uint32_t noiseSeed,
                 bool colour = false) const;

 private:
  geometry::CameraModel camera_;
  int latticeWidth_ = 0;                // widthPx + 1 pixel corners per row
  std::vector<Eigen::Vector2d> rays_;   // undistorted (x, y) of the ray through each pixel corner
  std::vector<std::uint8_t> rayValid_;  // 0 where the lens model is not invertible
};

}  // namespace pipescan::calibration
