#include "pipescan/hardware/gpio_chip.h"

namespace pipescan::hardware {

void sortByTimestamp(GpioEdgeEvent* events, int count) {
  for (int i = 1; i < count; ++i) {
    const GpioEdgeEvent key = events[i];
    int j = i - 1;
    while (j >= 0 && events[j].timestampNs > key.timestampNs) {
      events[j + 1] = events[j];
      --j;
    }
    events[j + 1] = key;
  }
}

}  // namespace pipescan::hardware
