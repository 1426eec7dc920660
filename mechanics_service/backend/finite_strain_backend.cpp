#include "mechanics_service/backend/finite_strain_backend.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "angiocosim/v1/checkpoint.pb.h"
#include "mechanics_service/backend/gel_model.hpp"
#include "protocol/checkpoint_blob.hpp"

namespace angio::mechanics {

namespace {

// A later pass continues the first: its iterations, histories and timings add up, its outcome
// is the solve's.
void append_pass(NewtonReport& all, const NewtonReport& pass) {
  all.converged = pass.converged;
  if (!pass.residual_norms.empty()) all.roundoff_converged = pass.roundoff_converged;  // of the last entry
  all.iterations += pass.iterations;
  all.cutbacks += pass.cutbacks;
  for (std::size_t i = 0; i < pass.residual_norms.size(); ++i) {
    all.residual_norms.push_back(pass.residual_norms[i]);
    all.displacement_norms.push_back(pass.displacement_norms[i]);
    all.energy_norms.push_back(pass.energy_norms[i]);
  }
  if (!pass.linear_solver.empty()) all.linear_solver = pass.linear_solver;
  all.message = pass.message;
  all.inverted = pass.inverted;
  all.inverted_element = pass.inverted_element;
  all.min_jacobian = pass.min_jacobian;
  all.min_jacobian_element = pass.min_jacobian_element;
  all.factorisation_seconds += pass.factorisation_seconds;
  all.solve_seconds += pass.solve_seconds;
}

// A warm solve measures its tolerances against ‖R‖ at the committed state (the cold start's R0),
// so that they mean what they mean in a cold solve; it is evaluated on the linearised model
// (exact at the prediction, first order back to the committed state: a scale, not a convergence
// test). A prediction worse than standing still (the sprouts moved a lot, S(t) changed sign) is
// dropped; σ_A stays expanded at it and the refresh passes correct that.
double warm_reference(FeProblem& problem, Eigen::VectorXd& x, const Eigen::VectorXd& origin, SolverReport& report) {
  Eigen::VectorXd r;
  const double reference = problem.evaluate(origin, 1.0, false, r).residual_norm;
  const double predicted = problem.evaluate(x, 1.0, false, r).residual_norm;
  if (!(predicted < reference)) x = origin, report.warm_started = false;
  return reference;
}

}  // namespace

FiniteStrainBackend::FiniteStrainBackend(ActiveStressFactory factory) : factory_(std::move(factory)) {
  if (!factory_) throw std::invalid_argument("finite-strain backend: an active-stress factory is required");
}
FiniteStrainBackend::~FiniteStrainBackend() = default;

void FiniteStrainBackend::initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) {
  gel_ = std::make_unique<GelModel>(setup, parameters);
  last_increment_.clear();
  last_ramp_ = 0;
}

GelModel& FiniteStrainBackend::gel() const {
  if (!gel_) throw std::logic_error("mechanics: not initialised");
  return *gel_;
}

const std::vector<double>& FiniteStrainBackend::displacement() const { return gel().displacement(); }

Eigen::Matrix3d FiniteStrainBackend::passive_cauchy_stress(std::size_t e, int q) const {
  return gel().assembly().passive_cauchy_stress(gel().displacement(), e, q);
}

MechanicsResult FiniteStrainBackend::solve(const MechanicsLoads& loads, double dt) {
  const auto t0 = std::chrono::steady_clock::now();
  GelModel& g = gel();
  MechanicsResult out;
  const SolveLoads l = g.prepare_loads(loads);
  out.report.sprouts = std::uint32_t(l.sprouts.size());
  auto field = g.active_stress(l, factory_, g.parameters().solver.frozen_active_stress, out.times);
  std::optional<FeProblem> problem(g.begin_solve(l, field.get(), dt, out.times));
  Eigen::VectorXd x = problem->free_dofs_of(g.displacement());
  NewtonReport nr = field && field->linearising() ? solve_linearised(*problem, *field, l.ramp, x, out.report)
                                                  : solve_exact(*problem, x);
  if (!nr.converged && field && field->linearising()) {
    // The split σ_A's passes can fail where Newton on the exact σ_A converges: when the gel moves
    // far within one solve, the refreshes of the expansion do not settle (stability map,
    // docs/speed_accuracy.md). Redo the solve from the committed state with σ_A evaluated at
    // every iterate before calling it failed.
    const std::string split_failure = nr.message;
    const int split_iterations = nr.iterations;
    field = g.active_stress(l, factory_, false, out.times);
    problem.emplace(g.begin_solve(l, field.get(), dt, out.times));
    x = problem->free_dofs_of(g.displacement());
    nr = solve_exact(*problem, x);
    nr.iterations += split_iterations;
    out.report.exact_active_stress_fallback = true;
    nr.message = (nr.converged ? "converged with the exact active stress after the split one failed (" :
                                 "failed with the split active stress (") + split_failure + ")" +
                 (nr.message.empty() ? "" : "; with the exact one: " + nr.message);
  }
  g.report(nr, field.get(), out);
  if (out.report.converged) {  // otherwise the committed state is untouched
    g.commit(l, problem->full(x), out);
    remember_increment(out, field != nullptr, l.ramp);
    g.outputs(l, field.get(), out);
  }
  out.times.total = seconds_since(t0);
  return out;
}

// Newton on the true σ_A, evaluated on every residual (no active stress, or the speed-ups off).
NewtonReport FiniteStrainBackend::solve_exact(FeProblem& problem, Eigen::VectorXd& x) {
  NewtonSolver newton(gel().parameters().solver.newton, gel().linear());
  return newton.solve(problem, x);
}

// Newton passes on the linearised σ_A, from the predicted state when there is one. A prediction
// that fails (inverts an element, stalls) must not fail a solve a cold start would pass: the
// solve is then redone from the committed state.
NewtonReport FiniteStrainBackend::solve_linearised(FeProblem& problem, LinearisedActiveStress& field, double ramp,
                                                   Eigen::VectorXd& x, SolverReport& report) {
  const Eigen::VectorXd origin = x;  // the committed state: tolerances are measured from it
  std::optional<Eigen::VectorXd> predicted = predict(problem, origin, ramp);
  if (!predicted) return newton_passes(problem, field, x, origin, false, report);
  report.warm_started = true;
  const NewtonReport warm = newton_passes(problem, field, *predicted, origin, true, report);
  if (warm.converged) {
    x = *predicted;
    return warm;
  }
  report.warm_started = false;
  NewtonReport cold = newton_passes(problem, field, x, origin, false, report);
  cold.iterations += warm.iterations;
  return cold;
}

// Warm start: the committed state plus the last loaded solve's increment scaled by the ratio of
// the ramp factors. In the dashpot regime the increment is proportional to the load, hence to
// S(t); the ratio is kept within ±4 so that a ramp near its zero cannot blow the prediction up.
std::optional<Eigen::VectorXd> FiniteStrainBackend::predict(const FeProblem& problem, const Eigen::VectorXd& origin,
                                                            double ramp) const {
  if (!gel().parameters().solver.warm_start || last_increment_.empty() ||
      last_increment_.size() != gel().displacement().size())
    return std::nullopt;
  double f = last_ramp_ != 0 ? ramp / last_ramp_ : 1.0;
  if (!std::isfinite(f)) f = 1.0;
  f = std::clamp(f, -4.0, 4.0);
  return Eigen::VectorXd(origin + f * problem.free_dofs_of(last_increment_));
}

// Each pass expands σ_A at its start state (value and gradient on the first pass, the value only
// after) and runs Newton on that model. A converged pass ends the solve when the model is exact
// enough at its end state, or when it started converged (a pass after the first that needed no
// iteration); otherwise σ_A is refreshed there and the next pass goes on.
NewtonReport FiniteStrainBackend::newton_passes(FeProblem& problem, LinearisedActiveStress& field,
                                                Eigen::VectorXd& x, const Eigen::VectorXd& origin, bool warm,
                                                SolverReport& report) {
  const SolverParameters& sp = gel().parameters().solver;
  NewtonSolver newton(sp.newton, gel().linear());
  NewtonReport all;
  double reference = 0;  // ‖R‖ the relative tolerances refer to (0: Newton's own start)
  for (int pass = 0;; ++pass) {
    if (pass == 0) field.linearise(problem.gauss_points(x));
    else field.refresh(problem.gauss_points(x));
    if (pass == 0 && warm) reference = warm_reference(problem, x, origin, report);
    const NewtonReport pr = newton.solve(problem, x, reference, &origin);
    if (pass == 0) {
      all = pr;
      if (reference == 0) reference = pr.initial_residual;
      all.initial_residual = reference;
    } else {
      append_pass(all, pr);
    }
    report.active_stress_linearisation_error = 0;
    if (!all.converged || (pass > 0 && pr.iterations == 0) || reference == 0) break;
    if (field.exact_enough(problem.gauss_points(x))) {
      report.active_stress_linearisation_error = field.error();
      break;
    }
    if (pass + 1 >= sp.max_active_stress_refreshes) {
      all.converged = false;
      all.message = "active stress refreshes exhausted (" + std::to_string(pass + 1) + ")";
      break;
    }
  }
  return all;
}

void FiniteStrainBackend::remember_increment(const MechanicsResult& out, bool loaded, double ramp) {
  if (loaded) {
    last_increment_ = out.displacement_increment;
    last_ramp_ = ramp;
  } else {
    last_increment_.clear();  // nothing to predict from a solve without active stress
    last_ramp_ = 0;
  }
}

void FiniteStrainBackend::save(angiocosim::v1::MechanicsState& state) const {
  gel().save(state);
  state.mutable_last_increment()->Add(last_increment_.begin(), last_increment_.end());
  state.set_last_ramp(last_ramp_);
}

void FiniteStrainBackend::load(const angiocosim::v1::MechanicsState& state) {
  const auto& increment = state.last_increment();
  if (!increment.empty() && std::size_t(increment.size()) != gel().displacement().size())
    throw std::invalid_argument("mechanics checkpoint: " + std::to_string(increment.size()) +
                                " warm-start increment values, the mesh has " +
                                std::to_string(gel().displacement().size()) + " dofs");
  checkpoint::require_finite(increment, "last_increment");
  checkpoint::require_finite(state.last_ramp(), "last_ramp");
  gel().load(state);
  last_increment_.assign(increment.begin(), increment.end());
  last_ramp_ = state.last_ramp();
}

}  // namespace angio::mechanics
