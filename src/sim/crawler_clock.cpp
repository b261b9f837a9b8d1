#include "crawler_clock.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "frame_schedule.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace

Attitude attitudeOf(const Eigen::Matrix3d& r) {
  // R e_z = (sin yaw cos pitch, -sin pitch, cos yaw cos pitch); the second row of R is that of
  // Rx(pitch) Rz(roll): (cos pitch sin roll, cos pitch cos roll, -sin pitch).
  Attitude a;
  a.pitchDeg = std::asin(std::clamp(-r(1, 2), -1.0, 1.0)) * kDegPerRad;
  a.yawDeg = std::atan2(r(0, 2), r(2, 2)) * kDegPerRad;
  a.rollDeg = std::atan2(r(1, 0), r(1, 1)) * kDegPerRad;
  return a;
}

CrawlerClock::CrawlerClock(const ScenarioParams& params, const RobotTrajectory& trajectory)
    : params_(params),
      trajectory_(trajectory),
      timeline_(params.motion),
      vibration_(params.motion, params.seed) {}

double CrawlerClock::pathMmAtFrame(std::int64_t frame) const {
  if (timeline_.uniform()) return detail::pathMmAtFrame(params_, frame);
  return timeline_.pathMm(static_cast<double>(frame) / params_.fps);
}

Exposure CrawlerClock::finish(Exposure e) const {
  e.pipeFromRig = trajectory_.pipeFromRig(e.pathMm);
  e.attitude = trajectory_.attitude(e.pathMm);
  if (vibration_.active()) {
    const double scale = std::min(1.0, std::abs(e.speedMmPerS) / params_.motion.speedMmPerS);
    e.pipeFromRig = e.pipeFromRig * vibration_.jitter(e.timeS, scale);
    e.attitude = attitudeOf(e.pipeFromRig.rotation);
  }
  return e;
}

Exposure CrawlerClock::at(std::int64_t frame, double offsetS, std::int64_t timestampNs) const {
  Exposure e;
  e.timestampNs = timestampNs;
  e.timeS = static_cast<double>(frame) / params_.fps + offsetS;
  if (timeline_.uniform()) {
    // speed x frame / fps exactly as the frame clock has always computed it.
    e.pathMm = detail::pathMmAtFrame(params_, frame);
    if (offsetS != 0.0) e.pathMm += params_.motion.speedMmPerS * offsetS;
    e.speedMmPerS = params_.motion.speedMmPerS;
  } else {
    e.pathMm = timeline_.pathMm(e.timeS);
    e.speedMmPerS = timeline_.speedMmPerS(e.timeS);
  }
  return finish(e);
}

Exposure CrawlerClock::atTime(double timeS, std::int64_t timestampNs) const {
  Exposure e;
  e.timestampNs = timestampNs;
  e.timeS = timeS;
  e.pathMm = timeline_.pathMm(timeS);
  e.speedMmPerS = timeline_.speedMmPerS(timeS);
  return finish(e);
}

Exposure CrawlerClock::left(std::int64_t frame) const {
  return at(frame, 0.0, timestampNsAtFrame(params_, frame));
}

Exposure CrawlerClock::right(std::int64_t frame) const {
  const double offsetS = 1e-3 * params_.timing.rightOffsetMs;
  if (offsetS == 0.0) return left(frame);
  const std::int64_t timestampNs =
      timestampNsAtFrame(params_, frame) + std::llround(1e6 * params_.timing.rightOffsetMs);
  return at(frame, offsetS, timestampNs);
}

std::int64_t CrawlerClock::colourTimestampNs(std::int64_t colourFrame) const {
  return std::llround(1e6 * params_.timing.rgbOffsetMs +
                      static_cast<double>(colourFrame) * 1e9 / params_.timing.rgbFps);
}

std::int64_t CrawlerClock::newestColourFrame(std::int64_t timestampNs) const {
  const double rate = params_.timing.rgbFps;
  const double sinceOffsetNs = static_cast<double>(timestampNs) - 1e6 * params_.timing.rgbOffsetMs;
  auto j = static_cast<std::int64_t>(std::floor(sinceOffsetNs * rate / 1e9));
  // The floor of a product in double may be one off the integer-ns comparison: settle it.
  while (colourTimestampNs(j + 1) <= timestampNs) ++j;
  while (j >= 0 && colourTimestampNs(j) > timestampNs) --j;
  return j < 0 ? -1 : j;
}

std::optional<std::int64_t> CrawlerClock::colourFrame(std::int64_t frame) const {
  if (!(params_.timing.rgbFps > 0.0)) return frame;
  const std::int64_t newest = newestColourFrame(timestampNsAtFrame(params_, frame));
  if (newest < 0) return std::nullopt;
  if (frame > 0 && newestColourFrame(timestampNsAtFrame(params_, frame - 1)) == newest) {
    return std::nullopt;  // already carried by the previous set
  }
  return newest;
}

Exposure CrawlerClock::colour(std::int64_t colourFrame) const {
  if (!(params_.timing.rgbFps > 0.0)) return left(colourFrame);
  const double timeS =
      1e-3 * params_.timing.rgbOffsetMs + static_cast<double>(colourFrame) / params_.timing.rgbFps;
  return atTime(timeS, colourTimestampNs(colourFrame));
}

}  // namespace pipescan::sim::detail
