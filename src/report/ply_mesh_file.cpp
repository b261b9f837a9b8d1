#include "pipescan/report/ply_mesh_file.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "pipescan/report/atomic_file.h"

namespace pipescan::report {

namespace {

// Little-endian byte order whatever the host's.
char* putUint32(char* out, std::uint32_t value) {
  for (int byte = 0; byte < 4; ++byte) {
    out[byte] = static_cast<char>((value >> (8 * byte)) & 0xFFU);
  }
  return out + 4;
}

char* putFloat(char* out, float value) {
  return putUint32(out, std::bit_cast<std::uint32_t>(value));
}

char* putInt32(char* out, std::int32_t value) {
  return putUint32(out, static_cast<std::uint32_t>(value));
}

void openScratch(std::ofstream& stream, const std::filesystem::path& path) {
  stream.open(path, std::ios::binary | std::ios::trunc);
  if (!stream) throw std::runtime_error("cannot create the scratch file " + path.string());
}

}  // namespace

std::string plyHeader(std::int64_t vertices, std::int64_t faces) {
  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment pipescan 3D map: mm; x, y in the ring plane about the ring centre "
      "(x right, y down), z along the pipe\n"
      "comment deviation: radial, mm, + wall further out (cavity), - further in (protrusion)\n";
  header += "element vertex " + std::to_string(vertices) + "\n";
  header +=
      "property float x\n"
      "property float y\n"
      "property float z\n"
      "property uchar red\n"
      "property uchar green\n"
      "property uchar blue\n"
      "property float deviation\n";
  header += "element face " + std::to_string(faces) + "\n";
  header +=
      "property list uchar int vertex_indices\n"
      "end_header\n";
  return header;
}

PlyMeshFile::PlyMeshFile(std::filesystem::path vertexScratch, std::filesystem::path faceScratch)
    : vertexScratch_(std::move(vertexScratch)), faceScratch_(std::move(faceScratch)) {
  openScratch(vertices_, vertexScratch_);
  openScratch(faces_, faceScratch_);
}

PlyMeshFile::~PlyMeshFile() {
  vertices_.close();
  faces_.close();
  std::error_code ignored;
  std::filesystem::remove(vertexScratch_, ignored);
  std::filesystem::remove(faceScratch_, ignored);
}

void PlyMeshFile::append(std::span<const map::MeshVertex> vertices,
                         std::span<const map::MeshFace> faces) {
  const std::size_t bytes =
      std::max(vertices.size() * kPlyVertexBytes, faces.size() * kPlyFaceBytes);
  if (buffer_.size() < bytes) buffer_.resize(bytes);
  char* out = buffer_.data();
  for (const map::MeshVertex& vertex : vertices) {
    out = putFloat(out, vertex.positionMm.x());
    out = putFloat(out, vertex.positionMm.y());
    out = putFloat(out, vertex.positionMm.z());
    *out++ = static_cast<char>(vertex.red);
    *out++ = static_cast<char>(vertex.green);
    *out++ = static_cast<char>(vertex.blue);
    out = putFloat(out, vertex.deviationMm);
  }
  vertices_.write(buffer_.data(), out - buffer_.data());
  out = buffer_.data();
  for (const map::MeshFace& face : faces) {
    *out++ = static_cast<char>(3);
    for (const std::int32_t index : face.vertices) out = putInt32(out, index);
  }
  faces_.write(buffer_.data(), out - buffer_.data());
  if (!vertices_ || !faces_) {
    throw std::runtime_error("cannot write the map scratch files " + vertexScratch_.string() +
                             ", " + faceScratch_.string() + " (disk full?)");
  }
  vertexCount_ += static_cast<std::int64_t>(vertices.size());
  faceCount_ += static_cast<std::int64_t>(faces.size());
}

void PlyMeshFile::write(const std::filesystem::path& path) {
  vertices_.flush();
  faces_.flush();
  if (!vertices_ || !faces_) throw std::runtime_error("cannot flush the map scratch files");
  const std::filesystem::path temporary = temporaryPathFor(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
    const std::string header = plyHeader(vertexCount_, faceCount_);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    // Copy exactly the records counted in the header (the scratch files hold just those).
    const auto copy = [&](const std::filesystem::path& scratch, std::int64_t bytes) {
      std::ifstream in(scratch, std::ios::binary);
      if (!in) throw std::runtime_error("cannot read the scratch file " + scratch.string());
      std::vector<char> chunk(1 << 20);
      while (bytes > 0) {
        const auto want = static_cast<std::streamsize>(
            std::min<std::int64_t>(bytes, static_cast<std::int64_t>(chunk.size())));
        in.read(chunk.data(), want);
        if (in.gcount() != want) {
          throw std::runtime_error("the scratch file " + scratch.string() + " is short");
        }
        out.write(chunk.data(), want);
        bytes -= want;
      }
    };
    copy(vertexScratch_, vertexCount_ * static_cast<std::int64_t>(kPlyVertexBytes));
    copy(faceScratch_, faceCount_ * static_cast<std::int64_t>(kPlyFaceBytes));
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + temporary.string() + " (disk full?)");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw std::runtime_error("cannot replace " + path.string() + ": " + error.message());
}

}  // namespace pipescan::report
