#include "bulk_wall_caster.h"

#include <cmath>
#include <numbers>

namespace pipescan::sim::detail {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// atan2 to 2e-4 rad (a degree-7 polynomial; 0.03 mm on a 300 mm wall, a thirtieth of a texel),
// for texture coordinates in the bulk pass only.
inline float fastAtan2(float y, float x) {
  // Branch-free so that the bulk loops vectorise.
  const float ax = std::abs(x);
  const float ay = std::abs(y);
  const float big = std::max(std::max(ax, ay), 1e-30f);
  const float ratio = std::min(ax, ay) / big;
  const float s = ratio * ratio;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * ratio + ratio;
  r = ay > ax ? 1.57079637f - r : r;
  r = x < 0.0f ? 3.14159274f - r : r;
  return y < 0.0f ? -r : r;
}

// One straight, branch-free loop over a row (vectorised by the compiler): closed-form
// ray / elliptic-cylinder intersection in ellipse-scaled coordinates, then the water plane.
// Restrict-qualified parameters tell the compiler that the rows do not overlap.
void intersectRays(const BulkGeometry g, const float* __restrict dxs, const float* __restrict dys,
                   const float* __restrict dzs, int count, bool water, float waterSurface,
                   float* __restrict outT, float* __restrict outZ, float* __restrict outTurns,
                   float* __restrict outCos, std::uint32_t* __restrict outSurface) {
  for (int k = 0; k < count; ++k) {
    const float dx = dxs[k];
    const float dy = dys[k];
    const float dz = dzs[k];
    const float du = g.rowU[0] * dx + g.rowU[1] * dy + g.rowU[2] * dz;
    const float dw = g.rowW[0] * dx + g.rowW[1] * dy + g.rowW[2] * dz;
    const float dzPipe = g.rowZ[0] * dx + g.rowZ[1] * dy + g.rowZ[2] * dz;
    const float qa = std::max(du * du + dw * dw, 1e-30f);
    const float qb = 2.0f * (g.ou * du + g.ow * dw);
    const float root = std::sqrt(std::max(qb * qb - 4.0f * qa * g.qc, 0.0f));  // qc < 0
    // The larger root as -2c / (b + root): root > |b| since c < 0, and c is far from 0 (the
    // camera is well inside the pipe), so this one division is accurate for either sign of b.
    const float t = (-2.0f * g.qc) / (qb + root);
    const float us = g.ou + t * du;
    const float ws = g.ow + t * dw;
    const float ua = us * g.a;
    const float wb = ws * g.b;
    const float x = ua * g.sinPhi + wb * g.cosPhi;
    const float negY = ua * g.cosPhi - wb * g.sinPhi;
    float turns = fastAtan2(x, negY) * 0.159154943f;
    turns += turns < 0.0f ? 1.0f : 0.0f;
    const float nu = us / g.a;
    const float nw = ws / g.b;
    const float cosWall = std::max((du * us + dw * ws) / std::sqrt(nu * nu + nw * nw), 0.0f);
    const float dyPipe = g.rowY[0] * dx + g.rowY[1] * dy + g.rowY[2] * dz;
    const float tWater = (waterSurface - g.oy) / std::max(dyPipe, 1e-12f);
    const bool onWater = water & (dyPipe > 1e-12f) & (tWater < t);
    const float tHit = onWater ? tWater : t;
    outT[k] = tHit;
    outZ[k] = g.oz + tHit * dzPipe;
    outTurns[k] = turns;
    outCos[k] = onWater ? dyPipe : cosWall;
    outSurface[k] = onWater ? kWater : kWall;
  }
}

}  // namespace

BulkWallCaster::BulkWallCaster(const PipeModel& pipe)
    : pipe_(pipe),
      sinPhi_(std::sin(pipe.ovalityAxisDeg() * kRadPerDeg)),
      cosPhi_(std::cos(pipe.ovalityAxisDeg() * kRadPerDeg)),
      waterY_(pipe.waterSurfaceYMm()) {}

BulkGeometry BulkWallCaster::geometry(const Eigen::Vector3d& centreInRig,
                                      const geometry::RigidTransform& pipeFromRig) const {
  BulkGeometry g;
  const Eigen::Matrix3d& R = pipeFromRig.rotation;
  const double a = pipe_.semiMajorMm();
  const double b = pipe_.semiMinorMm();
  const Eigen::Vector3d origin = pipeFromRig * centreInRig;
  for (int k = 0; k < 3; ++k) {
    g.rowU[k] = static_cast<float>((sinPhi_ * R(0, k) - cosPhi_ * R(1, k)) / a);
    g.rowW[k] = static_cast<float>((cosPhi_ * R(0, k) + sinPhi_ * R(1, k)) / b);
    g.rowZ[k] = static_cast<float>(R(2, k));
    g.rowY[k] = static_cast<float>(R(1, k));
  }
  const double ou = (sinPhi_ * origin.x() - cosPhi_ * origin.y()) / a;
  const double ow = (cosPhi_ * origin.x() + sinPhi_ * origin.y()) / b;
  g.ou = static_cast<float>(ou);
  g.ow = static_cast<float>(ow);
  g.oz = static_cast<float>(origin.z());
  g.oy = static_cast<float>(origin.y());
  g.qc = static_cast<float>(ou * ou + ow * ow - 1.0);
  g.a = static_cast<float>(a);
  g.b = static_cast<float>(b);
  g.sinPhi = static_cast<float>(sinPhi_);
  g.cosPhi = static_cast<float>(cosPhi_);
  return g;
}

DefectScreen BulkWallCaster::defectScreen(const Eigen::Vector3d& originPipe) const {
  DefectScreen screen;
  screen.pipe = &pipe_;
  screen.defects = pipe_.maxProtrusionMm() > 0.0 || pipe_.maxCavityMm() > 0.0;
  screen.fromMm = static_cast<float>(pipe_.defectsFromMm());
  screen.toMm = static_cast<float>(pipe_.defectsToMm());
  screen.bracketMm = static_cast<float>(pipe_.maxProtrusionMm() + pipe_.maxCavityMm() + 1.0 +
                                        2.0 * (pipe_.semiMajorMm() - pipe_.semiMinorMm()));
  const double innermostMm = pipe_.semiMinorMm() - pipe_.maxProtrusionMm() - 1.0;
  screen.clockPerMm = std::hypot(originPipe.x(), originPipe.y()) / (innermostMm * innermostMm);
  return screen;
}

void BulkWallCaster::intersectRow(const BulkGeometry& g, const CameraRays& rays, std::size_t first,
                                  int count, BulkRow& row) const {
  intersectRays(g, rays.dx.data() + first, rays.dy.data() + first, rays.dz.data() + first, count,
                waterY_.has_value(), waterY_ ? static_cast<float>(*waterY_) : 0.0f, row.t.data(),
                row.z.data(), row.turns.data(), row.cosIncidence.data(), row.surface.data());
}

}  // namespace pipescan::sim::detail
