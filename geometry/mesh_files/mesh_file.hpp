#pragma once
// Hex8 meshes from the files users bring: FEBio's .feb (format 2.5, whose mesh is in <Geometry>,
// and 3.0 / 4.0, in <Mesh>) and gmsh's .msh (format 4.1, ASCII). Each becomes the HexMesh both
// services share, with the file's named surfaces as face sets (FEBio <Surface> of quad4; gmsh
// physical surfaces of quadrangles), in the file's node and element order, so a box written by
// tools/box_mesh.py in angiocosim's own order gives the very mesh the built-in box gives.
//
// What the readers check, each failure a MeshFileError "FILE:LINE: what" (the line of the node,
// element or set; for gmsh the entity too) raised before any service starts:
//   - an element type other than hex8 (tetrahedra, wedges, hex20, ...), a surface of triangles
//   - a node or element id used twice, an element or face naming a missing node
//   - two nodes at the same place (|Δx| ≤ 1e-9 of the mesh extent: an unmerged mesh), a node no
//     element uses
//   - an inverted or degenerate element (det J ≤ 0 at one of its 2×2×2 Gauss points)
//   - a face-set quad that is not a boundary face of exactly one element
//   - a file without hex8 elements, an unsupported format version, malformed numbers
// Face-set quads are oriented outward (reversed where the file has them inward: FEBio and gmsh
// do not agree on a convention); a set whose nodes all lie on one plane x_axis = c gets that
// plane (normal_axis, plane_coordinate), as the box's faces have.
//
// Pure parsing: no sockets, no config. Tests: tests/geometry/mesh_file_test.cpp.
#include <stdexcept>
#include <string>

#include "geometry/hex_mesh.hpp"

namespace angio::geometry {

struct MeshFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// By extension: .feb or .msh (case-insensitive); anything else is a MeshFileError.
HexMesh read_mesh_file(const std::string& path);

HexMesh read_feb(const std::string& path);
HexMesh read_msh(const std::string& path);

}  // namespace angio::geometry
