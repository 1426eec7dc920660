#include "geometry/mesh_files/raw_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "geometry/mesh_files/mesh_file.hpp"

namespace angio::geometry::mesh_files {

void fail(const std::string& path, int line, const std::string& what) {
  throw MeshFileError(path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

namespace {

// The six faces of a VTK hexahedron, each ordered so that its right-hand normal points out of
// the element: (b − a) × (d − a) is outward for the corners (a, b, c, d).
constexpr std::array<std::array<int, 4>, 6> kOutwardFaces{{
    {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}};

using FaceKey = std::array<std::uint32_t, 4>;  // sorted node indices

FaceKey key_of(std::array<std::uint32_t, 4> q) {
  std::sort(q.begin(), q.end());
  return q;
}

struct Indexed {
  const RawMesh& raw;
  std::unordered_map<std::uint64_t, std::uint32_t> node_index;  // file id -> position

  std::uint32_t node(std::uint64_t id, int line, const std::string& what) const {
    const auto it = node_index.find(id);
    if (it == node_index.end()) fail(raw.path, line, what + " names node " + std::to_string(id) + ", which the file does not define");
    return it->second;
  }
};

Indexed index_nodes(const RawMesh& raw, HexMesh& mesh) {
  Indexed ix{raw, {}};
  for (const RawNode& n : raw.nodes) {
    if (!n.x.allFinite()) fail(raw.path, n.line, "node " + std::to_string(n.id) + " has a non-finite coordinate");
    if (!ix.node_index.emplace(n.id, static_cast<std::uint32_t>(mesh.nodes.size())).second)
      fail(raw.path, n.line, "node id " + std::to_string(n.id) + " is defined twice");
    mesh.nodes.push_back(n.x);
  }
  return ix;
}

double extent(const HexMesh& mesh) {
  Vec3 lo = mesh.nodes.front(), hi = lo;
  for (const Vec3& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  return (hi - lo).maxCoeff();
}

// Two nodes closer than tol: sorted by their coordinates on a grid of cell tol, neighbours in
// that order share a cell (an unmerged mesh puts its copies at the very same place).
void check_duplicate_positions(const RawMesh& raw, const HexMesh& mesh, double tol) {
  std::vector<std::uint32_t> order(mesh.nodes.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  auto cell = [&](std::uint32_t i) {
    const Vec3& x = mesh.nodes[i];
    return std::array<double, 3>{std::floor(x[0] / tol), std::floor(x[1] / tol), std::floor(x[2] / tol)};
  };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return cell(a) < cell(b) || (cell(a) == cell(b) && a < b); });
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::uint32_t a = order[k - 1], b = order[k];
    if (cell(a) == cell(b) && (mesh.nodes[a] - mesh.nodes[b]).norm() <= tol)
      fail(raw.path, raw.nodes[b].line, "node " + std::to_string(raw.nodes[b].id) + " is at the place of node " +
                                            std::to_string(raw.nodes[a].id) + " (line " + std::to_string(raw.nodes[a].line) +
                                            "): duplicate nodes; merge them in the mesher");
  }
}

void add_elements(const RawMesh& raw, const Indexed& ix, HexMesh& mesh) {
  std::unordered_map<std::uint64_t, int> seen;
  std::vector<bool> used(mesh.nodes.size(), false);
  for (const RawElement& e : raw.elements) {
    if (!seen.emplace(e.id, e.line).second) fail(raw.path, e.line, "element id " + std::to_string(e.id) + " is defined twice");
    std::array<std::uint32_t, 8> conn{};
    for (int a = 0; a < 8; ++a) {
      conn[a] = ix.node(e.nodes[a], e.line, "element " + std::to_string(e.id));
      used[conn[a]] = true;
    }
    mesh.elements.push_back(conn);
    const Hex8Coordinates x = mesh.element_coordinates(mesh.elements.size() - 1);
    for (const QuadraturePoint& q : hex_gauss_rule(2))
      if (!(hex8_jacobian(x, q.xi).determinant() > 0))
        fail(raw.path, e.line, "element " + std::to_string(e.id) +
                                   " is inverted or degenerate (det J <= 0 at a Gauss point): check its node order "
                                   "(VTK/FEBio/gmsh hex8: 4 bottom corners counter-clockwise seen from above, then the 4 above them)");
  }
  for (std::size_t n = 0; n < used.size(); ++n)
    if (!used[n]) fail(raw.path, raw.nodes[n].line, "node " + std::to_string(raw.nodes[n].id) + " belongs to no element");
}

struct BoundaryFace {
  std::array<std::uint32_t, 4> outward;
  int elements = 0;
};

std::map<FaceKey, BoundaryFace> element_faces(const HexMesh& mesh) {
  std::map<FaceKey, BoundaryFace> faces;
  for (const auto& conn : mesh.elements)
    for (const auto& f : kOutwardFaces) {
      const std::array<std::uint32_t, 4> q{conn[f[0]], conn[f[1]], conn[f[2]], conn[f[3]]};
      BoundaryFace& b = faces[key_of(q)];
      b.outward = q;
      ++b.elements;
    }
  return faces;
}

// The quad as given when its cyclic order is the outward one, else the same corners reversed
// (first corner kept).
std::array<std::uint32_t, 4> oriented(const std::array<std::uint32_t, 4>& q, const std::array<std::uint32_t, 4>& out) {
  const int p = static_cast<int>(std::find(out.begin(), out.end(), q[0]) - out.begin());
  if (q[1] == out[(p + 1) % 4]) return q;
  return {q[0], q[3], q[2], q[1]};
}

void set_plane(FaceSet& f, const HexMesh& mesh, double tol) {
  for (int axis = 0; axis < 3; ++axis) {
    const double c = mesh.nodes[f.nodes.front()][axis];
    const bool flat = std::all_of(f.nodes.begin(), f.nodes.end(),
                                  [&](std::uint32_t n) { return std::abs(mesh.nodes[n][axis] - c) <= tol; });
    if (flat) {
      f.normal_axis = axis;
      f.plane_coordinate = c;
      return;
    }
  }
}

void add_face_sets(const RawMesh& raw, const Indexed& ix, HexMesh& mesh, double tol) {
  const auto faces = element_faces(mesh);
  for (const RawFaceSet& rs : raw.face_sets) {
    if (mesh.find_face_set(rs.name)) fail(raw.path, rs.line, "face set '" + rs.name + "' is defined twice");
    if (rs.quads.empty()) fail(raw.path, rs.line, "face set '" + rs.name + "' has no faces");
    FaceSet f;
    f.name = rs.name;
    for (const RawQuad& rq : rs.quads) {
      std::array<std::uint32_t, 4> q{};
      for (int a = 0; a < 4; ++a) q[a] = ix.node(rq.nodes[a], rq.line, "a face of '" + rs.name + "'");
      const auto it = faces.find(key_of(q));
      if (it == faces.end() || it->second.elements != 1)
        fail(raw.path, rq.line, "a face of '" + rs.name + "' is " +
                                    (it == faces.end() ? "not a face of any element" : "inside the mesh (shared by two elements)") +
                                    ": a boundary set must be made of element faces on the mesh's surface");
      f.quads.push_back(oriented(q, it->second.outward));
      f.nodes.insert(f.nodes.end(), q.begin(), q.end());
    }
    std::sort(f.nodes.begin(), f.nodes.end());
    f.nodes.erase(std::unique(f.nodes.begin(), f.nodes.end()), f.nodes.end());
    set_plane(f, mesh, tol);
    mesh.face_sets.push_back(std::move(f));
  }
}

// Node sets: every id a node of the file; a name no face set or other node set has (a probe names
// either by it).
void add_node_sets(const RawMesh& raw, const Indexed& ix, HexMesh& mesh) {
  for (const RawNodeSet& rs : raw.node_sets) {
    if (mesh.find_face_set(rs.name) || mesh.find_node_set(rs.name))
      fail(raw.path, rs.line, "node set '" + rs.name + "': a face set or node set has this name already");
    if (rs.nodes.empty()) fail(raw.path, rs.line, "node set '" + rs.name + "' has no nodes");
    NodeSet s{rs.name, {}};
    for (const auto& [id, line] : rs.nodes) s.nodes.push_back(ix.node(id, line, "node set '" + rs.name + "'"));
    std::sort(s.nodes.begin(), s.nodes.end());
    s.nodes.erase(std::unique(s.nodes.begin(), s.nodes.end()), s.nodes.end());
    mesh.node_sets.push_back(std::move(s));
  }
}

}  // namespace

HexMesh assemble(const RawMesh& raw) {
  if (raw.elements.empty()) fail(raw.path, 0, "no hex8 elements");
  HexMesh mesh;
  const Indexed ix = index_nodes(raw, mesh);
  const double tol = 1e-9 * std::max(extent(mesh), 1e-300);
  check_duplicate_positions(raw, mesh, tol);  // first: coincident nodes also make elements degenerate
  add_elements(raw, ix, mesh);
  add_face_sets(raw, ix, mesh, tol);
  add_node_sets(raw, ix, mesh);
  mesh.divisions = box_divisions(mesh);
  return mesh;
}

}  // namespace angio::geometry::mesh_files
