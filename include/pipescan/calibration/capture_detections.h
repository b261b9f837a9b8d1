#pragma once

#include <optional>
#include <string>

#include "pipescan/calibration/board_detector.h"

namespace pipescan::calibration {

/// The rig's cameras, as calibration names them.
enum class CameraRole { Left, Right, Rgb };

/// "left IR", "right IR", "colour".
const char* cameraName(CameraRole role);

/// The board detections of one synchronised capture (one press of the shutter: the same board
/// pose seen by every camera that took an image). Plain value type.
struct CaptureDetections {
  std::string name;                    ///< For the report, e.g. the image file's stem.
  std::optional<BoardDetection> left;  ///< nullopt: the capture has no image from this camera.
  std::optional<BoardDetection> right;
  std::optional<BoardDetection> rgb;

  /// The detection of `role`'s camera.
  const std::optional<BoardDetection>& of(CameraRole role) const {
    return role == CameraRole::Left ? left : role == CameraRole::Right ? right : rgb;
  }
  std::optional<BoardDetection>& of(CameraRole role) {
    return role == CameraRole::Left ? left : role == CameraRole::Right ? right : rgb;
  }
};

}  // namespace pipescan::calibration
