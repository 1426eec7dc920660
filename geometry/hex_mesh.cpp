#include "geometry/hex_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace angio::geometry {

Hex8Coordinates HexMesh::element_coordinates(std::size_t e) const {
  Hex8Coordinates x;
  for (int a = 0; a < 8; ++a) x.row(a) = nodes[elements[e][a]].transpose();
  return x;
}

Hex8Coordinates HexMesh::element_coordinates(std::size_t e, const std::vector<double>& u) const {
  Hex8Coordinates x = element_coordinates(e);
  for (int a = 0; a < 8; ++a) {
    const std::size_t n = elements[e][a];
    x.row(a) += Eigen::RowVector3d(u[3 * n], u[3 * n + 1], u[3 * n + 2]);
  }
  return x;
}

const FaceSet* HexMesh::find_face_set(const std::string& name) const {
  for (const auto& f : face_sets)
    if (f.name == name) return &f;
  return nullptr;
}

HexMesh make_box_mesh(const Vec3& lo, const Vec3& hi, std::array<int, 3> n) {
  for (int d = 0; d < 3; ++d) {
    if (n[d] < 1) throw std::invalid_argument("make_box_mesh: divisions must be >= 1");
    if (!(hi(d) > lo(d))) throw std::invalid_argument("make_box_mesh: hi must exceed lo");
  }
  HexMesh m;
  m.divisions = n;
  const int px = n[0] + 1, py = n[1] + 1, pz = n[2] + 1;
  auto id = [&](int i, int j, int k) { return std::uint32_t(i + px * (j + py * k)); };
  m.nodes.reserve(std::size_t(px) * py * pz);
  for (int k = 0; k < pz; ++k)
    for (int j = 0; j < py; ++j)
      for (int i = 0; i < px; ++i) {
        // Exact end coordinates: the symmetry planes sit precisely on the configured values.
        auto coord = [&](int d, int s) { return s == n[d] ? hi(d) : lo(d) + (hi(d) - lo(d)) * s / n[d]; };
        m.nodes.emplace_back(coord(0, i), coord(1, j), coord(2, k));
      }
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        m.elements.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                              id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                              id(i, j + 1, k + 1)});

  // One face set per box side. A face's quad is ordered so that its right-hand normal points out.
  const char* names[3][2] = {{"x_min", "x_max"}, {"y_min", "y_max"}, {"z_min", "z_max"}};
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      FaceSet f;
      f.name = names[axis][side];
      f.normal_axis = axis;
      f.plane_coordinate = side ? hi(axis) : lo(axis);
      const int fixed = side ? n[axis] : 0;
      auto node = [&](int s1, int s2) {
        std::array<int, 3> ijk{};
        ijk[axis] = fixed; ijk[a1] = s1; ijk[a2] = s2;
        return id(ijk[0], ijk[1], ijk[2]);
      };
      for (int s2 = 0; s2 <= n[a2]; ++s2)
        for (int s1 = 0; s1 <= n[a1]; ++s1) f.nodes.push_back(node(s1, s2));
      std::sort(f.nodes.begin(), f.nodes.end());
      for (int s2 = 0; s2 < n[a2]; ++s2)
        for (int s1 = 0; s1 < n[a1]; ++s1) {
          // (a1, a2, axis) is a right-handed cycle: counter-clockwise in (a1, a2) points to +axis.
          std::array<std::uint32_t, 4> q{node(s1, s2), node(s1 + 1, s2), node(s1 + 1, s2 + 1),
                                         node(s1, s2 + 1)};
          if (!side) std::reverse(q.begin(), q.end());
          f.quads.push_back(q);
        }
      m.face_sets.push_back(std::move(f));
    }
  }
  return m;
}

std::array<int, 3> box_divisions(const HexMesh& mesh) {
  if (mesh.nodes.empty()) return {0, 0, 0};
  Vec3 lo = mesh.nodes.front(), hi = lo;
  for (const Vec3& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  std::array<int, 3> n{};
  std::size_t points = 1;
  for (int d = 0; d < 3; ++d) {
    std::vector<double> c;
    for (const Vec3& x : mesh.nodes) c.push_back(x[d]);
    std::sort(c.begin(), c.end());
    n[d] = static_cast<int>(std::unique(c.begin(), c.end()) - c.begin()) - 1;
    if (n[d] < 1) return {0, 0, 0};
    points *= static_cast<std::size_t>(n[d] + 1);
  }
  if (points != mesh.nodes.size()) return {0, 0, 0};  // not a tensor grid: no box to build
  const HexMesh box = make_box_mesh(lo, hi, n);
  if (box.nodes != mesh.nodes || box.elements != mesh.elements) return {0, 0, 0};
  return n;
}

const NodeSet* HexMesh::find_node_set(const std::string& name) const {
  for (const auto& s : node_sets)
    if (s.name == name) return &s;
  return nullptr;
}

std::optional<Plane> face_set_plane(const HexMesh& mesh, const FaceSet& set) {
  if (set.normal_axis >= 0 && set.normal_axis <= 2) {
    Plane p;
    p.normal(set.normal_axis) = 1;
    p.offset = set.plane_coordinate;
    return p;
  }
  if (set.nodes.empty() || set.quads.empty() || mesh.nodes.empty()) return std::nullopt;
  Vec3 n = Vec3::Zero(), lo = mesh.nodes.front(), hi = lo;
  for (const auto& q : set.quads)  // twice the quad's vector area, outward by right hand
    n += (mesh.nodes[q[2]] - mesh.nodes[q[0]]).cross(mesh.nodes[q[3]] - mesh.nodes[q[1]]);
  if (!(n.norm() > 0)) return std::nullopt;
  n.normalize();
  for (const Vec3& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double offset = n.dot(mesh.nodes[set.nodes.front()]), tol = 1e-9 * (hi - lo).norm();
  for (auto node : set.nodes)
    if (std::abs(n.dot(mesh.nodes[node]) - offset) > tol) return std::nullopt;
  return Plane{n, offset};
}

bool same_plane(const Plane& a, const Plane& b) {
  const double c = a.normal.dot(b.normal);
  return std::abs(c) > 1 - 1e-12 && std::abs(a.offset - c * b.offset) <= 1e-9 * (1 + std::abs(b.offset));
}

void validate(const HexMesh& mesh) {
  const std::size_t nn = mesh.nodes.size();
  for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
    for (auto n : mesh.elements[e])
      if (n >= nn)
        throw std::invalid_argument("mesh: element " + std::to_string(e) + " refers to node " +
                                    std::to_string(n) + " of " + std::to_string(nn));
    if (!(hex8_volume(mesh.element_coordinates(e)) > 0))
      throw std::invalid_argument("mesh: element " + std::to_string(e) + " has non-positive volume");
  }
  for (const auto& f : mesh.face_sets) {
    for (auto n : f.nodes)
      if (n >= nn) throw std::invalid_argument("mesh: face set '" + f.name + "' refers to missing node");
    for (const auto& q : f.quads)
      for (auto n : q)
        if (n >= nn) throw std::invalid_argument("mesh: face set '" + f.name + "' quad refers to missing node");
  }
}

}  // namespace angio::geometry
