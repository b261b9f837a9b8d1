#include "wall_ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace pipescan::sim::detail {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;

}  // namespace

WallRayCaster::WallRayCaster(const PipeModel& pipe)
    : pipe_(pipe),
      sinPhi_(std::sin(pipe.ovalityAxisDeg() * kRadPerDeg)),
      cosPhi_(std::cos(pipe.ovalityAxisDeg() * kRadPerDeg)),
      waterY_(pipe.waterSurfaceYMm()) {}

double WallRayCaster::ellipseHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                 double grow) const {
  // Ellipse-aligned coordinates: u along the major axis (clock phi), w 90 degrees clockwise.
  const double s = sinPhi_;
  const double c = cosPhi_;
  const double a = pipe_.semiMajorMm() + grow;
  const double b = pipe_.semiMinorMm() + grow;
  const double ou = (origin.x() * s - origin.y() * c) / a;
  const double ow = (origin.x() * c + origin.y() * s) / b;
  const double du = (dir.x() * s - dir.y() * c) / a;
  const double dw = (dir.x() * c + dir.y() * s) / b;
  const double qa = du * du + dw * dw;
  const double qb = 2.0 * (ou * du + ow * dw);
  const double qc = ou * ou + ow * ow - 1.0;
  if (!(qa > 1e-300)) return std::numeric_limits<double>::infinity();
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  // Numerically stable larger root (the origin is inside: qc < 0).
  const double root = std::sqrt(disc);
  return qb >= 0.0 ? (-2.0 * qc) / (qb + root) : (-qb + root) / (2.0 * qa);
}

double WallRayCaster::wallResidual(const Eigen::Vector3d& point, double& clockRad) const {
  // Polar radius of the point minus the exact wall radius at its clock and axial position.
  const double rho = std::sqrt(point.x() * point.x() + point.y() * point.y());
  clockRad = std::atan2(point.x(), -point.y());
  const double u = point.x() * sinPhi_ - point.y() * cosPhi_;
  const double w = point.x() * cosPhi_ + point.y() * sinPhi_;
  const double a = pipe_.semiMajorMm();
  const double b = pipe_.semiMinorMm();
  const double reference = rho > 0.0 ? a * b * rho / std::sqrt(b * b * u * u + a * a * w * w) : a;
  double slopeArc = 0.0;
  double slopeAxial = 0.0;
  int dominant = -1;
  const double deviation =
      pipe_.deviationWithSlopes(clockRad, point.z(), slopeArc, slopeAxial, dominant);
  return rho - reference - deviation;
}

void WallRayCaster::finishWallHit(Hit& hit) const {
  const Eigen::Vector3d& p = hit.pointPipe;
  hit.clockRad = std::atan2(p.x(), -p.y());
  const double s = sinPhi_;
  const double c = cosPhi_;
  const double a = pipe_.semiMajorMm();
  const double b = pipe_.semiMinorMm();
  const double u = p.x() * s - p.y() * c;
  const double w = p.x() * c + p.y() * s;
  // Outward normal of the reference ellipse, back in pipe x, y.
  const double nu = u / (a * a);
  const double nw = w / (b * b);
  Eigen::Vector3d outward(nu * s + nw * c, -nu * c + nw * s, 0.0);
  outward.normalize();
  double slopeArc = 0.0;
  double slopeAxial = 0.0;
  int dominant = -1;
  const double deviation =
      pipe_.deviationWithSlopes(hit.clockRad, p.z(), slopeArc, slopeAxial, dominant);
  if (dominant >= 0) {
    // Height field r = r_ref + h tilts the outward normal against its gradient.
    const Eigen::Vector3d clockwise(std::cos(hit.clockRad), std::sin(hit.clockRad), 0.0);
    outward = (outward - slopeArc * clockwise - slopeAxial * Eigen::Vector3d::UnitZ()).normalized();
    const double peak = pipe_.defects()[static_cast<std::size_t>(dominant)].peakMm;
    hit.dominantDefect = dominant;
    hit.defectWeight = std::min(1.0, std::abs(deviation / peak));
  }
  hit.normalPipe = -outward;
}

bool WallRayCaster::touchesDefects(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                   double& tLo, double& tHi, double* minEdgeMm) const {
  if (!(pipe_.maxProtrusionMm() > 0.0 || pipe_.maxCavityMm() > 0.0)) return false;
  // Grown/shrunk ellipses bound the wall r_ref + h; their polar radius differs from
  // r_ref + grow by at most grow * (a / b - 1), hence the margin.
  const double span = pipe_.maxProtrusionMm() + pipe_.maxCavityMm();
  const double margin =
      0.25 + 2.0 * span * (pipe_.semiMajorMm() / pipe_.semiMinorMm() - 1.0) + 0.01 * span;
  tLo = std::max(0.0, ellipseHit(origin, dir, -(pipe_.maxProtrusionMm() + margin)));
  tHi = ellipseHit(origin, dir, pipe_.maxCavityMm() + margin);
  if (!std::isfinite(tHi)) return false;
  const Eigen::Vector3d pLo = origin + tLo * dir;
  const Eigen::Vector3d pHi = origin + tHi * dir;
  const double clock0 = std::atan2(pLo.x(), -pLo.y());
  double clock1 = std::atan2(pHi.x(), -pHi.y());
  if (clock1 - clock0 > kPi) clock1 -= kTwoPi;
  if (clock0 - clock1 > kPi) clock1 += kTwoPi;
  return pipe_.mayHaveDefects(std::min(pLo.z(), pHi.z()), std::max(pLo.z(), pHi.z()),
                              std::min(clock0, clock1), std::max(clock0, clock1), minEdgeMm);
}

Hit WallRayCaster::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  double tLo = 0.0;
  double tHi = 0.0;
  double minEdge = pipe_.minEdgeMm();
  const bool bracketed = touchesDefects(origin, dir, tLo, tHi, &minEdge);
  return castBracketed(origin, dir, bracketed, tLo, tHi, minEdge);
}

std::optional<Hit> WallRayCaster::castNearDefect(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& dir) const {
  double tLo = 0.0;
  double tHi = 0.0;
  double minEdge = pipe_.minEdgeMm();
  if (!touchesDefects(origin, dir, tLo, tHi, &minEdge)) return std::nullopt;
  const Hit hit = castBracketed(origin, dir, true, tLo, tHi, minEdge);
  if (hit.surface != Surface::Wall) return std::nullopt;
  return hit;
}

double WallRayCaster::marchToWall(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                  double tLo, double tHi, double minEdgeMm, double t) const {
  // March for the first sign change of the wall residual (steps finer than the narrowest edge
  // of the defects this ray can meet, so no feature is stepped over), then refine by Illinois.
  const double stepMm = std::clamp(0.4 * minEdgeMm, 0.2, 4.0);
  const int steps = std::clamp(static_cast<int>(std::ceil((tHi - tLo) / stepMm)), 1, 2000);
  const double h = (tHi - tLo) / steps;
  double clock = 0.0;
  double ta = tLo;
  double fa = wallResidual(origin + ta * dir, clock);
  double tb = tHi;
  double fb = 0.0;
  bool bracketed = false;
  for (int k = 1; k <= steps; ++k) {
    const double tk = tLo + k * h;
    const double fk = wallResidual(origin + tk * dir, clock);
    if (fk >= 0.0) {
      tb = tk;
      fb = fk;
      bracketed = true;
      break;
    }
    ta = tk;
    fa = fk;
  }
  if (!bracketed) return t;
  if (!(fa < 0.0)) return tb;
  int side = 0;
  for (int iteration = 0; iteration < 80 && tb - ta > 1e-7; ++iteration) {
    const double tm = (ta * fb - tb * fa) / (fb - fa);
    const double fm = wallResidual(origin + tm * dir, clock);
    if (fm >= 0.0) {
      tb = tm;
      fb = fm;
      if (side == 1) fa *= 0.5;
      side = 1;
    } else {
      ta = tm;
      fa = fm;
      if (side == -1) fb *= 0.5;
      side = -1;
    }
    if (fm == 0.0) break;
  }
  return 0.5 * (ta + tb);
}

Hit WallRayCaster::castBracketed(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                 bool nearDefect, double tLo, double tHi, double minEdgeMm) const {
  Hit hit;
  double t = ellipseHit(origin, dir, 0.0);
  if (!std::isfinite(t)) return hit;
  if (nearDefect) t = marchToWall(origin, dir, tLo, tHi, minEdgeMm, t);
  hit.surface = Surface::Wall;
  hit.t = t;
  if (waterY_ && dir.y() > 0.0) {
    const double tWater = (*waterY_ - origin.y()) / dir.y();
    if (tWater > 0.0 && tWater < t) {
      hit.surface = Surface::Water;
      hit.t = tWater;
      hit.pointPipe = origin + tWater * dir;
      hit.normalPipe = -Eigen::Vector3d::UnitY();
      hit.clockRad = std::atan2(hit.pointPipe.x(), -hit.pointPipe.y());
      return hit;
    }
  }
  hit.pointPipe = origin + t * dir;
  finishWallHit(hit);
  return hit;
}

}  // namespace pipescan::sim::detail
