#include "sensor_noise.h"

namespace pipescan::sim::detail {

SensorNoise::SensorNoise() : normalTable_(std::size_t{1} << kTableBits) {
  for (std::size_t i = 0; i < normalTable_.size(); ++i) {
    normalTable_[i] = static_cast<float>(
        normalQuantile((static_cast<double>(i) + 0.5) / static_cast<double>(normalTable_.size())));
  }
}

}  // namespace pipescan::sim::detail
