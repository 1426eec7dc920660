#pragma once
// The gel mesh both services share: node coordinates in the reference configuration, hex8
// connectivity (VTK order) and named boundary face sets. Plain data; the protocol's Mesh
// message converts to and from it one to one (protocol/mesh_codec.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/hex8.hpp"

namespace angio::geometry {

struct FaceSet {
  std::string name;
  std::vector<std::uint32_t> nodes;                 // sorted, unique
  std::vector<std::array<std::uint32_t, 4>> quads;  // boundary faces, outward by right hand
  int normal_axis = -1;                             // 0/1/2 for an axis-aligned plane
  double plane_coordinate = 0;
};

// Named nodes of a mesh file (FEBio <NodeSet>, gmsh physical points and curves): what probes
// read. Not part of the Mesh message: the services have no use for them.
struct NodeSet {
  std::string name;
  std::vector<std::uint32_t> nodes;  // sorted, unique
};

struct HexMesh {
  std::vector<Vec3> nodes;
  std::vector<std::array<std::uint32_t, 8>> elements;
  std::vector<FaceSet> face_sets;
  std::vector<NodeSet> node_sets;
  std::array<int, 3> divisions{0, 0, 0};  // structured meshes only

  std::size_t node_count() const { return nodes.size(); }
  std::size_t element_count() const { return elements.size(); }
  // Corner coordinates of element e, optionally displaced by u (3 per node, node-major).
  Hex8Coordinates element_coordinates(std::size_t e) const;
  Hex8Coordinates element_coordinates(std::size_t e, const std::vector<double>& u) const;
  const FaceSet* find_face_set(const std::string& name) const;
  const NodeSet* find_node_set(const std::string& name) const;
};

// A structured box [lo, hi] with n = (nx, ny, nz) divisions. Node (i, j, k) has id
// i + (nx+1)(j + (ny+1) k). Face sets "x_min", "x_max", "y_min", "y_max", "z_min", "z_max".
HexMesh make_box_mesh(const Vec3& lo, const Vec3& hi, std::array<int, 3> divisions);

// The divisions of `mesh` if it is exactly make_box_mesh(lo, hi, n) of its bounding box (same
// nodes bit for bit, in the same order, and the same elements; face sets not compared), else
// {0, 0, 0}. Lets a box read from a file carry the divisions the built-in box carries.
std::array<int, 3> box_divisions(const HexMesh& mesh);

// A plane n·x = offset, n a unit vector.
struct Plane {
  Vec3 normal = Vec3::Zero();
  double offset = 0;
};

// The plane a face set lies in: its axis plane (normal_axis: n = that unit axis, offset = the
// plane coordinate) or, for any other orientation, the plane through its nodes with n the mean of
// its quads' outward normals, when every node is within 1e-9 of the mesh's extent of it. nullopt
// for a curved or an empty set. What symmetry constraints and mirror images of any orientation
// are built from.
std::optional<Plane> face_set_plane(const HexMesh& mesh, const FaceSet& set);
// The same plane (either normal's sense), to 1e-12 in angle and 1e-9 relative in offset.
bool same_plane(const Plane& a, const Plane& b);

// Throws std::invalid_argument naming the first problem: node ids out of range, a face set
// referring to missing nodes, an element with non-positive volume.
void validate(const HexMesh& mesh);

}  // namespace angio::geometry
