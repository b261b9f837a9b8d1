#pragma once

// Test helper: drives an emulated encoder's A/B lines through the quadrature sequence that a
// given count change produces, with edges spread evenly over a time span.

#include <cstdint>

#include "emulated_gpio.h"

namespace pipescan::hardware::testing {

/// Levels (A, B) of quadrature phase `counts` mod 4 (forward = A leads: 00, 10, 11, 01).
inline void quadratureLevels(std::int64_t counts, bool& a, bool& b) {
  const int phase = static_cast<int>(((counts % 4) + 4) % 4);
  a = phase == 1 || phase == 2;
  b = phase == 2 || phase == 3;
}

/// Moves lines `lineA`/`lineB` of `gpio` from count `from` to `to`, one edge per count, the
/// edges evenly spaced in (fromNs, toNs] (the last exactly at toNs).
inline void driveQuadrature(EmulatedGpio& gpio, unsigned lineA, unsigned lineB, std::int64_t from,
                            std::int64_t to, std::int64_t fromNs, std::int64_t toNs) {
  const std::int64_t steps = to > from ? to - from : from - to;
  for (std::int64_t i = 1; i <= steps; ++i) {
    const std::int64_t counts = to > from ? from + i : from - i;
    bool a = false, b = false, previousA = false, previousB = false;
    quadratureLevels(counts, a, b);
    quadratureLevels(to > from ? counts - 1 : counts + 1, previousA, previousB);
    const std::int64_t t = fromNs + (toNs - fromNs) * i / steps;
    if (a != previousA) gpio.setLevel(lineA, a, t);
    if (b != previousB) gpio.setLevel(lineB, b, t);
  }
}

}  // namespace pipescan::hardware::testing
