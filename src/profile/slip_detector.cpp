#include "pipescan/profile/slip_detector.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::profile {

namespace {

void requireRange(const std::string& key, double value, double min, double max) {
  if (!(value >= min && value <= max)) {
    throw InputError("slip option '" + key + "' must be in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got " + std::to_string(value));
  }
}

const SlipDetectorOptions& validated(const SlipDetectorOptions& options) {
  requireRange("min_slip_pct", options.minSlipPct, 0.5, 100.0);
  requireRange("decision_mm", options.decisionMm, 0.5, 1000.0);
  requireRange("min_stretch_mm", options.minStretchMm, 0.0, 100000.0);
  requireRange("max_stretches", options.maxStretches, 1, 100000);
  return options;
}

// Below this visual travel a stretch's own over-read is too noisy to use for its end test.
constexpr double kMinRateTravelMm = 20.0;

}  // namespace

SlipDetector::SlipDetector(const SlipDetectorOptions& options) : options_(validated(options)) {
  stretches_.reserve(static_cast<std::size_t>(options_.maxStretches));
}

void SlipDetector::reset() {
  started_ = false;
  slipping_ = false;
  now_ = candidate_ = stretchStart_ = State{};
  cusum_ = 0.0;
  stretches_.clear();
  droppedStretches_ = 0;
}

double SlipDetector::overRead() const {
  const double minimum = options_.minSlipPct / 100.0;
  const double visual = candidate_.visualPathMm - stretchStart_.visualPathMm;
  if (visual < kMinRateTravelMm) return minimum;
  const double encoder = candidate_.encoderPathMm - stretchStart_.encoderPathMm;
  return std::max(minimum, encoder / visual - 1.0);
}

double SlipDetector::currentSlipPct() const {
  return slipping_ ? 100.0 * overRead() : 0.0;
}

double SlipDetector::distanceAt(double encoderMm) const {
  if (!started_) return encoderMm;
  const double encoderStep = encoderMm - now_.encoderMm;
  return now_.distanceMm + (slipping_ ? encoderStep / (1.0 + overRead()) : encoderStep);
}

void SlipDetector::addSample(std::int64_t timestampNs, double encoderMm, double visualStepMm,
                             bool visualValid) {
  if (!started_) {
    started_ = true;
    now_ = State{};
    now_.timestampNs = timestampNs;
    now_.encoderMm = encoderMm;
    now_.distanceMm = encoderMm;
    candidate_ = now_;
    return;
  }
  const double encoderStep = encoderMm - now_.encoderMm;
  const double visualStep =
      visualValid ? visualStepMm : (slipping_ ? encoderStep / (1.0 + overRead()) : encoderStep);
  now_.timestampNs = timestampNs;
  now_.encoderMm = encoderMm;
  now_.visualMm += visualStep;
  now_.encoderPathMm += std::abs(encoderStep);
  now_.visualPathMm += std::abs(visualStep);
  now_.distanceMm += slipping_ ? visualStep : encoderStep;
  if (!visualValid) return;  // no evidence either way

  // Path lengths, not signed steps: a reversal is travel too, and slip over-reads either way.
  if (!slipping_) {
    const double allowance = 0.5 * options_.minSlipPct / 100.0;
    cusum_ += std::abs(encoderStep) - (1.0 + allowance) * std::abs(visualStep);
    if (cusum_ <= 0.0) {
      cusum_ = 0.0;
      candidate_ = now_;
      return;
    }
    if (cusum_ < options_.decisionMm) return;
    // Slipping since the candidate: from there the distance follows the wall.
    slipping_ = true;
    stretchStart_ = candidate_;
    now_.distanceMm = stretchStart_.distanceMm + (now_.visualMm - stretchStart_.visualMm);
    candidate_ = now_;
    cusum_ = 0.0;
    return;
  }
  // Slipping: the end is where the over-read fell below half the stretch's own.
  const double halfRate = 0.5 * overRead();
  cusum_ += (1.0 + halfRate) * std::abs(visualStep) - std::abs(encoderStep);
  if (cusum_ <= 0.0) {
    cusum_ = 0.0;
    candidate_ = now_;
    return;
  }
  if (cusum_ < options_.decisionMm) return;
  report(stretchStart_, candidate_, false);
  slipping_ = false;
  candidate_ = now_;
  cusum_ = 0.0;
}

void SlipDetector::finish() {
  if (!slipping_) return;
  report(stretchStart_, candidate_, true);
  slipping_ = false;
  candidate_ = now_;
  cusum_ = 0.0;
}

void SlipDetector::report(const State& from, const State& to, bool open) {
  WheelSlip stretch;
  stretch.fromDistanceMm = from.distanceMm;
  stretch.toDistanceMm = to.distanceMm;
  stretch.fromTimestampNs = from.timestampNs;
  stretch.toTimestampNs = to.timestampNs;
  stretch.encoderTravelMm = to.encoderPathMm - from.encoderPathMm;
  stretch.visualTravelMm = to.visualPathMm - from.visualPathMm;
  stretch.open = open;
  if (stretch.visualTravelMm < options_.minStretchMm) return;
  if (static_cast<int>(stretches_.size()) >= options_.maxStretches) {
    ++droppedStretches_;
    return;
  }
  stretches_.push_back(stretch);
}

}  // namespace pipescan::profile
