#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace pipescan::bench {

/// Median, minimum and maximum of a set of samples.
struct Spread {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};

/// Median and range of `samples` (which it sorts). Empty input gives zeros.
Spread spreadOf(std::vector<double>& samples);

/// Pins the calling thread to `core` (as benches must, STYLE.md); returns false with a warning
/// on stderr when the kernel refuses.
bool pinCurrentThread(int core);

/// Seconds on the steady clock since an arbitrary epoch.
inline double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Prints a rule of `width` dashes.
void printRule(int width);

}  // namespace pipescan::bench
