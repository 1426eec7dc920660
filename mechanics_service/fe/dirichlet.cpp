#include "mechanics_service/fe/dirichlet.hpp"

#include <stdexcept>

namespace angio::mechanics {

DirichletConstraints::DirichletConstraints(const geometry::HexMesh& mesh,
                                           const std::vector<FaceCondition>& faces,
                                           const std::vector<PrescribedDisplacement>& prescribed) {
  const std::size_t ndof = 3 * mesh.node_count();
  std::vector<bool> fixed(ndof, false);
  value_.assign(ndof, 0.0);
  for (const auto& fc : faces) {
    const geometry::FaceSet* set = mesh.find_face_set(fc.face_set);
    if (!set) throw std::invalid_argument("boundary: the mesh has no face set '" + fc.face_set + "'");
    if (fc.kind == FaceConstraint::free) continue;
    if (fc.kind == FaceConstraint::symmetry && (set->normal_axis < 0 || set->normal_axis > 2))
      throw std::invalid_argument("boundary: symmetry face set '" + fc.face_set +
                                  "' is not an axis-aligned plane");
    for (auto n : set->nodes) {
      if (n >= mesh.node_count()) throw std::invalid_argument("boundary: face set node out of range");
      if (fc.kind == FaceConstraint::fixed)
        for (int c = 0; c < 3; ++c) fixed[3 * n + c] = true;
      else
        fixed[3 * n + set->normal_axis] = true;
    }
  }
  // A value on a dof a symmetry or fixed face holds at 0, or two values on one dof, would be
  // one constraint silently winning over the other: refused.
  std::vector<bool> held_at_zero = fixed, valued(ndof, false);
  for (const auto& p : prescribed) {
    if (p.node >= mesh.node_count() || p.component < 0 || p.component > 2)
      throw std::invalid_argument("boundary: prescribed displacement on a missing node/component");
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

}  // namespace angio::mechanics
