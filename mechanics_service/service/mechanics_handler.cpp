#include "mechanics_service/service/mechanics_handler.hpp"

#include <cmath>

#include "mechanics_service/service/mechanics_config.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/reply_checks.hpp"
#include "protocol/resource_limits.hpp"

namespace angio::mechanics {

namespace v1 = protocol::v1;
using protocol::ProtocolError;

MechanicsHandler::MechanicsHandler(ActiveStressFactory factory) : factory_(std::move(factory)) {}

void to_proto(const SolverReport& r, v1::SolverReport& out) {
  out.set_converged(r.converged);
  out.set_roundoff_converged(r.roundoff_converged);
  out.set_exact_active_stress_fallback(r.exact_active_stress_fallback);
  out.set_newton_iterations(std::uint32_t(r.newton_iterations));
  out.set_cutbacks(std::uint32_t(r.cutbacks));
  for (double v : r.residual_norms) out.add_residual_norms(v);
  for (double v : r.displacement_norms) out.add_displacement_norms(v);
  for (double v : r.energy_norms) out.add_energy_norms(v);
  out.set_linear_solver(r.linear_solver);
  out.set_min_jacobian(r.min_jacobian);
  out.set_min_jacobian_element(r.min_jacobian_element);
  out.set_message(r.message);
  out.set_sprouts(r.sprouts);
  out.set_sprout_pairs_evaluated(r.sprout_pairs);
  out.set_field_evaluations(std::uint32_t(r.field_evaluations));
  out.set_gradient_evaluations(std::uint32_t(r.gradient_evaluations));
  out.set_active_stress_linearisation_error(r.active_stress_linearisation_error);
}

void MechanicsHandler::require_initialised() const {
  if (!backend_) throw ProtocolError(v1::NOT_INITIALISED, "mechanics: Init first");
}

v1::Envelope MechanicsHandler::handle(const v1::Envelope& request) {
  try {
    switch (request.body_case()) {
      case v1::Envelope::kInit: return init(request.init());
      case v1::Envelope::kMechanicsSolve: return solve(request.mechanics_solve(), request.step());
      case v1::Envelope::kCheckpoint: return checkpoint();
      case v1::Envelope::kRestore: return restore(request.restore());
      case v1::Envelope::kShutdown: {
        v1::Envelope reply;
        reply.mutable_shutdown_reply();
        return reply;
      }
      default:
        throw ProtocolError(v1::UNEXPECTED_MESSAGE,
                            "mechanics: does not take '" + protocol::body_kind(request) + "'");
    }
  } catch (const std::invalid_argument& e) {
    throw ProtocolError(v1::INVALID_ARGUMENT, e.what());
  }
}

v1::Envelope MechanicsHandler::init(const v1::Init& in) {
  // A valid Init is a new run (the last one's orchestrator may have died without a Shutdown); a
  // refused one changes nothing, so the session the host keeps goes on as it was.
  if (!in.has_mechanics())
    throw ProtocolError(v1::INVALID_ARGUMENT, "init: the mechanics service needs the mechanics section");
  const MechanicsParameters p = parameters_from_proto(in.mechanics());
  const MechanicsSetup s = setup_from_proto(in);
  auto backend = make_backend(in.mechanics().backend(), factory_);
  backend->initialise(s, p);
  backend_ = std::move(backend);
  step_ = 0;
  nodes_ = s.mesh.node_count();
  elements_ = s.mesh.element_count();
  dt_ = p.viscoelastic.enabled ? p.viscoelastic.solve_time_step : 1.0;
  physical_time_ = p.viscoelastic.enabled && p.viscoelastic.physical_time;
  // A linearised (small-strain) step iterates nothing: its residual has no tolerance to meet.
  residual_tolerance_ = backend_->name() == "small_strain" ? 0.0 : p.solver.newton.residual_tolerance;
  v1::Envelope reply;
  auto* r = reply.mutable_init_reply();
  r->set_service_name("angio-mechanics");
  r->set_service_version("0.1.0");
  r->set_backend(backend_->name());
  for (const char* c : {"finite_strain", "small_strain", "none", "checkpoint", "symmetry_images",
                        "viscoelastic", "fibre_distribution", "mixture"})
    r->add_capabilities(c);
  r->set_node_count(std::uint32_t(nodes_));
  r->set_element_count(std::uint32_t(elements_));
  return reply;
}

v1::Envelope MechanicsHandler::solve(const v1::MechanicsSolve& in, std::uint32_t step) {
  require_initialised();
  MechanicsLoads l;
  l.time_days = in.time();
  const auto& sp = in.sprouts();
  if (sp.positions_size() % 3 != 0) throw ProtocolError(v1::INVALID_ARGUMENT, "sprouts.positions: 3 per sprout");
  const std::size_t ns = std::size_t(sp.positions_size()) / 3;
  if (ns > protocol::kMaxSprouts)
    throw ProtocolError(v1::INVALID_ARGUMENT, "sprouts: " + std::to_string(ns) + " in one solve, over the limit of " +
                                                  std::to_string(protocol::kMaxSprouts) + " (protocol/resource_limits.hpp)");
  protocol::require_size("sprouts.directions", sp.directions_size(), ns, 3);
  l.sprouts.resize(ns);
  for (std::size_t i = 0; i < ns; ++i)
    for (int d = 0; d < 3; ++d) {
      l.sprouts[i].position(d) = sp.positions(int(3 * i + d));
      l.sprouts[i].direction(d) = sp.directions(int(3 * i + d));
    }
  if (in.phi_size() > 0) protocol::require_size("phi", in.phi_size(), elements_, 1);
  if (in.density_size() > 0) protocol::require_size("density", in.density_size(), nodes_, 1);
  l.phi.assign(in.phi().begin(), in.phi().end());
  l.density.assign(in.density().begin(), in.density().end());
  l.include_stress = in.include_stress();
  if (!(in.time_step() >= 0) || !std::isfinite(in.time_step()))
    throw ProtocolError(v1::INVALID_ARGUMENT, "time_step: must be a finite number of days >= 0");
  // The physical scheme integrates the Maxwell law over the growth time the solve covers, so more
  // solves per step refine the same history instead of adding strain (docs/mechanics.md).
  const double dt = physical_time_ ? in.time_step() * kSecondsPerDay : dt_;
  const MechanicsResult r = backend_->solve(l, dt);
  if (!r.report.converged) {
    const v1::ErrorCode code = r.report.inverted ? v1::ELEMENT_INVERTED : v1::SOLVE_FAILED;
    std::string reason = r.report.inverted
                             ? "element " + std::to_string(r.report.min_jacobian_element) + " inverted (J <= 0): "
                             : "mechanics solve did not converge: ";
    v1::Envelope e = protocol::make_error(code, reason + r.report.message);
    to_proto(r.report, *e.mutable_error()->mutable_report());
    return e;
  }
  step_ = step;
  v1::Envelope reply;
  auto* m = reply.mutable_mechanics_reply();
  auto* k = m->mutable_kinematics();
  k->mutable_displacement_increment()->Add(r.displacement_increment.begin(), r.displacement_increment.end());
  k->mutable_displacement()->Add(r.displacement.begin(), r.displacement.end());
  k->mutable_deformation_gradient()->Add(r.deformation_gradient.begin(), r.deformation_gradient.end());
  k->mutable_jacobian()->Add(r.jacobian.begin(), r.jacobian.end());
  to_proto(r.report, *m->mutable_report());
  m->mutable_active_stress_magnitude()->Add(r.element_active_stress.begin(), r.element_active_stress.end());
  m->mutable_element_jacobian()->Add(r.element_jacobian.begin(), r.element_jacobian.end());
  m->mutable_element_cauchy_stress()->Add(r.element_cauchy_stress.begin(), r.element_cauchy_stress.end());
  // Checked as the orchestrator will check it: values that got through the solver non-finite or
  // inverted are a failed solve, never a reply.
  const std::string problem = protocol::mechanics_reply_problem(*m, nodes_, elements_, residual_tolerance_);
  if (!problem.empty()) {
    v1::Envelope e = protocol::make_error(v1::SOLVE_FAILED, "mechanics: the solve ended on invalid values: " + problem);
    to_proto(r.report, *e.mutable_error()->mutable_report());
    return e;
  }
  return reply;
}

v1::Envelope MechanicsHandler::checkpoint() const {
  require_initialised();
  v1::Envelope reply;
  reply.mutable_checkpoint_reply()->set_format(kCheckpointFormat);
  reply.mutable_checkpoint_reply()->set_state(backend_->checkpoint(step_));
  return reply;
}

v1::Envelope MechanicsHandler::restore(const v1::Restore& in) {
  require_initialised();
  if (in.format() != kCheckpointFormat)
    throw ProtocolError(v1::INVALID_ARGUMENT, "restore.format: '" + in.format() + "', expected " + kCheckpointFormat);
  try {
    step_ = backend_->restore(in.state());
  } catch (const std::invalid_argument& e) {
    throw ProtocolError(v1::INVALID_ARGUMENT, std::string("restore.state: ") + e.what());
  }
  v1::Envelope reply;
  reply.mutable_restore_reply()->set_step(step_);
  return reply;
}

}  // namespace angio::mechanics
