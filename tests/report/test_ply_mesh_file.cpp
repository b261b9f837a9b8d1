#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "map/synthetic_pipe.h"
#include "pipescan/map/ring_mesher.h"
#include "pipescan/report/ply_mesh_file.h"
#include "report/ply_reader.h"
#include "support/temp_dir.h"

using pipescan::map::MeshFace;
using pipescan::map::MeshVertex;
using pipescan::map::RingMesher;
using pipescan::report::PlyMeshFile;

TEST_CASE("map.ply is a valid binary little-endian PLY holding the mesh", "[report][ply]") {
  pipescan::testing::TempDir dir("pipescan-ply");
  pipescan::testing::SyntheticPipe pipe;
  pipe.defects = {pipescan::testing::plate(3.0, 4.0, 90.0, 30.0, -3.0, pipe.radiusMm)};
  pipescan::testing::RingSampling sampling;
  sampling.points = 64;
  sampling.invalidFraction = 0.05;
  sampling.yawDeg = 2.0;
  std::mt19937 random(9);

  RingMesher mesher(pipescan::map::MeshOptions{});
  std::vector<MeshVertex> vertices;
  std::vector<MeshFace> faces;
  std::vector<int> ringOfVertex;
  {
    PlyMeshFile ply(dir / "vertices.bin", dir / "faces.bin");
    for (int i = 0; i < 12; ++i) {
      pipescan::profile::RingScan ring =
          pipescan::testing::sampleRing(pipe, 1.0 * i, sampling, random, i);
      if (i == 6) ring.valid = false;  // a lost frame: the surface breaks there
      if (!mesher.addRing(ring)) continue;
      ply.append(mesher.ringVertices(), mesher.ringFaces());
      vertices.insert(vertices.end(), mesher.ringVertices().begin(), mesher.ringVertices().end());
      ringOfVertex.insert(ringOfVertex.end(), mesher.ringVertices().size(), i);
      faces.insert(faces.end(), mesher.ringFaces().begin(), mesher.ringFaces().end());
      if (i == 4) {
        ply.write(dir / "snapshot.ply");  // mid-run: complete as far as it goes
        const auto snapshot = pipescan::testing::readPly((dir / "snapshot.ply").string());
        CHECK(snapshot.vertices.size() == vertices.size());
        CHECK(snapshot.faces.size() == faces.size());
      }
    }
    CHECK(ply.vertexCount() == static_cast<std::int64_t>(vertices.size()));
    ply.write(dir / "map.ply");
  }
  // The scratch files go with the writer; the PLY stays.
  CHECK_FALSE(std::filesystem::exists(dir / "vertices.bin"));
  CHECK_FALSE(std::filesystem::exists(dir / "faces.bin"));
  CHECK_FALSE(std::filesystem::exists(dir / "map.ply.tmp"));

  // The independent reader checks the header keywords, the property list, that every face is a
  // triangle with indices below the vertex count, and that the file is exactly as long as the
  // header implies.
  const auto mesh = pipescan::testing::readPly((dir / "map.ply").string());
  REQUIRE(mesh.vertices.size() == vertices.size());
  REQUIRE(mesh.faces.size() == faces.size());
  CHECK(std::filesystem::file_size(dir / "map.ply") ==
        pipescan::report::plyHeader(static_cast<std::int64_t>(vertices.size()),
                                    static_cast<std::int64_t>(faces.size()))
                .size() +
            19 * vertices.size() + 13 * faces.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    CHECK(mesh.vertices[i].x == vertices[i].positionMm.x());
    CHECK(mesh.vertices[i].y == vertices[i].positionMm.y());
    CHECK(mesh.vertices[i].z == vertices[i].positionMm.z());
    CHECK(mesh.vertices[i].red == vertices[i].red);
    CHECK(mesh.vertices[i].deviation == vertices[i].deviationMm);
  }
  for (std::size_t i = 0; i < faces.size(); ++i) CHECK(mesh.faces[i] == faces[i].vertices);
  // The plate shows in the deviation; no face joins ring 5 to ring 7 across the lost frame.
  float lowest = 0.0f;
  for (const auto& v : mesh.vertices) lowest = std::min(lowest, v.deviation);
  CHECK(lowest < -2.0f);
  for (const auto& face : mesh.faces) {
    int first = 100;
    int last = -1;
    for (const auto index : face) {
      first = std::min(first, ringOfVertex[static_cast<std::size_t>(index)]);
      last = std::max(last, ringOfVertex[static_cast<std::size_t>(index)]);
    }
    CHECK(last - first == 1);  // joins consecutive rings only
    CHECK_FALSE(first == 5);   // ring 6 was lost: nothing joins 5 to 7
  }
  CHECK_FALSE(mesh.faces.empty());
}

TEST_CASE("an empty mesh is still a valid PLY", "[report][ply]") {
  pipescan::testing::TempDir dir("pipescan-ply");
  PlyMeshFile ply(dir / "v.bin", dir / "f.bin");
  ply.write(dir / "map.ply");
  const auto mesh = pipescan::testing::readPly((dir / "map.ply").string());
  CHECK(mesh.vertices.empty());
  CHECK(mesh.faces.empty());
}
