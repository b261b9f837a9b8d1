#include "pipescan/profile/distance_fusion.h"

#include <algorithm>

namespace pipescan::profile {

namespace {

constexpr double kWaterDepthDecay = 0.99;

}  // namespace

DistanceFusion::DistanceFusion(const geometry::Rig& rig, const DistanceFusionOptions& options)
    : options_(options),
      encoder_(rig.mmPerCount()),
      visual_(rig, options.visual),
      slip_(options.slip) {}

void DistanceFusion::update(const FrameSet& frame, RingScan& ring) {
  const double encoderMm = encoder_.distanceMm(frame.encoderCounts);
  ring.encoderDistanceMm = encoderMm;
  if (!options_.enabled) {
    ring.distanceMm = encoderMm;
    ring.slipping = false;
    return;
  }
  if (ring.valid && ring.diameterMm > 0.0) {
    wall_.pointMm = ring.centerMm;
    wall_.axis = ring.axis.z() < 0.0 ? Eigen::Vector3d(-ring.axis) : ring.axis;
    wall_.radiusMm = 0.5 * ring.diameterMm;
    // A ring that misses the water line now and then does not drain the pipe: the depth
    // decays over ~100 rings unless measured again.
    wall_.waterDepthMm = std::max(ring.waterDepthMm, kWaterDepthDecay * wall_.waterDepthMm);
  }
  // A colour camera slower than the IR pair ([cameras] colour_sync = "latest") hands the same
  // image to several sets: only a newer exposure is a step of the odometry.
  const bool freshColour =
      !frame.rgb.empty() && (!haveColour_ || frame.rgbTimestampNs > lastColourNs_);
  if (freshColour) {
    haveColour_ = true;
    lastColourNs_ = frame.rgbTimestampNs;
    // The encoder at the colour exposure, between this frame set's time and the previous one's
    // (a colour camera on its own clock exposes between the IR pair's frames).
    double encoderAtColourMm = encoderMm;
    if (havePreviousFrame_ && frame.timestampNs > previousNs_) {
      const double share = std::clamp(static_cast<double>(frame.rgbTimestampNs - previousNs_) /
                                          static_cast<double>(frame.timestampNs - previousNs_),
                                      0.0, 1.0);
      encoderAtColourMm = previousEncoderMm_ + share * (encoderMm - previousEncoderMm_);
    }
    const VisualMotion& motion = visual_.addImage(frame.rgb, frame.rgbTimestampNs, wall_);
    if (motion.valid) {
      ++visualSteps_;
    } else if (motion.toTimestampNs != 0) {
      ++invalidSteps_;
    }
    slip_.addSample(frame.rgbTimestampNs, encoderAtColourMm, motion.alongAxisMm, motion.valid);
  }
  ring.distanceMm = slip_.distanceAt(encoderMm);
  ring.slipping = slip_.slipping();
  havePreviousFrame_ = true;
  previousNs_ = frame.timestampNs;
  previousEncoderMm_ = encoderMm;
}

}  // namespace pipescan::profile
