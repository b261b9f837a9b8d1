#include "pipescan/calibration/view_report.h"

namespace pipescan::calibration {

const char* toString(ViewStatus status) {
  switch (status) {
    case ViewStatus::Used:
      return "used";
    case ViewStatus::NoImage:
      return "no image";
    case ViewStatus::BoardNotFound:
      return "board not found";
    case ViewStatus::Blurred:
      return "blurred";
    case ViewStatus::TooSimilar:
      return "too similar";
    case ViewStatus::Outlier:
      return "outlier";
  }
  return "?";
}

}  // namespace pipescan::calibration
