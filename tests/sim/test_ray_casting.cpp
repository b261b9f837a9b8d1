// The simulator's two ray casters and the screen between them (src/sim, internal): the fast
// float pass over whole rows must find the reference wall where the exact caster does, and must
// send every ray that meets a defect to the exact pass.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "../../src/sim/bulk_wall_caster.h"
#include "../../src/sim/camera_rays.h"
#include "../../src/sim/corrosion_pits.h"
#include "../../src/sim/wall_ray_caster.h"
#include "pipescan/common/input_error.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;
using namespace pipescan::sim;
using namespace pipescan::sim::detail;

namespace {

// The left IR camera's rays and the rig's pose at `frame` of scenario `name` (2 frames, no RGB).
struct CameraAtFrame {
  ScenarioParams params;
  PipeModel pipe;
  CameraRays rays;
  geometry::RigidTransform pipeFromRig;
};

CameraAtFrame leftCamera(const std::string& name, std::int64_t frame) {
  ScenarioParams params = makeScenario(name);
  params.frameCount = frame + 1;
  params.imaging.renderRgb = false;
  const Simulator simulator(params);
  return {params, simulator.pipe(),
          buildCameraRays(simulator.rig().left, geometry::RigidTransform{},
                          simulator.truePlaneInRig().normal, "left"),
          simulator.truth(frame).pipeFromRig};
}

}  // namespace

TEST_CASE("the bulk pass finds the reference wall and the water where the exact caster does",
          "[sim][raycast]") {
  // Float arithmetic on distances of at most a few metres: relative error ~1e-6, so 0.01 mm at
  // 10 m; an image point moves 0.01 px for about 0.01 mm at the ring, far below the noise.
  for (const char* name : {"clean_300", "tilted_oval_300", "harsh_300"}) {
    CAPTURE(name);
    const CameraAtFrame c = leftCamera(name, 0);
    // The reference wall alone (harsh_300's protrusion is the other test's business).
    const PipeModel wall(c.pipe.nominalDiameterMm(), c.pipe.ovalityPct(), c.pipe.ovalityAxisDeg(),
                         {}, c.pipe.waterDepthMm());
    const BulkWallCaster bulk(wall);
    const WallRayCaster exact(wall);
    const BulkGeometry g = bulk.geometry(c.rays.centreInRig, c.pipeFromRig);
    const Eigen::Vector3d origin = c.pipeFromRig * c.rays.centreInRig;
    BulkRow row;
    row.resize(static_cast<std::size_t>(c.rays.width));
    int compared = 0;
    int water = 0;
    double worstRelative = 0.0;
    for (int v = 0; v < c.rays.height; v += 7) {
      const std::size_t first =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(c.rays.width);
      bulk.intersectRow(g, c.rays, first, c.rays.width, row);
      for (int u = 0; u < c.rays.width; u += 7) {
        const std::size_t k = static_cast<std::size_t>(u);
        const Hit hit = exact.cast(origin, c.pipeFromRig.rotation * c.rays.direction(first + k));
        REQUIRE(hit.surface != Surface::None);
        const std::uint8_t surface = hit.surface == Surface::Water ? kWater : kWall;
        // Rays within a hair of the water line may fall either side of it.
        if (surface != row.surface[k] &&
            std::abs(hit.pointPipe.y() - *wall.waterSurfaceYMm()) < 0.5)
          continue;
        REQUIRE(row.surface[k] == surface);
        water += surface == kWater ? 1 : 0;
        const double relative = std::abs(static_cast<double>(row.t[k]) - hit.t) / hit.t;
        worstRelative = std::max(worstRelative, relative);
        CHECK(static_cast<double>(row.z[k]) == Approx(hit.pointPipe.z()).margin(1e-5 * hit.t));
        if (surface == kWall) {
          // Texture coordinate: clock in turns.
          const double turns = clockTurns(hit.clockRad);
          double dTurns = std::abs(static_cast<double>(row.turns[k]) - turns);
          dTurns = std::min(dTurns, 1.0 - dTurns);
          // The fast atan2's error (at most 2.1e-4 rad, 0.03 mm on this wall: a thirtieth of a
          // 1 mm texel) plus the float hit's position error across the ~150 mm radius.
          const double clockErrorRad = dTurns * 2.0 * 3.14159265358979323846;
          CHECK(clockErrorRad < 2.1e-4 + 1e-5 * hit.t / 145.0);
          const double cosIncidence =
              -hit.normalPipe.dot(c.pipeFromRig.rotation * c.rays.direction(first + k));
          CHECK(static_cast<double>(row.cosIncidence[k]) == Approx(cosIncidence).margin(1e-4));
        }
        ++compared;
      }
    }
    CHECK(compared > 15000);
    CHECK(worstRelative < 1e-5);
    if (std::string(name) == "harsh_300") CHECK(water > 100);
  }
}

TEST_CASE("every ray that meets a defect is sent to the exact pass", "[sim][raycast]") {
  // The screen is what keeps the fast pass from drawing a smooth wall over a defect: any pixel
  // whose exact hit lies on a defect (or whose distance differs from the reference wall's) must
  // be flagged.
  for (const char* name : {"defects_300", "corroded_600"}) {
    CAPTURE(name);
    const CameraAtFrame c = leftCamera(name, 150);
    const BulkWallCaster bulk(c.pipe);
    const WallRayCaster exact(c.pipe);
    const BulkGeometry g = bulk.geometry(c.rays.centreInRig, c.pipeFromRig);
    const Eigen::Vector3d origin = c.pipeFromRig * c.rays.centreInRig;
    const DefectScreen screen = bulk.defectScreen(origin);
    BulkRow row;
    row.resize(static_cast<std::size_t>(c.rays.width));
    int onDefects = 0;
    int flagged = 0;
    int pixels = 0;
    for (int v = 0; v < c.rays.height; v += 3) {
      const std::size_t first =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(c.rays.width);
      bulk.intersectRow(g, c.rays, first, c.rays.width, row);
      for (int u = 0; u < c.rays.width; u += 3) {
        const std::size_t k = static_cast<std::size_t>(u);
        ++pixels;
        const bool sent = screen.mayMeetDefect(row.z[k], row.turns[k], row.cosIncidence[k]);
        flagged += sent ? 1 : 0;
        const Hit hit = exact.cast(origin, c.pipeFromRig.rotation * c.rays.direction(first + k));
        const bool changed = hit.dominantDefect >= 0 ||
                             std::abs(hit.t - static_cast<double>(row.t[k])) > 1e-5 * hit.t;
        if (!changed) continue;
        ++onDefects;
        CAPTURE(u, v, hit.t, row.t[k]);
        REQUIRE(sent);
      }
    }
    CHECK(onDefects > 200);       // the scenario's defects are in view
    CHECK(flagged < pixels / 2);  // and the screen still spares most of the image
  }
}

TEST_CASE("an exact hit lands on a protrusion's plateau, with its normal", "[sim][raycast]") {
  // A 5 mm high protrusion (peak -5) of 60 mm x 40 deg at 3 o'clock, z 500, in a round 300 mm
  // pipe: on its plateau the wall is the cylinder of radius 145 mm, facing the axis.
  const Defect protrusion{DefectShape::Patch, 500.0, 90.0, 60.0, 40.0, 4.0, -5.0};
  const PipeModel pipe(300.0, 0.0, 90.0, {protrusion});
  const WallRayCaster caster(pipe);
  // An oblique ray from off the axis towards the plateau's centre.
  const Eigen::Vector3d origin(-10.0, 20.0, 450.0);
  const Eigen::Vector3d dir = (Eigen::Vector3d(145.0, 3.0, 505.0) - origin).normalized();
  // |origin_xy + t dir_xy| = 145, the larger root.
  const double qa = dir.head<2>().squaredNorm();
  const double qb = 2.0 * origin.head<2>().dot(dir.head<2>());
  const double qc = origin.head<2>().squaredNorm() - 145.0 * 145.0;
  const double expected = (-qb + std::sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa);
  const std::optional<Hit> hit = caster.castNearDefect(origin, dir);
  REQUIRE(hit);
  CHECK(hit->surface == Surface::Wall);
  CHECK(hit->t == Approx(expected).margin(1e-6));  // Illinois refines to 1e-7 mm
  CHECK(hit->dominantDefect == 0);
  CHECK(hit->defectWeight == Approx(1.0));
  const Eigen::Vector3d inward(-hit->pointPipe.x(), -hit->pointPipe.y(), 0.0);
  CHECK(hit->normalPipe.dot(inward.normalized()) == Approx(1.0).margin(1e-9));
  CHECK(caster.cast(origin, dir).t == hit->t);
  // Rays whose bracket misses the defect are not marched: the closed form stands.
  const Eigen::Vector3d left(-1.0, 0.0, 0.0);
  CHECK_FALSE(caster.castNearDefect(origin, left));
  CHECK(caster.cast(origin, left).t ==
        Approx(std::sqrt(150.0 * 150.0 - 20.0 * 20.0) - 10.0).margin(1e-9));
}

TEST_CASE("generated corrosion pits do not overlap and follow the seed", "[sim][pits]") {
  CorrosionParams corrosion;
  corrosion.pitCount = 60;
  corrosion.axialFromMm = 400.0;
  corrosion.axialToMm = 700.0;
  corrosion.depthMinMm = 1.0;
  corrosion.depthMaxMm = 4.0;
  corrosion.radiusMinMm = 5.0;
  corrosion.radiusMaxMm = 15.0;
  const std::vector<Defect> pits = generateCorrosionPits(corrosion, 300.0, 7);
  REQUIRE(pits.size() == 60);
  for (std::size_t i = 0; i < pits.size(); ++i) {
    const Defect& p = pits[i];
    CHECK(p.shape == DefectShape::Round);
    CHECK(p.axialMm >= 400.0);
    CHECK(p.axialMm <= 700.0);
    CHECK(p.peakMm >= 1.0);
    CHECK(p.peakMm <= 4.0);
    CHECK(p.edgeMm >= 5.0);
    CHECK(p.edgeMm <= 15.0);
    for (std::size_t j = 0; j < i; ++j) {
      // Arc length at the nominal 150 mm radius between the centres, against both radii.
      double dClock = std::fmod(std::abs(pits[j].clockDeg - p.clockDeg), 360.0);
      dClock = std::min(dClock, 360.0 - dClock);
      const double arc = 150.0 * dClock * 3.14159265358979323846 / 180.0;
      CHECK(std::hypot(arc, pits[j].axialMm - p.axialMm) >= pits[j].edgeMm + p.edgeMm);
    }
  }
  const std::vector<Defect> again = generateCorrosionPits(corrosion, 300.0, 7);
  const std::vector<Defect> other = generateCorrosionPits(corrosion, 300.0, 8);
  REQUIRE(again.size() == pits.size());
  CHECK(again.front().axialMm == pits.front().axialMm);
  CHECK(again.back().clockDeg == pits.back().clockDeg);
  CHECK(other.front().axialMm != pits.front().axialMm);
  // A range with no room for them all yields fewer pits, never overlapping ones.
  corrosion.axialToMm = 410.0;
  corrosion.radiusMinMm = 10.0;
  CHECK(generateCorrosionPits(corrosion, 300.0, 7).size() < 60);  // about 40 fit round the pipe
  corrosion.axialToMm = 300.0;
  CHECK_THROWS_AS(generateCorrosionPits(corrosion, 300.0, 7), InputError);
}
