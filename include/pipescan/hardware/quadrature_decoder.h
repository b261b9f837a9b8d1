#pragma once

#include <cstdint>

namespace pipescan::hardware {

/// Decodes a quadrature encoder's A/B lines 4x: every edge of either line is one count.
/// Forward is A leading B: (A,B) = 00 -> 10 -> 11 -> 01 -> 00, each step +1 (reversed: -1; or
/// swapped by `reverse`). A bouncing line steps back and forth and so cancels out by itself.
/// Illegal transitions are counted and change no count: an edge to the level the line already
/// had (an edge in between was missed: noise, or the kernel's event queue overflowed), and a
/// sample in which both lines changed at once (levels()). Pure value type; no allocation.
class QuadratureDecoder {
 public:
  explicit QuadratureDecoder(bool reverse = false) : reverse_(reverse) {}

  /// Starts from the levels read when the lines were requested (counts keep their value).
  void reset(bool a, bool b);
  /// Line A (`lineB` false) or B changed to `level`.
  void edge(bool lineB, bool level);
  /// Both levels sampled at once (after a resynchronising read).
  void levels(bool a, bool b);

  std::int64_t counts() const { return counts_; }
  /// Direction of the last legal step: +1, -1, 0 before any.
  int direction() const { return direction_; }
  std::uint64_t illegalTransitions() const { return illegal_; }
  std::uint64_t edges() const { return edges_; }
  bool a() const { return (state_ & 2) != 0; }
  bool b() const { return (state_ & 1) != 0; }

 private:
  void step(int next);
  bool reverse_;
  int state_ = 0;  // (A << 1) | B
  std::int64_t counts_ = 0;
  int direction_ = 0;
  std::uint64_t illegal_ = 0;
  std::uint64_t edges_ = 0;
};

}  // namespace pipescan::hardware
