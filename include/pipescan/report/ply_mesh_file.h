#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "pipescan/map/ring_mesher.h"

namespace pipescan::report {

/// Bytes of one map.ply vertex record: float x, y, z, uchar red, green, blue, float deviation.
inline constexpr std::size_t kPlyVertexBytes = 19;
/// Bytes of one face record: uchar 3, then three int indices.
inline constexpr std::size_t kPlyFaceBytes = 13;

/// map.ply's header (FORMAT.md) for the given counts, ending with "end_header\n".
std::string plyHeader(std::int64_t vertices, std::int64_t faces);

/// Streams the 3D map to disk while rings arrive and assembles map.ply on demand, so that the
/// run's vertices never sit in memory: vertex and face records go, already in PLY's binary
/// little-endian layout, to two scratch files; write() joins the header (which needs the counts)
/// and both files into the PLY through a temporary name. Bound to one thread.
class PlyMeshFile {
 public:
  /// Creates (truncates) the two scratch files. Throws std::runtime_error naming the file.
  PlyMeshFile(std::filesystem::path vertexScratch, std::filesystem::path faceScratch);
  /// Removes the scratch files.
  ~PlyMeshFile();
  PlyMeshFile(const PlyMeshFile&) = delete;
  PlyMeshFile& operator=(const PlyMeshFile&) = delete;

  /// Appends one ring's vertices and faces (indices refer to all vertices appended so far).
  /// Throws std::runtime_error naming the scratch file on a write error.
  void append(std::span<const map::MeshVertex> vertices, std::span<const map::MeshFace> faces);

  /// Writes everything appended so far as a complete PLY at `path` (via path + ".tmp").
  /// Throws std::runtime_error naming the file on failure.
  void write(const std::filesystem::path& path);

  std::int64_t vertexCount() const { return vertexCount_; }  ///< Vertices appended so far.
  std::int64_t faceCount() const { return faceCount_; }      ///< Faces appended so far.

 private:
  std::filesystem::path vertexScratch_;
  std::filesystem::path faceScratch_;
  std::ofstream vertices_;
  std::ofstream faces_;
  std::vector<char> buffer_;
  std::int64_t vertexCount_ = 0;
  std::int64_t faceCount_ = 0;
};

}  // namespace pipescan::report
