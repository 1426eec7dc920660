#include "mechanics_service/backend/small_strain_backend.hpp"

#include <stdexcept>

#include "mechanics_service/backend/gel_model.hpp"

namespace angio::mechanics {

namespace {

// The step's end state is accepted unless it inverts an element; its residual is reported
// relative to the start's (one entry per norm, as for one Newton iteration).
void accept_step(FeProblem& problem, const Eigen::VectorXd& x, const ProblemEvaluation& start, NewtonReport& nr) {
  Eigen::VectorXd r;
  const ProblemEvaluation end = problem.evaluate(x, 1.0, false, r);
  nr.iterations = 1;
  nr.residual_norms = {start.residual_norm > 0 ? end.residual_norm / start.residual_norm : 0.0};
  nr.displacement_norms = {1.0};
  nr.energy_norms = {1.0};
  nr.converged = !end.inverted;
  nr.inverted = end.inverted;
  nr.inverted_element = end.inverted_element;
  nr.min_jacobian = end.min_jacobian;
  nr.min_jacobian_element = end.inverted_element;
  nr.message = nr.converged ? "linearised step" : "element inverted (J <= 0)";
}

// x += K(x)⁻¹ (−R(x)) at full load.
NewtonReport linearised_step(FeProblem& problem, LinearSolver& linear, Eigen::VectorXd& x) {
  NewtonReport nr;
  Eigen::VectorXd r;
  const ProblemEvaluation start = problem.evaluate(x, 1.0, true, r);
  auto t0 = std::chrono::steady_clock::now();
  const bool factorised = linear.factorize(problem.tangent(), problem.tangent_symmetric());
  nr.factorisation_seconds = seconds_since(t0);
  nr.linear_solver = linear.method();
  if (factorised && !start.inverted) {
    t0 = std::chrono::steady_clock::now();
    const Eigen::VectorXd dx = linear.solve(-r);
    nr.solve_seconds = seconds_since(t0);
    if (dx.allFinite()) {
      x += dx;
      accept_step(problem, x, start, nr);
    }
  }
  if (!nr.converged && nr.message.empty()) nr.message = "linearised solve failed: " + linear.method();
  return nr;
}

}  // namespace

SmallStrainBackend::SmallStrainBackend(ActiveStressFactory factory) : factory_(std::move(factory)) {
  if (!factory_) throw std::invalid_argument("small-strain backend: an active-stress factory is required");
}
SmallStrainBackend::~SmallStrainBackend() = default;

void SmallStrainBackend::initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) {
  gel_ = std::make_unique<GelModel>(setup, parameters);
}

GelModel& SmallStrainBackend::gel() const {
  if (!gel_) throw std::logic_error("mechanics: not initialised");
  return *gel_;
}

MechanicsResult SmallStrainBackend::solve(const MechanicsLoads& loads, double dt) {
  const auto t0 = std::chrono::steady_clock::now();
  GelModel& g = gel();
  MechanicsResult out;
  const SolveLoads l = g.prepare_loads(loads);
  out.report.sprouts = std::uint32_t(l.sprouts.size());
  const auto field = g.active_stress(l, factory_, false, out.times);
  FeProblem problem = g.begin_solve(l, field.get(), dt, out.times);
  Eigen::VectorXd x = problem.free_dofs_of(g.displacement());
  g.report(linearised_step(problem, g.linear(), x), field.get(), out);
  if (out.report.converged) {  // otherwise the committed state is untouched
    g.commit(l, problem.full(x), out);
    g.outputs(l, field.get(), out);
  }
  out.times.total = seconds_since(t0);
  return out;
}

void SmallStrainBackend::save(angiocosim::v1::MechanicsState& state) const { gel().save(state); }

void SmallStrainBackend::load(const angiocosim::v1::MechanicsState& state) { gel().load(state); }

}  // namespace angio::mechanics
