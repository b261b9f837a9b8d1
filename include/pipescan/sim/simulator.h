#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/sim/frame_truth.h"
#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/robot_trajectory.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim {

/// Renders what the rig's IR pair, colour camera and encoder record in the simulated pipe: the
/// stand-in for the real robot in tests, benches and the demo, and a frame source in memory.
/// Built once from ScenarioParams (validates them, precomputes the per-pixel rays of every
/// camera, the wall textures and the noise tables). Frame k is a pure function of the
/// parameters, the seed and k: frames may be rendered in any order. Bound to one thread
/// (render() uses internal scratch buffers); the const methods are thread-safe.
class Simulator {
 public:
  /// Throws InputError naming the parameter when `params` are unusable.
  explicit Simulator(const ScenarioParams& params);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const ScenarioParams& params() const;
  /// The rig as rig.yaml holds it (laserPlane set only when params.laser.writePlaneToRig).
  const geometry::Rig& rig() const;
  /// The actual laser sheet centre plane in the rig frame, whether or not rig.yaml has it.
  const geometry::Plane& truePlaneInRig() const;
  const PipeModel& pipe() const;
  const RobotTrajectory& trajectory() const;
  std::int64_t frameCount() const;

  /// Renders frame `frameIndex` (>= 0) into `frame`, reusing its buffers: once they have the
  /// rig's sizes no heap memory is allocated. Writes over the pixels in place, so a consumer
  /// that keeps an earlier frame must clone it. rgb is left empty when imaging.renderRgb is off.
  void render(std::int64_t frameIndex, FrameSet& frame);

  /// Ground truth of frame `frameIndex`.
  FrameTruth truth(std::int64_t frameIndex) const;

  /// `count` true ring points of frame `frameIndex` at clock 360 i / count (pipe frame).
  std::vector<TrueRingPoint> trueRingPoints(std::int64_t frameIndex, int count) const;

  /// The crawler's stops and reversals, in time order.
  std::vector<MotionEventTruth> motionEvents() const;

  /// The mirror ring of frame `frameIndex` (left exposure), its valid samples in steps of the
  /// sheet's clock; empty without a wet wall or a water mirror.
  std::vector<MirrorRingPoint> mirrorRing(std::int64_t frameIndex) const;
  /// The wet patches that glare, drawn from the seed.
  const std::vector<GlarePatch>& glarePatches() const;
  /// The stones on the invert, drawn from the seed.
  const std::vector<DebrisStone>& debris() const;
  /// Where the sheet meets the water surface in frame `frameIndex` (left exposure): a straight
  /// chord between the walls; nullopt in a dry pipe.
  std::optional<WaterLine> waterLine(std::int64_t frameIndex) const;
  /// The ring's dim and bright sectors: ring.sectors and those drawn from the seed.
  const std::vector<RingSector>& ringSectors() const;
  /// The projector's peak radiance profile (smooth harmonics x sectors) at rig clock `clockDeg`
  /// about the emitter, DN (truth.yaml ring_peak_dn samples it every degree).
  double laserProfileDn(double clockDeg) const;
  /// Rig clock about the emitter (degrees, [0, 360)) of a rig-frame point.
  double emitterClockDeg(const Eigen::Vector3d& pointInRigMm) const;
  /// The speckle grain's Airy diameter on the sensor, px.
  double speckleGrainPx() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pipescan::sim
