#include "pipescan/hardware/quadrature_decoder.h"

namespace pipescan::hardware {

namespace {

// Position of each (A << 1 | B) state in the forward cycle 00 -> 10 -> 11 -> 01.
constexpr int kPhase[4] = {0, 3, 1, 2};

}  // namespace

void QuadratureDecoder::reset(bool a, bool b) {
  state_ = (a ? 2 : 0) | (b ? 1 : 0);
}

void QuadratureDecoder::step(int next) {
  ++edges_;
  const int delta = (kPhase[next] - kPhase[state_] + 4) % 4;  // 1 forward, 3 back, 2 skipped
  if (delta == 0) {
    ++illegal_;  // an edge to the level the line already had: one edge went missing
    return;
  }
  if (delta == 2) {
    ++illegal_;  // both lines changed: direction unknown, count unchanged; resynchronise
    state_ = next;
    return;
  }
  int sign = delta == 1 ? 1 : -1;
  if (reverse_) sign = -sign;
  counts_ += sign;
  direction_ = sign;
  state_ = next;
}

void QuadratureDecoder::edge(bool lineB, bool level) {
  const int bit = lineB ? 1 : 2;
  step(level ? (state_ | bit) : (state_ & ~bit));
}

void QuadratureDecoder::levels(bool a, bool b) {
  const int next = (a ? 2 : 0) | (b ? 1 : 0);
  if (next == state_) return;  // a sample without change is no edge
  step(next);
}

}  // namespace pipescan::hardware
