#include "pipescan/calibration/capture_detections.h"

namespace pipescan::calibration {

const char* cameraName(CameraRole role) {
  switch (role) {
    case CameraRole::Left:
      return "left IR";
    case CameraRole::Right:
      return "right IR";
    case CameraRole::Rgb:
      return "colour";
  }
  return "?";
}

}  // namespace pipescan::calibration
