#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "pipescan/profile/ring_scan.h"

namespace pipescan::map {

/// One vertex of the 3D map (map.ply, FORMAT.md). Plain value type.
struct MeshVertex {
  Eigen::Vector3f positionMm = Eigen::Vector3f::Zero();  ///< x, y in the ring plane relative
                                                         ///< to the ring centre, z along the pipe.
  std::uint8_t red = 0;
  std::uint8_t green = 0;
  std::uint8_t blue = 0;
  float deviationMm = 0.0f;  ///< The point's radial deviation (+: cavity, -: protrusion).
};

/// A triangle of the 3D map: indices into the run's vertex list (0-based, in order of writing).
struct MeshFace {
  std::array<std::int32_t, 3> vertices{};
};

/// How rings become the mesh. Plain value type; validated by RingMesher's constructor.
struct MeshOptions {
  /// A valid ring is meshed only when it lies at least this far along the pipe from the last
  /// meshed ring (mm, >= 0): a stationary robot adds no coincident rings, and a larger value
  /// thins the mesh of a long run. 0 meshes every valid ring.
  double ringStepMm = 1.0;
  /// Every pointStride-th slot of a ring becomes a vertex (>= 1); 1 keeps every point.
  int pointStride = 1;
  /// Consecutive meshed rings further apart than this (mm) are not joined: the gap stays open.
  double maxRingGapMm = 25.0;
};

/// Grey given to vertices whose point has no colour (outside or behind the colour camera).
inline constexpr std::uint8_t kNoColourGrey = 128;

/// Turns rings into mesh vertices and faces, one ring at a time, without keeping the run: a
/// vertex per valid point (x, y in the plane perpendicular to the pipe axis relative to the
/// ring's fitted centre, see CrossSectionFrame; z = ring distance + the point's offset along the
/// axis from the ring centre, which is zero when the laser plane is perpendicular to the axis),
/// and two triangles joining slots i, i+1 (wrapping at the end) of this ring and the previous
/// meshed ring only when all four corners are valid: gaps stay open. An invalid ring, a change
/// in the number of slots or a step over maxRingGapMm breaks the surface. Triangles face outwards
/// (away from the pipe axis). Memory: one ring's worth, allocated on the first ring (and again
/// only if a ring has more slots). Bound to one thread.
class RingMesher {
 public:
  /// Throws InputError naming the option when `options` is out of range.
  explicit RingMesher(const MeshOptions& options);

  /// Meshes `ring` if it is valid and far enough from the last meshed ring; returns whether it
  /// was. On true, ringVertices() and ringFaces() hold this ring's new vertices and faces.
  bool addRing(const profile::RingScan& ring);

  /// Vertices added by the last meshed ring, in the order they are numbered.
  const std::vector<MeshVertex>& ringVertices() const { return vertices_; }
  /// Faces added by the last meshed ring (joining it to the previous one).
  const std::vector<MeshFace>& ringFaces() const { return faces_; }

  std::int64_t vertexCount() const { return vertexCount_; }  ///< Vertices so far, whole run.
  std::int64_t faceCount() const { return faceCount_; }      ///< Faces so far, whole run.
  /// Rings not meshed because the vertex count would overflow PLY's int indices.
  std::int64_t ringsRefused() const { return ringsRefused_; }

  const MeshOptions& options() const { return options_; }  ///< As constructed.

 private:
  MeshOptions options_;
  std::vector<MeshVertex> vertices_;
  std::vector<MeshFace> faces_;
  std::vector<std::int32_t> previousIndex_;  // per slot of the previous meshed ring, -1: none
  std::vector<std::int32_t> currentIndex_;
  std::vector<Eigen::Vector3f> previousPosition_;
  std::vector<Eigen::Vector3f> currentPosition_;
  bool havePrevious_ = false;
  bool brokenSinceMeshed_ = true;  // an invalid ring arrived since the last meshed ring
  double previousDistanceMm_ = 0.0;
  std::int64_t vertexCount_ = 0;
  std::int64_t faceCount_ = 0;
  std::int64_t ringsRefused_ = 0;
};

}  // namespace pipescan::map
