#include "mechanics_service/fe/dirichlet.hpp"

#include <cmath>
#include <stdexcept>

namespace angio::mechanics {

using geometry::Mat3;
using geometry::Vec3;

namespace {

// The axis a plane's normal lies along (to 1e-12), or −1 for a tilted plane.
int axis_of(const Vec3& n) {
  for (int a = 0; a < 3; ++a)
    if (std::abs(std::abs(n(a)) - 1) <= 1e-12) return a;
  return -1;
}

// An orthonormal basis of the span of `normals` (Gram–Schmidt; near-parallel ones dropped).
std::vector<Vec3> orthonormal_span(const std::vector<Vec3>& normals) {
  std::vector<Vec3> basis;
  for (Vec3 n : normals) {
    for (const Vec3& b : basis) n -= n.dot(b) * b;
    if (n.norm() > 1e-9) basis.push_back(n.normalized());
  }
  return basis;
}

// A rotation whose last columns are `normals` (orthonormal, 1 or 2 of them).
Mat3 frame_with_normals(const std::vector<Vec3>& normals) {
  std::vector<Vec3> columns;
  int least = 0;  // the axis least along the normals completes the basis most stably
  for (int a = 1; a < 3; ++a) {
    double ca = 0, cl = 0;
    for (const Vec3& n : normals) ca += std::abs(n(a)), cl += std::abs(n(least));
    if (ca < cl) least = a;
  }
  std::vector<Vec3> all = normals;
  all.push_back(Vec3::Unit(least));
  all.push_back(normals.size() == 1 ? normals[0].cross(Vec3::Unit(least)) : Vec3::Zero());
  const std::vector<Vec3> basis = orthonormal_span(all);  // normals first, then the tangents
  Mat3 q;
  const int r = int(normals.size());
  for (int k = 0; k < 3 - r; ++k) q.col(k) = basis[std::size_t(r + k)];
  for (int k = 0; k < r; ++k) q.col(3 - r + k) = basis[std::size_t(k)];
  return q;
}

}  // namespace

DirichletConstraints::DirichletConstraints(const geometry::HexMesh& mesh,
                                           const std::vector<FaceCondition>& faces,
                                           const std::vector<PrescribedDisplacement>& prescribed) {
  const std::size_t ndof = 3 * mesh.node_count();
  std::vector<bool> fixed(ndof, false);
  std::vector<std::vector<Vec3>> tilted(mesh.node_count());  // normals of tilted symmetry planes
  value_.assign(ndof, 0.0);
  for (const auto& fc : faces) {
    const geometry::FaceSet* set = mesh.find_face_set(fc.face_set);
    if (!set) throw std::invalid_argument("boundary: the mesh has no face set '" + fc.face_set + "'");
    if (fc.kind == FaceConstraint::free) continue;
    const auto plane = fc.kind == FaceConstraint::symmetry ? geometry::face_set_plane(mesh, *set) : std::nullopt;
    if (fc.kind == FaceConstraint::symmetry && !plane)
      throw std::invalid_argument("boundary: symmetry face set '" + fc.face_set + "' is not a plane");
    const int axis = plane ? axis_of(plane->normal) : -1;
    for (auto n : set->nodes) {
      if (n >= mesh.node_count()) throw std::invalid_argument("boundary: face set node out of range");
      if (fc.kind == FaceConstraint::fixed)
        for (int c = 0; c < 3; ++c) fixed[3 * n + c] = true;
      else if (axis >= 0)
        fixed[3 * n + axis] = true;
      else
        tilted[n].push_back(plane->normal);
    }
  }
  add_tilted_planes(mesh, tilted, fixed);
  // A value on a dof a symmetry or fixed face holds at 0, or two values on one dof, would be
  // one constraint silently winning over the other: refused.
  std::vector<bool> held_at_zero = fixed, valued(ndof, false);
  for (const auto& p : prescribed) {
    if (p.node >= mesh.node_count() || p.component < 0 || p.component > 2)
      throw std::invalid_argument("boundary: prescribed displacement on a missing node/component");
    if (rotated(p.node))
      throw std::invalid_argument("boundary: node " + std::to_string(p.node) +
                                  " lies on a tilted symmetry plane and is displaced by another face set");
    const std::size_t d = 3 * p.node + std::size_t(p.component);
    if ((held_at_zero[d] && p.value != 0) || (valued[d] && value_[d] != p.value))
      throw std::invalid_argument("boundary: node " + std::to_string(p.node) + " component " + std::to_string(p.component) +
                                  " is held at " + std::to_string(value_[d]) + " by one face set and displaced by " +
                                  std::to_string(p.value) + " by another");
    fixed[d] = valued[d] = true;
    value_[d] = p.value;
  }
  free_index_.assign(ndof, -1);
  for (std::size_t d = 0; d < ndof; ++d)
    if (!fixed[d]) {
      free_index_[d] = std::int64_t(free_dofs_.size());
      free_dofs_.push_back(std::uint32_t(d));
    }
}

// A node on tilted planes: the normals of those planes and of the axis components already held
// span r directions; r = 3 holds the node, else it gets a frame whose last r components are held.
void DirichletConstraints::add_tilted_planes(const geometry::HexMesh& mesh,
                                             const std::vector<std::vector<Vec3>>& normals,
                                             std::vector<bool>& fixed) {
  for (std::size_t n = 0; n < mesh.node_count(); ++n) {
    if (normals[n].empty() || (fixed[3 * n] && fixed[3 * n + 1] && fixed[3 * n + 2])) continue;
    std::vector<Vec3> all = normals[n];
    for (int c = 0; c < 3; ++c)
      if (fixed[3 * n + c]) all.push_back(Vec3::Unit(c));
    const std::vector<Vec3> span = orthonormal_span(all);
    if (span.size() < 3) {
      if (frame_of_.empty()) frame_of_.assign(mesh.node_count(), -1);
      frame_of_[n] = std::int64_t(frames_.size());
      frames_.push_back(frame_with_normals(span));
    }
    for (int c = 0; c < 3; ++c) fixed[3 * n + c] = c >= 3 - int(span.size());
  }
}

void DirichletConstraints::to_local(std::size_t node, double* v) const {
  if (!rotated(node)) return;
  const Vec3 l = frame(node).transpose() * Vec3(v[0], v[1], v[2]);
  v[0] = l(0), v[1] = l(1), v[2] = l(2);
}

void DirichletConstraints::to_global(std::size_t node, double* v) const {
  if (!rotated(node)) return;
  const Vec3 g = frame(node) * Vec3(v[0], v[1], v[2]);
  v[0] = g(0), v[1] = g(1), v[2] = g(2);
}

}  // namespace angio::mechanics
