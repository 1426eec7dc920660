#include "mechanics_service/service/mechanics_config.hpp"

#include <cmath>

#include "protocol/mesh_codec.hpp"

namespace angio::mechanics {

namespace v1 = protocol::v1;
using protocol::ProtocolError;

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw ProtocolError(v1::INVALID_ARGUMENT, "mechanics." + field + ": " + why);
}
void positive(const std::string& field, double v) {
  if (!(v > 0) || !std::isfinite(v)) bad(field, "must be > 0");
}
void non_negative(const std::string& field, double v) {
  if (!(v >= 0) || !std::isfinite(v)) bad(field, "must be >= 0");
}
NeoHookeanParameters neo_hookean(const std::string& field, const v1::NeoHookean& m) {
  positive(field + ".youngs_modulus", m.youngs_modulus());
  if (!(m.poisson_ratio() >= 0 && m.poisson_ratio() < 0.5)) bad(field + ".poisson_ratio", "must be in [0, 0.5)");
  return {m.youngs_modulus(), m.poisson_ratio()};
}
}  // namespace

MechanicsParameters parameters_from_proto(const v1::MechanicsConfig& c) {
  MechanicsParameters p;
  p.passive.matrix = neo_hookean("matrix", c.matrix());
  p.passive.vessel = neo_hookean("vessel", c.vessel());
  non_negative("fibres.modulus", c.fibres().modulus());
  if (c.fibres().modulus() > 0 && !(c.fibres().exponent() >= 2)) bad("fibres.exponent", "β must be >= 2");
  p.passive.fibres = {c.fibres().modulus(), c.fibres().exponent(), c.fibres().quadrature_points()};
  if (c.fibres().modulus() > 0) {
    try {
      (void)UnitSphereRule::with_size(c.fibres().quadrature_points());
    } catch (const std::invalid_argument& e) {
      bad("fibres.quadrature_points", e.what());
    }
  }
  const auto& ve = c.viscoelastic();
  p.viscoelastic = {ve.enabled(), ve.relaxation_time(), ve.g0(), ve.g1()};
  if (ve.enabled()) {
    positive("viscoelastic.relaxation_time", ve.relaxation_time());
    positive("viscoelastic.solve_time_step", ve.solve_time_step());
    non_negative("viscoelastic.g0", ve.g0());
    non_negative("viscoelastic.g1", ve.g1());
    if (!(ve.g0() + ve.g1() > 0)) bad("viscoelastic", "g0 + g1 must be > 0");
  }
  const auto& a = c.active_stress();
  non_negative("active_stress.magnitude", a.magnitude());
  non_negative("active_stress.decay", a.decay());
  non_negative("active_stress.angular_exponent", a.angular_exponent());
  non_negative("active_stress.cutoff_radius", a.cutoff_radius());
  p.active.field.magnitude = a.magnitude();
  p.active.field.decay = a.decay();
  p.active.field.angular_exponent = a.angular_exponent();
  p.active.field.cutoff_radius = a.cutoff_radius();
  p.active.field.far_field = !a.exact_sum();  // the field's other knobs keep SproutStressField's defaults
  p.active.symmetry_images = a.symmetry_images();
  p.active.time_ramp = a.time_ramp();
  if (a.time_ramp()) {
    if (a.ramp_size() != 4) bad("active_stress.ramp", "needs 4 values r0 r1 r2 r3");
    for (int i = 0; i < 4; ++i) p.active.ramp[i] = a.ramp(i);
    positive("active_stress.ramp[3]", a.ramp(3));
  }
  const auto& d = a.density_scale();
  p.active.density_scale.c0 = d.c0();
  p.active.density_scale.c1 = d.c1();
  p.active.density_scale.c2 = d.c2();
  p.active.density_scale.reference_density = d.reference_density();
  p.active.density_scale.released_code = d.mode() == v1::RELEASED_CODE;
  positive("active_stress.density_scale.reference_density", d.reference_density());
  if (!(model::density_factor(d.reference_density(), p.active.density_scale) > 0))
    bad("active_stress.density_scale", "f(ρ_ref) must be > 0");
  const auto& s = c.solver();
  if (s.max_newton_iterations() < 1) bad("solver.max_newton_iterations", "must be >= 1");
  positive("solver.residual_tolerance", s.residual_tolerance());
  positive("solver.displacement_tolerance", s.displacement_tolerance());
  p.solver.newton.max_iterations = int(s.max_newton_iterations());
  p.solver.newton.residual_tolerance = s.residual_tolerance();
  p.solver.newton.displacement_tolerance = s.displacement_tolerance();
  p.solver.newton.line_search = s.line_search();
  if (s.max_cutbacks() > 30) bad("solver.max_cutbacks", "must be <= 30");
  p.solver.newton.max_cutbacks = int(s.max_cutbacks());
  p.solver.threads = int(s.threads());
  non_negative("solver.active_stress_tolerance", s.active_stress_tolerance());
  p.solver.active_stress_tolerance = s.active_stress_tolerance();
  switch (s.linear_solver()) {
    case v1::LINEAR_SOLVER_UNSPECIFIED:
    case v1::AUTO: p.solver.linear_solver = LinearSolverKind::automatic; break;
    case v1::CHOLMOD: p.solver.linear_solver = LinearSolverKind::cholmod; break;
    case v1::UMFPACK: p.solver.linear_solver = LinearSolverKind::umfpack; break;
    case v1::LDLT: p.solver.linear_solver = LinearSolverKind::ldlt; break;
    default: bad("solver.linear_solver", "unknown value");
  }
  const std::string& backend = c.backend();
  if (!backend.empty() && backend != "finite_strain" && backend != "small_strain" && backend != "none")
    bad("backend", "unknown backend '" + backend + "' (finite_strain, small_strain, none)");
  return p;
}

MechanicsSetup setup_from_proto(const v1::Init& init) {
  MechanicsSetup s;
  s.mesh = protocol::from_proto(init.mesh());
  for (const auto& bc : init.boundary()) {
    if (!s.mesh.find_face_set(bc.face_set()))
      throw ProtocolError(v1::INVALID_ARGUMENT, "boundary: the mesh has no face set '" + bc.face_set() + "'");
    FaceConstraint k;
    switch (bc.kind()) {
      case v1::FREE: k = FaceConstraint::free; break;
      case v1::SYMMETRY: k = FaceConstraint::symmetry; break;
      case v1::FIXED: k = FaceConstraint::fixed; break;
      default:
        throw ProtocolError(v1::INVALID_ARGUMENT, "boundary: face set '" + bc.face_set() + "' has no kind");
    }
    s.faces.push_back({bc.face_set(), k});
  }
  for (const auto& sp : init.symmetry_planes()) {
    if (sp.axis() > 2) throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: axis must be 0, 1 or 2");
    if (!std::isfinite(sp.coordinate()))
      throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: coordinate must be finite");
    s.mirror_planes.push_back({int(sp.axis()), sp.coordinate()});
  }
  if (s.mirror_planes.size() > 3) throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: at most 3");
  return s;
}

}  // namespace angio::mechanics
