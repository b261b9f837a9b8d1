#include "pipescan/calibration/board_pose_generator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

namespace pipescan::calibration {

std::vector<PosedCamera> rigCameras(const geometry::Rig& rig) {
  return {{rig.left, geometry::RigidTransform{}},
          {rig.right, rig.rightFromLeft},
          {rig.rgb, rig.rgbFromLeft}};
}

std::vector<geometry::RigidTransform> generateBoardPoses(const std::vector<PosedCamera>& cameras,
                                                         const Chessboard& board,
                                                         const BoardAppearance& appearance,
                                                         const BoardPoseOptions& options) {
  if (options.targetCamera >= cameras.size()) {
    throw std::invalid_argument("generateBoardPoses: target camera index out of range");
  }
  const PosedCamera& target = cameras[options.targetCamera];

  // Where the board centre aims in the target image, as fractions of width and height.
  static constexpr double kAims[9][2] = {{0.5, 0.5}, {0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0},
                                         {0.5, 0.0}, {1.0, 0.5}, {0.5, 1.0}, {0.0, 0.5}};
  std::mt19937 random(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto signedBetween = [&](double minimum, double maximum) {
    const double magnitude = minimum + (maximum - minimum) * unit(random);
    return unit(random) < 0.5 ? -magnitude : magnitude;
  };
  const Eigen::Vector3d boardCentreMm((board.columns - 1) * board.squareMm / 2.0,
                                      (board.rows - 1) * board.squareMm / 2.0, 0.0);
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

  std::vector<geometry::RigidTransform> poses;
  poses.reserve(static_cast<std::size_t>(std::max(0, options.count)));
  for (int i = 0; i < options.count; ++i) {
    double aimX = i < 9 ? kAims[i][0] : unit(random);
    double aimY = i < 9 ? kAims[i][1] : unit(random);
    // Towards the image's edges and corners a person steps back so that the whole board fits.
    const bool central = std::abs(aimX - 0.5) < 0.25 && std::abs(aimY - 0.5) < 0.25;
    const double nearMm =
        central ? options.minDistanceMm : 0.5 * (options.minDistanceMm + options.maxDistanceMm);
    double distanceMm = nearMm + (options.maxDistanceMm - nearMm) * unit(random);
    const double tiltXDeg = signedBetween(options.maxTiltDeg / 3.0, options.maxTiltDeg);
    const double tiltYDeg = signedBetween(options.maxTiltDeg / 3.0, options.maxTiltDeg);
    const double rollDeg = signedBetween(0.0, options.maxRollDeg);
    bool placed = false;
    for (int attempt = 0; attempt < 150 && !placed; ++attempt) {
      const Eigen::Vector2d aimPx(aimX * (target.camera.widthPx - 1),
                                  aimY * (target.camera.heightPx - 1));
      const auto aimRay = target.camera.unproject(aimPx);
      if (aimRay) {
        const Eigen::Vector3d direction =
            Eigen::Vector3d(aimRay->x(), aimRay->y(), 1.0).normalized();
        // Face the camera along the aiming ray, then tilt and turn the board as a hand would.
        const Eigen::Matrix3d facing =
            Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction)
                .toRotationMatrix();
        const Eigen::Matrix3d tilt =
            (Eigen::AngleAxisd(tiltYDeg * kRadPerDeg, Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(tiltXDeg * kRadPerDeg, Eigen::Vector3d::UnitX()) *
             Eigen::AngleAxisd(rollDeg * kRadPerDeg, Eigen::Vector3d::UnitZ()))
                .toRotationMatrix();
        geometry::RigidTransform targetFromBoard;
        targetFromBoard.rotation = facing * tilt;
        targetFromBoard.translation =
            direction * distanceMm - targetFromBoard.rotation * boardCentreMm;
        const geometry::RigidTransform rigFromBoard =
            target.cameraFromRig.inverse() * targetFromBoard;
        placed = true;
        for (std::size_t c = 0; c < cameras.size() && placed; ++c) {
          placed = seesWholeBoard(cameras[c].camera, board, cameras[c].cameraFromRig * rigFromBoard,
                                  appearance, options.borderPx);
        }
        if (placed) {
          poses.push_back(rigFromBoard);
          break;
        }
      }
      // Pull the aim towards the centre; after a while also step back, as a person would when
      // the board does not fit.
      aimX = 0.5 + 0.97 * (aimX - 0.5);
      aimY = 0.5 + 0.97 * (aimY - 0.5);
      if (attempt % 10 == 9) distanceMm = std::min(distanceMm * 1.05, options.maxDistanceMm);
      if (attempt > 100) distanceMm *= 1.02;
    }
    if (!placed) {
      throw std::invalid_argument(
          "generateBoardPoses: cannot place the board where every camera sees it whole");
    }
  }
  return poses;
}

}  // namespace pipescan::calibration
