#pragma once
// What a mesh file says, before it is checked: nodes, hex8 elements and named quad sets with
// the file's own ids and the line each came from. assemble() turns it into a HexMesh or throws
// the MeshFileError naming the first problem (mesh_file.hpp lists them). Shared by the .feb and
// .msh readers, so both formats get the same checks and the same messages.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/hex_mesh.hpp"

namespace angio::geometry::mesh_files {

struct RawNode {
  std::uint64_t id;
  Vec3 x;
  int line;
};

struct RawElement {
  std::uint64_t id;
  std::array<std::uint64_t, 8> nodes;  // file node ids, VTK_HEXAHEDRON order
  int line;
};

struct RawQuad {
  std::array<std::uint64_t, 4> nodes;  // file node ids
  int line;
};

struct RawFaceSet {
  std::string name;
  int line;
  std::vector<RawQuad> quads;
};

struct RawNodeSet {
  std::string name;
  int line;
  std::vector<std::pair<std::uint64_t, int>> nodes;  // file node id, line
};

struct RawMesh {
  std::string path;  // for the messages
  std::vector<RawNode> nodes;
  std::vector<RawElement> elements;
  std::vector<RawFaceSet> face_sets;
  std::vector<RawNodeSet> node_sets;
};

// "PATH:LINE: what" (LINE omitted when 0).
[[noreturn]] void fail(const std::string& path, int line, const std::string& what);

HexMesh assemble(const RawMesh& raw);

}  // namespace angio::geometry::mesh_files
