#include "mechanics_service/service/mechanics_config.hpp"

#include <cmath>

#include "protocol/boundary_conditions.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/backend_properties.hpp"
#include "protocol/parameters.hpp"

namespace angio::mechanics {

namespace v1 = protocol::v1;
using protocol::ProtocolError;

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw ProtocolError(v1::INVALID_ARGUMENT, "mechanics." + field + ": " + why);
}
NeoHookeanParameters neo_hookean(const v1::NeoHookean& m) { return {m.youngs_modulus(), m.poisson_ratio()}; }

model::DensityScaleParameters density_scale(const v1::DensityScale& d) {
  return {d.c0(), d.c1(), d.c2(), d.reference_density(), d.mode() == v1::RELEASED_CODE};
}

LinearSolverKind linear_solver(v1::LinearSolver s) {
  switch (s) {
    case v1::CHOLMOD: return LinearSolverKind::cholmod;
    case v1::UMFPACK: return LinearSolverKind::umfpack;
    case v1::LDLT: return LinearSolverKind::ldlt;
    case v1::BICGSTAB: return LinearSolverKind::bicgstab;
    case v1::SPARSE_LU: return LinearSolverKind::sparse_lu;
    default: return LinearSolverKind::automatic;  // AUTO or unspecified
  }
}

ActiveStressParameters active_stress(const v1::ActiveStress& a) {
  ActiveStressParameters p;
  p.field.magnitude = a.magnitude();
  p.field.decay = a.decay();
  p.field.angular_exponent = a.angular_exponent();
  p.field.cutoff_radius = a.cutoff_radius();
  p.symmetry_images = a.symmetry_images();
  p.image_rule = a.symmetry_image_rule() == v1::TRANSLATION_UNFLIPPED ? SymmetryImageRule::TranslationUnflipped
                                                                     : SymmetryImageRule::Reflection;
  p.forward_fan = a.forward_fan();
  p.time_ramp = a.time_ramp();
  for (int i = 0; i < 4 && i < a.ramp_size(); ++i) p.ramp[i] = a.ramp(i);
  p.density_scale = density_scale(a.density_scale());
  return p;
}

SolverParameters solver(const v1::SolverSettings& s, const v1::FiniteStrainProperties& engine) {
  SolverParameters p;
  p.newton.max_iterations = int(s.max_newton_iterations());
  p.newton.residual_tolerance = s.residual_tolerance();
  p.newton.displacement_tolerance = s.displacement_tolerance();
  p.newton.energy_tolerance = s.energy_tolerance();
  p.newton.line_search = s.line_search();
  p.newton.max_cutbacks = int(s.max_cutbacks());
  p.threads = int(engine.threads());
  p.active_stress_tolerance = engine.active_stress_tolerance();
  p.linear_solver = linear_solver(engine.linear_solver());
  p.newton.krylov_forcing = engine.krylov_forcing();
  return p;
}

// The backend's engine knobs from their name/value pairs, by the declaration both sides share.
v1::FiniteStrainProperties engine_properties(const v1::MechanicsConfig& c) {
  auto declared = protocol::builtin_backend_properties(c.backend());
  if (!declared) bad("backend", "unknown backend '" + c.backend() + "' (finite_strain, small_strain, none)");
  const auto problems = protocol::read_backend_properties(c.backend_properties(), *declared, "mechanics.backend_properties");
  if (!problems.empty()) throw ProtocolError(v1::INVALID_ARGUMENT, problems.front().text());
  auto* finite_strain = dynamic_cast<v1::FiniteStrainProperties*>(declared.get());
  return finite_strain ? *finite_strain : protocol::with_defaults<v1::FiniteStrainProperties>();
}
}  // namespace

// Ranges and cross-field rules come from the annotations in messages.proto, checked by the same
// code the orchestrator runs on the YAML (protocol/parameters.hpp); this is only the mapping.
MechanicsParameters parameters_from_proto(const v1::MechanicsConfig& c) {
  protocol::require_valid_parameters(c, "mechanics");
  MechanicsParameters p;
  p.passive.matrix = neo_hookean(c.matrix());
  p.passive.vessel = neo_hookean(c.vessel());
  p.passive.fibres = {c.fibres().modulus(), c.fibres().exponent(), c.fibres().quadrature_points()};
  const auto& ve = c.viscoelastic();
  p.viscoelastic = {ve.enabled(), ve.relaxation_time(), ve.g0(), ve.g1(), ve.solve_time_step(),
                    ve.time_scheme() == v1::PHYSICAL};
  const v1::FiniteStrainProperties engine = engine_properties(c);
  p.active = active_stress(c.active_stress());
  p.active.field.far_field = !engine.active_stress_exact_sum();  // the field's other knobs keep its defaults
  p.active.field.far_field_reach = engine.active_stress_far_reach();
  p.solver = solver(c.solver(), engine);
  return p;
}

MechanicsSetup setup_from_proto(const v1::Init& init) {
  MechanicsSetup s;
  s.mesh = protocol::from_proto(init.mesh());
  protocol::check_boundary_conditions(init.boundary());
  for (const auto& bc : init.boundary()) {
    if (!s.mesh.find_face_set(bc.face_set()))
      throw ProtocolError(v1::INVALID_ARGUMENT, "boundary: the mesh has no face set '" + bc.face_set() + "'");
    FaceConstraint k;
    switch (bc.kind()) {
      case v1::FREE: k = FaceConstraint::free; break;
      case v1::SYMMETRY: k = FaceConstraint::symmetry; break;
      case v1::FIXED: k = FaceConstraint::fixed; break;
      case v1::DISPLACED:  // held at its displacement: every component prescribed (not "fixed" at 0)
        k = FaceConstraint::free;
        for (auto n : s.mesh.find_face_set(bc.face_set())->nodes)
          for (int c = 0; c < 3; ++c) s.prescribed.push_back({n, c, bc.displacement(c)});
        break;
      default:
        throw ProtocolError(v1::INVALID_ARGUMENT, "boundary: face set '" + bc.face_set() + "' has no kind");
    }
    s.faces.push_back({bc.face_set(), k});
  }
  for (const auto& sp : init.symmetry_planes()) {
    if (sp.normal_size() != 0) {  // a plane of any orientation: normal·x = offset
      const Vec3 n = sp.normal_size() == 3 ? Vec3(sp.normal(0), sp.normal(1), sp.normal(2)) : Vec3::Constant(NAN);
      if (!n.allFinite() || std::abs(n.norm() - 1) > 1e-9 || !std::isfinite(sp.offset()))
        throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: normal must be 3 finite values of a unit vector, offset finite");
      s.mirror_planes.push_back({-1, sp.offset(), n});
      continue;
    }
    if (sp.axis() > 2) throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: axis must be 0, 1 or 2");
    if (!std::isfinite(sp.coordinate()))
      throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: coordinate must be finite");
    s.mirror_planes.push_back({int(sp.axis()), sp.coordinate()});
  }
  if (s.mirror_planes.size() > 3) throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: at most 3");
  for (std::size_t i = 0; i < s.mirror_planes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (std::abs(s.mirror_planes[i].unit_normal().dot(s.mirror_planes[j].unit_normal())) > 1e-9)
        throw ProtocolError(v1::INVALID_ARGUMENT, "symmetry_planes: planes " + std::to_string(j) + " and " + std::to_string(i) +
                                                      " are not orthogonal (the images of planes at other angles are not summed)");
  return s;
}

}  // namespace angio::mechanics
