#include <cmath>
#include <numbers>
#include <set>
#include <utility>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/map/ring_mesher.h"

using pipescan::map::MeshFace;
using pipescan::map::MeshOptions;
using pipescan::map::RingMesher;
using pipescan::profile::RingScan;

namespace {

constexpr double kRadiusMm = 150.0;

// A circular ring of `slots` points about a centre off the rig axis, at `distanceMm`.
RingScan circleRing(int slots, double distanceMm) {
  RingScan ring;
  ring.valid = true;
  ring.distanceMm = distanceMm;
  ring.centerMm = {6.0, -4.0, 250.0};
  ring.points.resize(static_cast<std::size_t>(slots));
  for (int i = 0; i < slots; ++i) {
    const double a = 2.0 * std::numbers::pi * i / slots;
    auto& p = ring.points[static_cast<std::size_t>(i)];
    p.positionMm =
        (ring.centerMm + Eigen::Vector3d(kRadiusMm * std::sin(a), -kRadiusMm * std::cos(a), 0.0))
            .cast<float>();
    p.deviationMm = 0.1f * static_cast<float>(i);
    p.valid = true;
    p.hasColour = i % 2 == 0;
    p.red = 200;
    p.green = 100;
    p.blue = 50;
  }
  return ring;
}

// The second ring's vertices (ring-local numbers) that the faces use.
std::set<int> slotsUsed(const std::vector<MeshFace>& faces, std::int64_t firstIndexOfRing,
                        int slots) {
  std::set<int> used;
  for (const MeshFace& face : faces) {
    for (const auto index : face.vertices) {
      if (index >= firstIndexOfRing)
        used.insert(static_cast<int>(index - firstIndexOfRing) % slots);
    }
  }
  return used;
}

}  // namespace

TEST_CASE("vertices sit about the ring centre, z along the pipe, faces join neighbours",
          "[map][mesh]") {
  RingMesher mesher(MeshOptions{});
  REQUIRE(mesher.addRing(circleRing(12, 100.0)));
  CHECK(mesher.ringFaces().empty());  // nothing to join yet
  REQUIRE(mesher.ringVertices().size() == 12);
  const auto& v3 = mesher.ringVertices()[3];  // 90 deg: the right
  CHECK(v3.positionMm.x() == Approx(kRadiusMm).margin(1e-3));
  CHECK(v3.positionMm.y() == Approx(0.0).margin(1e-3));
  CHECK(v3.positionMm.z() == Approx(100.0).margin(1e-4));
  CHECK(v3.deviationMm == Approx(0.3f));
  // Slot 3 has no colour: written grey; slot 2 keeps its colour.
  CHECK(v3.red == pipescan::map::kNoColourGrey);
  CHECK(mesher.ringVertices()[2].red == 200);
  CHECK(mesher.ringVertices()[2].blue == 50);

  REQUIRE(mesher.addRing(circleRing(12, 101.0)));
  const auto& faces = mesher.ringFaces();
  CHECK(faces.size() == 24);  // two triangles per neighbouring slot pair, 12 pairs with the wrap
  CHECK(mesher.vertexCount() == 24);
  for (const MeshFace& face : faces) {
    for (const auto index : face.vertices) {
      CHECK(index >= 0);
      CHECK(index < 24);
    }
  }
}

TEST_CASE("triangles face away from the pipe axis", "[map][mesh]") {
  for (const double step : {1.0, -1.0}) {  // the robot driving forwards or backing up
    RingMesher mesher(MeshOptions{});
    std::vector<Eigen::Vector3f> positions;  // all vertices by index
    REQUIRE(mesher.addRing(circleRing(16, 50.0)));
    for (const auto& v : mesher.ringVertices()) positions.push_back(v.positionMm);
    REQUIRE(mesher.addRing(circleRing(16, 50.0 + step)));
    for (const auto& v : mesher.ringVertices()) positions.push_back(v.positionMm);
    REQUIRE(mesher.ringFaces().size() == 32);
    for (const MeshFace& face : mesher.ringFaces()) {
      const Eigen::Vector3f& a = positions[static_cast<std::size_t>(face.vertices[0])];
      const Eigen::Vector3f& b = positions[static_cast<std::size_t>(face.vertices[1])];
      const Eigen::Vector3f& c = positions[static_cast<std::size_t>(face.vertices[2])];
      const Eigen::Vector3f normal = (b - a).cross(c - a);
      const Eigen::Vector3f centroid = (a + b + c) / 3.0f;
      CHECK(normal.x() * centroid.x() + normal.y() * centroid.y() > 0.0f);
    }
  }
}

TEST_CASE("gaps stay open: missing points, invalid rings and long jumps are not bridged",
          "[map][mesh]") {
  SECTION("a missing point removes the quads on both sides of it") {
    RingMesher mesher(MeshOptions{});
    mesher.addRing(circleRing(12, 0.0));
    RingScan second = circleRing(12, 1.0);
    second.points[5].valid = false;
    REQUIRE(mesher.addRing(second));
    CHECK(mesher.ringVertices().size() == 11);
    CHECK(mesher.ringFaces().size() == 20);  // quads (4,5) and (5,6) are missing
    // Vertices are numbered densely: ring 2's vertices are 12..22 and none is slot 5's.
    const std::set<int> used = slotsUsed(mesher.ringFaces(), 12, 11);
    CHECK(used.size() == 11);
  }
  SECTION("an invalid ring in between breaks the surface") {
    RingMesher mesher(MeshOptions{});
    mesher.addRing(circleRing(12, 0.0));
    RingScan lost = circleRing(12, 1.0);
    lost.valid = false;
    CHECK_FALSE(mesher.addRing(lost));
    REQUIRE(mesher.addRing(circleRing(12, 2.0)));
    CHECK(mesher.ringFaces().empty());
    REQUIRE(mesher.addRing(circleRing(12, 3.0)));
    CHECK(mesher.ringFaces().size() == 24);
  }
  SECTION("a jump beyond maxRingGapMm is not joined") {
    MeshOptions options;
    options.maxRingGapMm = 10.0;
    RingMesher mesher(options);
    mesher.addRing(circleRing(12, 0.0));
    REQUIRE(mesher.addRing(circleRing(12, 11.0)));
    CHECK(mesher.ringFaces().empty());
  }
  SECTION("rings with a different number of slots are not joined") {
    RingMesher mesher(MeshOptions{});
    mesher.addRing(circleRing(12, 0.0));
    REQUIRE(mesher.addRing(circleRing(16, 1.0)));
    CHECK(mesher.ringFaces().empty());
  }
}

TEST_CASE("a stationary robot adds no coincident rings and stride thins the mesh", "[map][mesh]") {
  MeshOptions options;
  options.ringStepMm = 2.0;
  options.pointStride = 3;
  RingMesher mesher(options);
  REQUIRE(mesher.addRing(circleRing(12, 0.0)));
  CHECK(mesher.ringVertices().size() == 4);
  CHECK_FALSE(mesher.addRing(circleRing(12, 0.0)));  // standing still
  CHECK_FALSE(mesher.addRing(circleRing(12, 1.5)));  // closer than ringStepMm
  REQUIRE(mesher.addRing(circleRing(12, 2.5)));
  CHECK(mesher.ringFaces().size() == 8);
  CHECK(mesher.vertexCount() == 8);

  options.pointStride = 0;
  CHECK_THROWS_AS(RingMesher(options), pipescan::InputError);
}
