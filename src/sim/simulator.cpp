// The Simulator composes the parts, each in its own file: scenario checks
// (scenario_validation), the pipe and its generated pits (corrosion_pits), the motion
// (RobotTrajectory), the frame clock (frame_schedule), the two ray casters (bulk_wall_caster,
// wall_ray_caster) and the sensor models (laser_sheet, ir_camera_renderer,
// colour_camera_renderer, sensor_noise, gaussian_blur) over the per-pixel rays (camera_rays).
#include "pipescan/sim/simulator.h"

#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include "bulk_wall_caster.h"
#include "camera_rays.h"
#include "colour_camera_renderer.h"
#include "corrosion_pits.h"
#include "frame_schedule.h"
#include "ir_camera_renderer.h"
#include "laser_sheet.h"
#include "scenario_validation.h"
#include "sensor_noise.h"
#include "wall_hit.h"
#include "wall_ray_caster.h"
#include "wall_scene.h"
#include "wall_texture.h"

namespace pipescan::sim {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

}  // namespace

struct Simulator::Impl {
  // Declaration order is construction order, and that is the order in which bad parameters are
  // reported: the scenario's own checks, the pipe, the cameras' lens models, the rig's clearance.
  ScenarioParams params;
  geometry::Rig rig;
  geometry::Plane plane;
  PipeModel pipe;
  RobotTrajectory trajectory;
  detail::WallTexture texture;
  std::array<detail::CameraRays, 3> rays;  // left, right, rgb (empty unless imaging.renderRgb)
  detail::WallRayCaster caster;
  detail::BulkWallCaster bulk;
  detail::LaserSheet laser;
  detail::SensorNoise noise;
  std::optional<detail::IrCameraRenderer> irCameras;
  std::optional<detail::ColourCameraRenderer> colourCamera;

  explicit Impl(const ScenarioParams& p);

  double pathMm(std::int64_t frame) const { return detail::pathMmAtFrame(params, frame); }
  // Pipe-frame z where the laser plane meets the axis with the rig at `pose`.
  double ringAxialMm(const geometry::RigidTransform& pose) const {
    const Eigen::Vector3d n = pose.rotation * plane.normal;
    const double d = plane.offset - n.dot(pose.translation);
    return -d / n.z();
  }
  TrueRingPoint trueRingPoint(double clockDeg, const geometry::RigidTransform& pipeFromRig) const;
};

namespace {

std::array<detail::CameraRays, 3> buildRigRays(const geometry::Rig& rig,
                                               const Eigen::Vector3d& laserNormal, bool rgb) {
  std::array<detail::CameraRays, 3> rays;
  rays[0] = detail::buildCameraRays(rig.left, geometry::RigidTransform{}, laserNormal, "left");
  rays[1] = detail::buildCameraRays(rig.right, rig.rightFromLeft, laserNormal, "right");
  if (rgb) rays[2] = detail::buildCameraRays(rig.rgb, rig.rgbFromLeft, laserNormal, "rgb");
  return rays;
}

}  // namespace

Simulator::Impl::Impl(const ScenarioParams& p)
    : params((detail::validateScenario(p), p)),
      rig(p.rig),
      plane(p.laser.planeInRig),
      pipe(detail::makePipeModel(p)),
      trajectory(p.motion, p.rig.mmPerCount(), p.seed,
                 detail::pathMmAtFrame(p, p.frameCount) + 100.0),
      texture(0.5 * p.pipe.nominalDiameterMm, p.imaging, p.pipe.look, p.seed),
      rays(buildRigRays(p.rig, p.laser.planeInRig.normal, p.imaging.renderRgb)),
      caster(pipe),
      bulk(pipe),
      laser(p.laser, p.imaging, p.harsh, p.seed, pipe.nominalRadiusMm(), texture) {
  rig.laserPlane.reset();
  if (params.laser.writePlaneToRig) rig.laserPlane = plane;
  rig.nominalDiameterMm = params.pipe.nominalDiameterMm;
  detail::checkRigClearance(
      params, pipe, trajectory,
      {rays[0].centreInRig, rays[1].centreInRig, params.laser.emitterInRigMm});

  const double shadingScale =
      detail::ringShadingScale(pipe.nominalRadiusMm(), std::abs(params.laser.emitterInRigMm.z()));
  const detail::WallScene scene{caster, bulk, texture};
  irCameras.emplace(scene, laser, noise, params.imaging, shadingScale, params.seed);
  irCameras->reserveFor(rays[0]);
  irCameras->reserveFor(rays[1]);
  if (params.imaging.renderRgb) {
    colourCamera.emplace(rays[2], scene, noise, params.imaging, shadingScale, params.seed);
  }
}

Simulator::Simulator(const ScenarioParams& params) : impl_(std::make_unique<Impl>(params)) {}
Simulator::~Simulator() = default;

const ScenarioParams& Simulator::params() const {
  return impl_->params;
}
const geometry::Rig& Simulator::rig() const {
  return impl_->rig;
}
const geometry::Plane& Simulator::truePlaneInRig() const {
  return impl_->plane;
}
const PipeModel& Simulator::pipe() const {
  return impl_->pipe;
}
const RobotTrajectory& Simulator::trajectory() const {
  return impl_->trajectory;
}
std::int64_t Simulator::frameCount() const {
  return impl_->params.frameCount;
}

void Simulator::render(std::int64_t frameIndex, FrameSet& frame) {
  Impl& s = *impl_;
  const FrameTruth t = truth(frameIndex);
  frame.index = frameIndex;
  frame.timestampNs = t.timestampNs;
  frame.encoderCounts = t.encoderCounts;
  frame.left.create(s.rig.left.heightPx, s.rig.left.widthPx, CV_8UC1);
  frame.right.create(s.rig.right.heightPx, s.rig.right.widthPx, CV_8UC1);
  s.irCameras->render(s.rays[0], detail::kLeftNoise, frameIndex, t.pipeFromRig, t.laserOn,
                      frame.left);
  s.irCameras->render(s.rays[1], detail::kRightNoise, frameIndex, t.pipeFromRig, t.laserOn,
                      frame.right);
  if (s.colourCamera) {
    frame.rgb.create(s.rig.rgb.heightPx, s.rig.rgb.widthPx, CV_8UC3);
    s.colourCamera->render(frameIndex, t.pipeFromRig, frame.rgb);
  } else {
    frame.rgb.release();
  }
}

FrameTruth Simulator::truth(std::int64_t frameIndex) const {
  const Impl& s = *impl_;
  FrameTruth t;
  t.index = frameIndex;
  t.timestampNs = detail::timestampNsAtFrame(s.params, frameIndex);
  t.pathMm = s.pathMm(frameIndex);
  t.encoderCounts = s.trajectory.encoderCounts(t.pathMm);
  t.pipeFromRig = s.trajectory.pipeFromRig(t.pathMm);
  const Attitude a = s.trajectory.attitude(t.pathMm);
  t.yawDeg = a.yawDeg;
  t.pitchDeg = a.pitchDeg;
  t.rollDeg = a.rollDeg;
  t.laserOn = detail::laserOnAtFrame(s.params, frameIndex);
  t.ringAxialMm = s.ringAxialMm(t.pipeFromRig);
  t.distanceMm = t.ringAxialMm - s.ringAxialMm(s.trajectory.pipeFromRig(0.0));
  t.meanDiameterMm = s.pipe.meanDiameterMm(t.ringAxialMm, false);
  t.meanDiameterWithDefectsMm = s.pipe.meanDiameterMm(t.ringAxialMm, true);
  return t;
}

TrueRingPoint Simulator::Impl::trueRingPoint(double clockDeg,
                                             const geometry::RigidTransform& pipeFromRig) const {
  const geometry::RigidTransform rigFromPipe = pipeFromRig.inverse();
  const Eigen::Vector3d n = pipeFromRig.rotation * plane.normal;
  const double d = plane.offset - n.dot(pipeFromRig.translation);
  TrueRingPoint point;
  point.clockDeg = clockDeg;
  const double clock = point.clockDeg * kRadPerDeg;
  const double sx = std::sin(clock);
  const double sy = -std::cos(clock);
  // z on the plane for wall radius r: n.(r sx, r sy, z) + d = 0; r depends on z through the
  // height field. Fixed-point iteration contracts by (plane tilt x wall slope) << 1.
  double z = -d / n.z();
  double radius = 0.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    radius = pipe.wallRadiusMm(point.clockDeg, z);
    const double next = -(d + n.x() * radius * sx + n.y() * radius * sy) / n.z();
    const bool done = std::abs(next - z) < 1e-10;
    z = next;
    if (done) break;
  }
  radius = pipe.wallRadiusMm(point.clockDeg, z);
  point.inPipeMm = Eigen::Vector3d(radius * sx, radius * sy, z);
  point.inRigMm = rigFromPipe * point.inPipeMm;
  point.deviationMm = pipe.deviationMm(point.clockDeg, z);
  const std::optional<double> waterY = pipe.waterSurfaceYMm();
  point.underWater = waterY && point.inPipeMm.y() > *waterY;
  const geometry::RigidTransform* poses[2] = {nullptr, &rig.rightFromLeft};
  const geometry::CameraModel* cameras[2] = {&rig.left, &rig.right};
  for (int c = 0; c < 2; ++c) {
    const Eigen::Vector3d inCamera = poses[c] ? *poses[c] * point.inRigMm : point.inRigMm;
    bool visible = inCamera.z() > 1.0 && !point.underWater;
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    if (visible) {
      pixel = cameras[c]->project(inCamera);
      visible = cameras[c]->contains(pixel);
    }
    if (visible) {
      // Not hidden behind the wall (a protrusion) on the way from the camera.
      const Eigen::Vector3d centre = pipeFromRig * rays[static_cast<std::size_t>(c)].centreInRig;
      const Eigen::Vector3d toPoint = point.inPipeMm - centre;
      const double length = toPoint.norm();
      const detail::Hit hit = caster.cast(centre, toPoint / length);
      visible = hit.surface == detail::Surface::Wall && std::abs(hit.t - length) < 1e-3;
    }
    if (c == 0) {
      point.visibleLeft = visible;
      point.leftPixel = pixel;
    } else {
      point.visibleRight = visible;
      point.rightPixel = pixel;
    }
  }
  return point;
}

std::vector<TrueRingPoint> Simulator::trueRingPoints(std::int64_t frameIndex, int count) const {
  const Impl& s = *impl_;
  std::vector<TrueRingPoint> points;
  if (count <= 0) return points;
  points.reserve(static_cast<std::size_t>(count));
  const geometry::RigidTransform pipeFromRig = s.trajectory.pipeFromRig(s.pathMm(frameIndex));
  for (int k = 0; k < count; ++k) points.push_back(s.trueRingPoint(360.0 * k / count, pipeFromRig));
  return points;
}

}  // namespace pipescan::sim
