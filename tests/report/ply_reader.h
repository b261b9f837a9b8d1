#pragma once

// An independent reader of binary little-endian PLY files, written from the PLY specification
// (Greg Turk, "The PLY Polygon File Format"), for checking map.ply in tests. It checks every
// rule a standard reader (CloudCompare, MeshLab, Open3D) relies on and throws on a violation.

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pipescan::testing {

struct PlyVertex {
  float x, y, z;
  std::uint8_t red, green, blue;
  float deviation;
};

struct PlyMesh {
  std::vector<PlyVertex> vertices;
  std::vector<std::array<std::int32_t, 3>> faces;
  std::vector<std::string> headerLines;
};

inline std::uint32_t littleEndian32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

inline float littleEndianFloat(const unsigned char* p) {
  const std::uint32_t bits = littleEndian32(p);
  float value;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

inline PlyMesh readPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw std::runtime_error("cannot read " + path);
  // Header: ASCII lines ending in '\n', up to and including "end_header\n".
  PlyMesh mesh;
  std::size_t offset = 0;
  while (true) {
    std::size_t end = offset;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    if (end >= bytes.size()) throw std::runtime_error("no end_header");
    mesh.headerLines.emplace_back(reinterpret_cast<const char*>(bytes.data() + offset),
                                  end - offset);
    offset = end + 1;
    if (mesh.headerLines.back() == "end_header") break;
  }
  const auto& lines = mesh.headerLines;
  if (lines.front() != "ply") throw std::runtime_error("first line is not 'ply'");
  if (lines[1] != "format binary_little_endian 1.0")
    throw std::runtime_error("format: " + lines[1]);
  // Elements in order with their properties; comments are allowed anywhere.
  std::vector<std::string> order;
  std::vector<long long> counts;
  std::vector<std::vector<std::string>> properties;
  for (std::size_t i = 2; i + 1 < lines.size(); ++i) {
    std::istringstream words(lines[i]);
    std::string keyword;
    words >> keyword;
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "element") {
      std::string name;
      long long count = -1;
      words >> name >> count;
      if (name.empty() || count < 0) throw std::runtime_error("bad element line: " + lines[i]);
      order.push_back(name);
      counts.push_back(count);
      properties.emplace_back();
    } else if (keyword == "property") {
      if (order.empty()) throw std::runtime_error("property before any element");
      std::string rest;
      std::getline(words, rest);
      properties.back().push_back(rest.substr(rest.find_first_not_of(' ')));
    } else {
      throw std::runtime_error("unknown header keyword: " + lines[i]);
    }
  }
  const std::vector<std::string> vertexProperties = {
      "float x", "float y", "float z", "uchar red", "uchar green", "uchar blue", "float deviation"};
  if (order != std::vector<std::string>{"vertex", "face"}) throw std::runtime_error("elements");
  if (properties[0] != vertexProperties) throw std::runtime_error("vertex properties");
  if (properties[1] != std::vector<std::string>{"list uchar int vertex_indices"}) {
    throw std::runtime_error("face properties");
  }
  // Body: vertices of 3 x 4 + 3 + 4 bytes, then faces, each a uchar count and that many ints.
  const long long vertexCount = counts[0];
  const long long faceCount = counts[1];
  const std::size_t vertexBytes = 19;
  if (bytes.size() < offset + static_cast<std::size_t>(vertexCount) * vertexBytes) {
    throw std::runtime_error("file shorter than its vertices");
  }
  for (long long v = 0; v < vertexCount; ++v) {
    const unsigned char* p = bytes.data() + offset;
    PlyVertex vertex{};
    vertex.x = littleEndianFloat(p);
    vertex.y = littleEndianFloat(p + 4);
    vertex.z = littleEndianFloat(p + 8);
    vertex.red = p[12];
    vertex.green = p[13];
    vertex.blue = p[14];
    vertex.deviation = littleEndianFloat(p + 15);
    mesh.vertices.push_back(vertex);
    offset += vertexBytes;
  }
  for (long long f = 0; f < faceCount; ++f) {
    if (offset + 1 > bytes.size()) throw std::runtime_error("file shorter than its faces");
    const unsigned count = bytes[offset];
    if (count != 3) throw std::runtime_error("a face with " + std::to_string(count) + " vertices");
    if (offset + 1 + 12 > bytes.size()) throw std::runtime_error("file shorter than its faces");
    std::array<std::int32_t, 3> face{};
    for (int k = 0; k < 3; ++k) {
      face[static_cast<std::size_t>(k)] =
          static_cast<std::int32_t>(littleEndian32(bytes.data() + offset + 1 + 4 * k));
      if (face[static_cast<std::size_t>(k)] < 0 ||
          face[static_cast<std::size_t>(k)] >= vertexCount) {
        throw std::runtime_error("face index out of range");
      }
    }
    mesh.faces.push_back(face);
    offset += 13;
  }
  if (offset != bytes.size()) {
    throw std::runtime_error("file is " + std::to_string(bytes.size() - offset) +
                             " bytes longer than its header says");
  }
  return mesh;
}

}  // namespace pipescan::testing
