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
#include "crawler_clock.h"
#include "debris.h"
#include "frame_schedule.h"
#include "glare_patches.h"
#include "ir_camera_renderer.h"
#include "laser_sheet.h"
#include "laser_speckle.h"
#include "mirror_sheet.h"
#include "ring_sectors.h"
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
  detail::CrawlerClock clock;
  detail::WallTexture texture;
  std::array<detail::CameraRays, 3> rays;  // left, right, rgb (empty unless imaging.renderRgb)
  detail::WallRayCaster caster;
  detail::BulkWallCaster bulk;
  std::vector<RingSector> sectors;  // the scenario's and those drawn from the seed
  detail::LaserSheet laser;
  detail::LaserSpeckle speckle;
  detail::GlarePatches glare;
  detail::Debris debris;
  detail::SensorNoise noise;
  std::optional<detail::IrCameraRenderer> irCameras;
  std::optional<detail::ColourCameraRenderer> colourCamera;

  explicit Impl(const ScenarioParams& p);

  // Pipe-frame z where the laser plane meets the axis with the rig at `pose`.
  double ringAxialMm(const geometry::RigidTransform& pose) const {
    const Eigen::Vector3d n = pose.rotation * plane.normal;
    const double d = plane.offset - n.dot(pose.translation);
    return -d / n.z();
  }
  // The sheet's centre plane meets the wall at pipe clock `clockDeg`, the rig at `pipeFromRig`:
  // the point's positions, deviation and water; not its visibility.
  TrueRingPoint ringPointOnWall(double clockDeg, const geometry::RigidTransform& pipeFromRig) const;
  // Whether camera `camera` (0 left, 1 right), the rig at `pipeFromRig`, images the point at
  // `inRigMm` (pipe frame `inPipeMm`), and where.
  bool imagedBy(int camera, const Eigen::Vector3d& inRigMm, const Eigen::Vector3d& inPipeMm,
                const geometry::RigidTransform& pipeFromRig, Eigen::Vector2d& pixel) const;
  // The point's laser peak and whether the stripe clips there.
  void markLight(TrueRingPoint& point, const geometry::RigidTransform& pipeFromRig) const;
  // Flags the points that a clipped point's blooming reaches in either image.
  void markBloom(std::vector<TrueRingPoint>& points) const;
};

namespace {

// Path length up to which the trajectory is tabulated: the longest reached in the run, with a
// margin for the right camera's and the colour camera's later exposures.
double tabulatedPathMm(const ScenarioParams& p) {
  const detail::MotionTimeline timeline(p.motion);
  if (timeline.uniform()) return detail::pathMmAtFrame(p, p.frameCount) + 100.0;
  return timeline.maxPathMm(static_cast<double>(p.frameCount) / p.fps) + 100.0;
}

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
      trajectory(p.motion, p.rig.mmPerCount(), p.seed, tabulatedPathMm(p)),
      clock(params, trajectory),
      texture(0.5 * p.pipe.nominalDiameterMm, p.imaging, p.pipe.look, p.seed),
      rays(buildRigRays(p.rig, p.laser.planeInRig.normal, p.imaging.renderRgb)),
      caster(pipe),
      bulk(pipe),
      sectors(detail::ringSectors(p.ring, p.seed)),
      laser(p.laser, p.imaging, p.harsh, p.seed, pipe.nominalRadiusMm(), texture, sectors,
            p.ring.sectorEdgeDeg, p.invert.waterLaserAlbedo, p.invert.debrisAlbedo),
      speckle(p.speckle, p.seed),
      glare(p.reflection, pipe.nominalRadiusMm(), p.seed),
      debris(p.invert, pipe, p.seed) {
  rig.laserPlane.reset();
  if (params.laser.writePlaneToRig) rig.laserPlane = plane;
  rig.nominalDiameterMm = params.pipe.nominalDiameterMm;
  detail::checkRigClearance(
      params, pipe, clock, {rays[0].centreInRig, rays[1].centreInRig, params.laser.emitterInRigMm});

  const double shadingScale =
      detail::ringShadingScale(pipe.nominalRadiusMm(), std::abs(params.laser.emitterInRigMm.z()));
  const detail::WallScene scene{caster, bulk, texture};
  detail::IrEffects effects;
  effects.speckle = &speckle;
  effects.glare = &glare;
  effects.debris = &debris;
  effects.bloom = params.bloom;
  effects.reflection = params.reflection;
  irCameras.emplace(scene, laser, noise, params.imaging, shadingScale, params.seed, effects);
  irCameras->reserveFor(rays[0]);
  irCameras->reserveFor(rays[1]);
  if (params.imaging.renderRgb) {
    colourCamera.emplace(rays[2], scene, noise, params.imaging, shadingScale, params.seed, &glare,
                         &debris, params.invert.debrisBgr);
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
  s.irCameras->render(s.rays[0],
                      {detail::kLeftNoise, frameIndex, t.pipeFromRig, t.laserOn, t.ringAxialMm},
                      frame.left);
  s.irCameras->render(s.rays[1],
                      {detail::kRightNoise, frameIndex, t.pipeFromRigAtRight, t.laserOn,
                       s.ringAxialMm(t.pipeFromRigAtRight)},
                      frame.right);
  if (s.colourCamera && t.rgbFresh) {
    frame.rgb.create(s.rig.rgb.heightPx, s.rig.rgb.widthPx, CV_8UC3);
    s.colourCamera->render(t.rgbFrame, t.pipeFromRigAtRgb, frame.rgb);
    frame.rgbTimestampNs = t.rgbTimestampNs;
  } else {
    frame.rgb.release();
    frame.rgbTimestampNs = 0;
  }
}

FrameTruth Simulator::truth(std::int64_t frameIndex) const {
  const Impl& s = *impl_;
  FrameTruth t;
  t.index = frameIndex;
  const detail::Exposure left = s.clock.left(frameIndex);
  t.timestampNs = left.timestampNs;
  t.pathMm = left.pathMm;
  t.encoderCounts = s.trajectory.encoderCounts(t.pathMm);
  t.pipeFromRig = left.pipeFromRig;
  t.yawDeg = left.attitude.yawDeg;
  t.pitchDeg = left.attitude.pitchDeg;
  t.rollDeg = left.attitude.rollDeg;
  t.laserOn = detail::laserOnAtFrame(s.params, frameIndex);
  t.ringAxialMm = s.ringAxialMm(t.pipeFromRig);
  t.distanceMm = t.ringAxialMm - s.ringAxialMm(s.clock.left(0).pipeFromRig);
  t.meanDiameterMm = s.pipe.meanDiameterMm(t.ringAxialMm, false);
  t.meanDiameterWithDefectsMm = s.pipe.meanDiameterMm(t.ringAxialMm, true);
  t.speedMmPerS = left.speedMmPerS;
  t.sideSlipDeg = s.trajectory.sideSlipDeg(t.pathMm);
  t.overRead = s.trajectory.overReadAt(t.pathMm);
  const detail::Exposure right = s.clock.right(frameIndex);
  t.rightTimestampNs = right.timestampNs;
  t.pipeFromRigAtRight = right.pipeFromRig;
  const std::optional<std::int64_t> colourFrame = s.clock.colourFrame(frameIndex);
  t.rgbFresh = s.params.imaging.renderRgb && colourFrame.has_value();
  if (t.rgbFresh) {
    const detail::Exposure colour = s.clock.colour(*colourFrame);
    t.rgbFrame = *colourFrame;
    t.rgbTimestampNs = colour.timestampNs;
    t.pipeFromRigAtRgb = colour.pipeFromRig;
  }
  return t;
}

TrueRingPoint Simulator::Impl::ringPointOnWall(double clockDeg,
                                               const geometry::RigidTransform& pipeFromRig) const {
  const geometry::RigidTransform rigFromPipe = pipeFromRig.inverse();
  const Eigen::Vector3d n = pipeFromRig.rotation * plane.normal;
  const double d = plane.offset - n.dot(pipeFromRig.translation);
  TrueRingPoint point;
  point.clockDeg = clockDeg;
  const double clockRad = point.clockDeg * kRadPerDeg;
  const double sx = std::sin(clockRad);
  const double sy = -std::cos(clockRad);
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
  return point;
}

bool Simulator::Impl::imagedBy(int camera, const Eigen::Vector3d& inRigMm,
                               const Eigen::Vector3d& inPipeMm,
                               const geometry::RigidTransform& pipeFromRig,
                               Eigen::Vector2d& pixel) const {
  const geometry::CameraModel& model = camera == 0 ? rig.left : rig.right;
  const Eigen::Vector3d inCamera = camera == 0 ? inRigMm : rig.rightFromLeft * inRigMm;
  pixel = Eigen::Vector2d::Zero();
  if (!(inCamera.z() > 1.0)) return false;
  pixel = model.project(inCamera);
  if (!model.contains(pixel)) return false;
  // Not hidden behind the wall (a protrusion) on the way from the camera.
  const Eigen::Vector3d centre = pipeFromRig * rays[static_cast<std::size_t>(camera)].centreInRig;
  const Eigen::Vector3d toPoint = inPipeMm - centre;
  const double length = toPoint.norm();
  const detail::Hit hit = caster.cast(centre, toPoint / length);
  if (!(hit.surface == detail::Surface::Wall && std::abs(hit.t - length) < 1e-3)) return false;
  // Nor behind a stone.
  double t = 0.0;
  return debris.intersect(centre, toPoint / length, 0.0, length - 1e-3, t) < 0;
}

void Simulator::Impl::markLight(TrueRingPoint& point,
                                const geometry::RigidTransform& pipeFromRig) const {
  detail::Hit hit;
  hit.surface = detail::Surface::Wall;
  hit.pointPipe = point.inPipeMm;
  caster.finishWallHit(hit);
  point.laserPeakDn = laser.peakRadiance(hit, pipeFromRig.inverse());
  // The wall under the stripe: black plus the ambient at the ring, the texture at its brightest.
  const ImagingParams& im = params.imaging;
  const double wallDn = im.blackLevelDn + im.ambientDn * (1.0 + im.textureContrast);
  const double clipDn = params.bloom.fullWellDn > 0.0
                            ? std::min(255.0, im.blackLevelDn + params.bloom.fullWellDn)
                            : 255.0;
  point.saturated = point.laserPeakDn + wallDn >= clipDn;
  // Other lit surfaces near the point: the water's chord (where the ring meets the surface) and
  // stones, within the sheet's reach plus a margin for the image window (~4 mm at the ring).
  const double nearMm = 4.5 * params.imaging.laserSigmaMm + 4.0;
  if (const std::optional<double> waterY = pipe.waterSurfaceYMm()) {
    point.crowded = point.crowded || std::abs(point.inPipeMm.y() - *waterY) < nearMm;
  }
  for (const DebrisStone& stone : debris.stones()) {
    point.crowded =
        point.crowded || (point.inPipeMm - stone.centreMm).norm() < stone.radiusMm + nearMm;
  }
  if (debris.active()) {
    // A stone between the emitter and the point takes the sheet's light.
    const Eigen::Vector3d emitter = pipeFromRig * params.laser.emitterInRigMm;
    const Eigen::Vector3d toPoint = point.inPipeMm - emitter;
    const double length = toPoint.norm();
    double t = 0.0;
    point.shadowed = debris.intersect(emitter, toPoint / length, 0.0, length - 1e-3, t) >= 0;
    if (point.shadowed) {
      point.visibleLeft = false;
      point.visibleRight = false;
    }
  }
}

void Simulator::Impl::markBloom(std::vector<TrueRingPoint>& points) const {
  if (!(params.bloom.fullWellDn > 0.0)) return;
  // Spilt charge runs up to max_spread_px along a column, the halo 3 sigma around: a point
  // within that of a clipped point's pixel may have received some.
  const double alongPx = params.bloom.maxSpreadPx + 2.0;
  const double acrossPx = std::ceil(3.0 * params.bloom.haloSigmaPx) + 2.0;
  std::vector<std::size_t> clipped;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (points[k].saturated) clipped.push_back(k);
  }
  for (TrueRingPoint& point : points) {
    for (const std::size_t k : clipped) {
      for (const bool left : {true, false}) {
        const Eigen::Vector2d d =
            left ? point.leftPixel - points[k].leftPixel : point.rightPixel - points[k].rightPixel;
        const bool column = std::abs(d.x()) <= acrossPx && std::abs(d.y()) <= alongPx;
        if (column || d.norm() <= acrossPx) point.saturated = true;
      }
    }
  }
}

std::vector<TrueRingPoint> Simulator::trueRingPoints(std::int64_t frameIndex, int count) const {
  const Impl& s = *impl_;
  std::vector<TrueRingPoint> points;
  if (count <= 0) return points;
  points.reserve(static_cast<std::size_t>(count));
  const geometry::RigidTransform leftPose = s.clock.left(frameIndex).pipeFromRig;
  const geometry::RigidTransform rightPose = s.clock.right(frameIndex).pipeFromRig;
  const bool together = s.params.timing.rightOffsetMs == 0.0;
  // The mirror ring of this exposure, to flag the points it passes near.
  std::optional<detail::MirrorSheet> mirror;
  if (s.params.reflection.wetClockFromDeg != s.params.reflection.wetClockToDeg ||
      s.params.reflection.waterMirror) {
    mirror.emplace(s.caster, s.laser, s.params.reflection);
    if (mirror->active()) mirror->build(leftPose);
  }
  const double mirrorReachMm = 4.5 * s.params.imaging.laserSigmaMm + 3.0;
  for (int k = 0; k < count; ++k) {
    const double clockDeg = 360.0 * k / count;
    TrueRingPoint point = s.ringPointOnWall(clockDeg, leftPose);
    point.visibleLeft = !point.underWater &&
                        s.imagedBy(0, point.inRigMm, point.inPipeMm, leftPose, point.leftPixel);
    point.inPipeAtRightMm = point.inPipeMm;
    if (together) {
      point.visibleRight = !point.underWater &&
                           s.imagedBy(1, point.inRigMm, point.inPipeMm, leftPose, point.rightPixel);
    } else {
      // The right camera exposes at another instant: the sheet lies elsewhere on the wall.
      const TrueRingPoint atRight = s.ringPointOnWall(clockDeg, rightPose);
      point.inPipeAtRightMm = atRight.inPipeMm;
      point.visibleRight = !atRight.underWater && s.imagedBy(1, atRight.inRigMm, atRight.inPipeMm,
                                                             rightPose, point.rightPixel);
    }
    s.markLight(point, leftPose);
    if (mirror && mirror->active()) {
      point.reflected = mirror->distanceMm(point.inPipeMm) < mirrorReachMm;
    }
    points.push_back(point);
  }
  s.markBloom(points);
  return points;
}

std::vector<MirrorRingPoint> Simulator::mirrorRing(std::int64_t frameIndex) const {
  const Impl& s = *impl_;
  std::vector<MirrorRingPoint> points;
  detail::MirrorSheet mirror(s.caster, s.laser, s.params.reflection);
  if (!mirror.active()) return points;
  mirror.build(s.clock.left(frameIndex).pipeFromRig);
  for (const detail::MirrorSheet::Sample& sample : mirror.samples()) {
    if (!sample.valid) continue;
    points.push_back({sample.reflectedAtMm, sample.landsAtMm, sample.fresnel, sample.peakDn});
  }
  return points;
}

const std::vector<GlarePatch>& Simulator::glarePatches() const {
  return impl_->glare.patches();
}

const std::vector<DebrisStone>& Simulator::debris() const {
  return impl_->debris.stones();
}

std::optional<WaterLine> Simulator::waterLine(std::int64_t frameIndex) const {
  const Impl& s = *impl_;
  const std::optional<double> surface = s.pipe.waterSurfaceYMm();
  if (!surface) return std::nullopt;
  // The sheet's centre plane meets the water's: z(x) on the line y = surface; its ends where
  // it meets the wall (bisection on each side of the centre).
  const geometry::RigidTransform pose = s.clock.left(frameIndex).pipeFromRig;
  const Eigen::Vector3d n = pose.rotation * s.plane.normal;
  const double d = s.plane.offset - n.dot(pose.translation);
  const double y = *surface;
  const auto onLine = [&](double x) {
    return Eigen::Vector3d(x, y, -(d + n.x() * x + n.y() * y) / n.z());
  };
  const auto outside = [&](double x) {
    const Eigen::Vector3d p = onLine(x);
    const double clockDeg = std::atan2(p.x(), -p.y()) * 180.0 / std::numbers::pi;
    return std::hypot(p.x(), p.y()) > s.pipe.wallRadiusMm(clockDeg, p.z());
  };
  WaterLine line;
  line.surfaceYMm = y;
  for (const double side : {-1.0, 1.0}) {
    double inside = 0.0;
    double beyond = side * s.pipe.nominalRadiusMm() * 1.5;
    for (int iteration = 0; iteration < 80; ++iteration) {
      const double mid = 0.5 * (inside + beyond);
      (outside(mid) ? beyond : inside) = mid;
    }
    (side < 0.0 ? line.fromPipeMm : line.toPipeMm) = onLine(0.5 * (inside + beyond));
  }
  const geometry::RigidTransform rigFromPipe = pose.inverse();
  line.fromRigMm = rigFromPipe * line.fromPipeMm;
  line.toRigMm = rigFromPipe * line.toPipeMm;
  return line;
}

const std::vector<RingSector>& Simulator::ringSectors() const {
  return impl_->sectors;
}

double Simulator::laserProfileDn(double clockDeg) const {
  return impl_->laser.profileDn(clockDeg);
}

double Simulator::emitterClockDeg(const Eigen::Vector3d& pointInRigMm) const {
  return 360.0 * impl_->laser.emitterClockTurns(pointInRigMm);
}

double Simulator::speckleGrainPx() const {
  return impl_->speckle.grainPx();
}

std::vector<MotionEventTruth> Simulator::motionEvents() const {
  std::vector<MotionEventTruth> events;
  for (const detail::DriveEvent& event : impl_->clock.timeline().events()) {
    MotionEventTruth truth;
    truth.reversal = event.kind == detail::DriveEvent::Kind::Reversal;
    truth.fromNs = std::llround(event.fromS * 1e9);
    truth.toNs = std::llround(event.toS * 1e9);
    truth.atPathMm = event.atPathMm;
    truth.backMm = event.backMm;
    events.push_back(truth);
  }
  return events;
}

}  // namespace pipescan::sim
