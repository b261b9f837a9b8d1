#pragma once

#include <cstdint>
#include <vector>

#include "pipescan/calibration/board_view_renderer.h"
#include "pipescan/calibration/chessboard.h"
#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::calibration {

/// A camera and where it sits in the rig (rig frame = left IR camera frame). Plain value type.
struct PosedCamera {
  geometry::CameraModel camera;
  geometry::RigidTransform cameraFromRig;  ///< X_camera = R X_rig + T, mm.
};

/// The rig's three cameras as PosedCameras: {left, right, rgb}. Thread-safe.
std::vector<PosedCamera> rigCameras(const geometry::Rig& rig);

/// How a person moves the board during a workshop calibration. Plain value type.
struct BoardPoseOptions {
  int count = 12;                ///< Poses to generate.
  std::size_t targetCamera = 0;  ///< Index into the cameras whose image the poses sweep.
  double minDistanceMm = 280.0;  ///< Board centre distance from the target camera.
  double maxDistanceMm = 650.0;
  /// Board tilt about its x and y axes, relative to facing the target camera: magnitude uniform
  /// in [max / 3, max], either sign.
  double maxTiltDeg = 40.0;
  double maxRollDeg = 20.0;  ///< In-plane rotation, uniform in [-max, max].
  double borderPx = 6.0;     ///< The whole board stays this far inside every image.
  std::uint32_t seed = 1;
};

/// Board poses (rigFromBoard: board frame -> rig frame, mm) such as a person holding a printed
/// board would use: at several distances, tilted, and moved so that the board reaches the
/// centre, the edges and the corners of the target camera's image in turn (the first nine
/// poses aim at the centre, the four corners and the four edge midpoints; further poses at
/// random places; away from the centre the board is held in the farther half of the distance
/// range). Each pose is pulled towards the image centre (and, failing that, moved back) until
/// every camera in `cameras` sees the whole board (seesWholeBoard). Deterministic for a seed.
/// Throws std::invalid_argument when the target index is out of range or no pose can be made
/// visible in all cameras. Pure function; thread-safe.
std::vector<geometry::RigidTransform> generateBoardPoses(const std::vector<PosedCamera>& cameras,
                                                         const Chessboard& board,
                                                         const BoardAppearance& appearance,
                                                         const BoardPoseOptions& options);

}  // namespace pipescan::calibration
