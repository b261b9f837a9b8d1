#pragma once

// The crawler's drive programme in time: forward at its speed, standing still at the stops,
// backing up at the reversals. Gives the true path length at any instant.

#include <vector>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// A stop or a reversal as it happened (for the ground truth). Plain value type.
struct DriveEvent {
  enum class Kind { Stop, Reversal };
  Kind kind = Kind::Stop;
  double fromS = 0.0;  ///< When it starts, s after frame 0.
  double toS = 0.0;    ///< When the crawler is back to driving forward from atPathMm.
  double atPathMm = 0.0;
  double backMm = 0.0;  ///< Reversals: how far it backed up.
};

/// Path length s(t) along the body axis: piecewise linear in time, speed +v, 0 or -v. Events
/// trigger in order of their path position, each once, when the crawler first reaches it (a
/// stop and a reversal at the same place: the stop first). Immutable after construction;
/// thread-safe.
class MotionTimeline {
 public:
  /// `motion` must be valid (validateScenario): speed > 0, stops' durations >= 0, reversals'
  /// back_mm <= at_mm.
  explicit MotionTimeline(const MotionParams& motion);

  /// True without stops and reversals: s = speed x t.
  bool uniform() const { return segments_.size() == 1; }
  /// Path length at `timeS` (>= 0), mm.
  double pathMm(double timeS) const;
  /// Signed speed along the path at `timeS`, mm/s (the segment's, right-continuous).
  double speedMmPerS(double timeS) const;
  /// The longest path reached at or before `timeS`, mm.
  double maxPathMm(double timeS) const;
  /// The stops and reversals, in time order.
  const std::vector<DriveEvent>& events() const { return events_; }

 private:
  struct Segment {
    double startS;
    double startMm;
    double speedMmPerS;
  };
  const Segment& segmentAt(double timeS) const;

  std::vector<Segment> segments_;
  std::vector<DriveEvent> events_;
};

}  // namespace pipescan::sim::detail
