#include "mechanics_service/backend/no_mechanics_backend.hpp"

#include <stdexcept>

namespace angio::mechanics {

void NoMechanicsBackend::initialise(const MechanicsSetup& setup, const MechanicsParameters&) {
  geometry::validate(setup.mesh);
  nodes_ = setup.mesh.node_count();
  elements_ = setup.mesh.element_count();
}

MechanicsResult NoMechanicsBackend::solve(const MechanicsLoads& loads, double) {
  if (!loads.phi.empty() && loads.phi.size() != elements_)
    throw std::invalid_argument("mechanics: φ needs one value per element");
  if (!loads.density.empty() && loads.density.size() != nodes_)
    throw std::invalid_argument("mechanics: density needs one value per node");
  MechanicsResult r;
  r.displacement_increment.assign(3 * nodes_, 0.0);
  r.displacement.assign(3 * nodes_, 0.0);
  r.deformation_gradient.assign(9 * nodes_, 0.0);
  for (std::size_t n = 0; n < nodes_; ++n)
    for (int i = 0; i < 3; ++i) r.deformation_gradient[9 * n + 4 * i] = 1.0;
  r.jacobian.assign(nodes_, 1.0);
  r.element_active_stress.assign(elements_, 0.0);
  r.element_jacobian.assign(elements_, 1.0);
  if (loads.include_stress) r.element_cauchy_stress.assign(9 * elements_, 0.0);
  r.report.converged = true;
  r.report.linear_solver = "none";
  r.report.message = "no mechanics (growth-only backend)";
  r.report.sprouts = std::uint32_t(loads.sprouts.size());
  return r;
}

}  // namespace angio::mechanics
