#include "motion_timeline.h"

#include <algorithm>

namespace pipescan::sim::detail {

MotionTimeline::MotionTimeline(const MotionParams& motion) {
  struct Pending {
    double atMm;
    int order;  // stops before reversals at the same place, then in the scenario's order
    bool stop;
    double value;  // duration (stop) or back distance (reversal)
  };
  std::vector<Pending> pending;
  int order = 0;
  for (const MotionStop& stop : motion.stops) {
    pending.push_back({stop.atMm, order++, true, stop.durationS});
  }
  for (const MotionReversal& reversal : motion.reversals) {
    pending.push_back({reversal.atMm, 1000000 + order++, false, reversal.backMm});
  }
  std::sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) {
    return a.atMm != b.atMm ? a.atMm < b.atMm : a.order < b.order;
  });
  const double v = motion.speedMmPerS;
  double t = 0.0;
  double s = 0.0;
  segments_.push_back({0.0, 0.0, v});
  for (const Pending& event : pending) {
    // Drive forward to the event (already there when two events share a place).
    t += std::max(0.0, event.atMm - s) / v;
    s = std::max(s, event.atMm);
    DriveEvent happened;
    happened.fromS = t;
    happened.atPathMm = s;
    if (event.stop) {
      if (!(event.value > 0.0)) continue;
      happened.kind = DriveEvent::Kind::Stop;
      segments_.push_back({t, s, 0.0});
      t += event.value;
    } else {
      if (!(event.value > 0.0)) continue;
      happened.kind = DriveEvent::Kind::Reversal;
      happened.backMm = event.value;
      segments_.push_back({t, s, -v});
      t += event.value / v;
      segments_.push_back({t, s - event.value, v});
      t += event.value / v;
    }
    happened.toS = t;
    segments_.push_back({t, s, v});
    events_.push_back(happened);
  }
}

const MotionTimeline::Segment& MotionTimeline::segmentAt(double timeS) const {
  // The last segment starting at or before timeS.
  const auto after =
      std::upper_bound(segments_.begin(), segments_.end(), timeS,
                       [](double time, const Segment& segment) { return time < segment.startS; });
  return after == segments_.begin() ? segments_.front() : *(after - 1);
}

double MotionTimeline::pathMm(double timeS) const {
  const Segment& segment = segmentAt(timeS);
  return segment.startMm + segment.speedMmPerS * (timeS - segment.startS);
}

double MotionTimeline::maxPathMm(double timeS) const {
  double longest = pathMm(timeS);
  for (const Segment& segment : segments_) {
    if (segment.startS <= timeS) longest = std::max(longest, segment.startMm);
  }
  return longest;
}

double MotionTimeline::speedMmPerS(double timeS) const {
  return segmentAt(timeS).speedMmPerS;
}

}  // namespace pipescan::sim::detail
