#include "mechanics_service/solver/newton_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace angio::mechanics {

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

// The relative residual a Krylov solve of this iteration's Newton system stops at
// (NewtonSettings::krylov_forcing). The linear error then adds at most η‖R‖ to the next
// residual, against Newton's own O(‖R‖²): c‖R‖/‖R_0‖ keeps the quadratic rate, and once ‖R‖ is
// near the goal (the tolerance, or the roundoff floor if that is larger) the step need only reach
// a hundredth of it. A tenth left the converged state near the tolerance itself, and the 16³
// block's reaction force 2e-13 from the exactly solved one; a hundredth, 1.2e-14 (docs/mechanics.md).
double krylov_forcing_term(const NewtonSettings& s, double residual, double r0, double roundoff_floor) {
  if (s.krylov_forcing <= 0 || !(residual > 0)) return kKrylovTolerance;
  const double goal = std::max(s.residual_tolerance * r0, roundoff_floor);
  const double eta = std::max(s.krylov_forcing * residual / r0, 0.01 * goal / residual);
  return std::clamp(eta, kKrylovTolerance, s.krylov_forcing);
}

NewtonSolver::NewtonSolver(const NewtonSettings& s, LinearSolver& linear) : settings_(s), linear_(linear) {}

bool NewtonSolver::step(NonlinearProblem& problem, Eigen::VectorXd& x, double load, NewtonReport& rep,
                        double reference, const Eigen::VectorXd* origin) {
  const Eigen::VectorXd x_start = origin ? *origin : x;
  Eigen::VectorXd r(problem.size()), r_trial(problem.size());
  ProblemEvaluation ev = problem.evaluate(x, load, true, r);
  auto fail = [&](const std::string& why, const ProblemEvaluation& e) {
    rep.message = why;
    rep.inverted = e.inverted;
    rep.inverted_element = e.inverted_element;
    rep.min_jacobian = e.min_jacobian;
    rep.min_jacobian_element = e.inverted_element;
    return false;
  };
  if (ev.inverted) return fail("element inverted (J <= 0) at the start of the step", ev);
  const double r0 = reference > 0 ? reference : ev.residual_norm;
  if (rep.initial_residual == 0) rep.initial_residual = ev.residual_norm;
  if (!std::isfinite(ev.residual_norm)) return fail("residual is not finite", ev);
  if (ev.residual_norm <= ev.roundoff_floor ||
      (reference > 0 && ev.residual_norm <= settings_.residual_tolerance * reference)) {
    rep.min_jacobian = ev.min_jacobian;
    rep.min_jacobian_element = ev.inverted_element;
    return true;
  }
  double energy0 = 0;
  for (int it = 1; it <= settings_.max_iterations; ++it) {
    ++rep.iterations;
    auto t0 = std::chrono::steady_clock::now();
    const bool ok = linear_.factorize(problem.tangent(), problem.tangent_symmetric());
    rep.factorisation_seconds += since(t0);
    rep.linear_solver = linear_.method();
    if (!ok) return fail("linear solve failed: " + linear_.method(), ev);
    t0 = std::chrono::steady_clock::now();
    const Eigen::VectorXd dx = linear_.solve(-r, krylov_forcing_term(settings_, ev.residual_norm, r0, ev.roundoff_floor));
    rep.solve_seconds += since(t0);
    rep.linear_solver = linear_.method();  // a Krylov solve may have fallen back to LU
    if (!dx.allFinite()) return fail("linear solve produced non-finite values", ev);
    const double energy = std::abs(dx.dot(r));
    if (it == 1) energy0 = energy;

    // Backtracking on ‖R‖: the full step is tried with the tangent (accepted almost always near
    // the solution, so quadratic convergence costs no extra residual); shorter steps without.
    double s = 1;
    ProblemEvaluation trial = problem.evaluate(x + dx, load, true, r_trial);
    bool with_tangent = true;
    for (int ls = 0; settings_.line_search && ls < settings_.max_line_search_steps; ++ls) {
      const bool decreased = !trial.inverted && std::isfinite(trial.residual_norm) &&
                             trial.residual_norm <= (1 - 1e-4 * s) * ev.residual_norm;
      if (decreased) break;
      // Minimiser of the quadratic through ‖R(0)‖², its slope −2‖R(0)‖², and ‖R(s)‖², kept in
      // [0.1 s, 0.5 s]; a non-finite or inverted trial simply halves.
      double next = 0.5 * s;
      if (!trial.inverted && std::isfinite(trial.residual_norm)) {
        const double f0 = ev.residual_norm * ev.residual_norm, fs = trial.residual_norm * trial.residual_norm;
        const double denom = 2 * (fs - f0 + 2 * f0 * s);
        if (denom > 0) next = std::clamp(2 * f0 * s * s / denom, 0.1 * s, 0.5 * s);
      }
      s = next;
      trial = problem.evaluate(x + s * dx, load, false, r_trial);
      with_tangent = false;
    }
    if (trial.inverted) return fail("element inverted (J <= 0) during the Newton update", trial);
    if (!std::isfinite(trial.residual_norm)) return fail("residual is not finite", trial);
    x += s * dx;
    if (!with_tangent) trial = problem.evaluate(x, load, true, r_trial);
    ev = trial;
    r = r_trial;
    const double accumulated = (x - x_start).norm();
    const double rel_r = ev.residual_norm / r0;
    const double rel_d = accumulated > 0 ? s * dx.norm() / accumulated : 0.0;
    rep.residual_norms.push_back(rel_r);
    rep.displacement_norms.push_back(rel_d);
    rep.energy_norms.push_back(energy0 > 0 ? s * energy / energy0 : 0.0);
    rep.min_jacobian = ev.min_jacobian;
    rep.min_jacobian_element = ev.inverted_element;
    // FEBio's three norms; the energy one only when asked for (0 = not checked).
    const bool energy_ok = settings_.energy_tolerance <= 0 || rep.energy_norms.back() <= settings_.energy_tolerance;
    if ((rel_r <= settings_.residual_tolerance && rel_d <= settings_.displacement_tolerance && energy_ok) ||
        ev.residual_norm <= ev.roundoff_floor) {
      rep.roundoff_converged = !(rel_r <= settings_.residual_tolerance);
      return true;
    }
  }
  std::ostringstream m;
  m << "no convergence in " << settings_.max_iterations << " iterations (relative residual "
    << rep.residual_norms.back() << ", displacement " << rep.displacement_norms.back() << ")";
  return fail(m.str(), ev);
}

NewtonReport NewtonSolver::solve(NonlinearProblem& problem, Eigen::VectorXd& x, double reference,
                                 const Eigen::VectorXd* origin) {
  NewtonReport rep;
  double done = 0, increment = 1;
  Eigen::VectorXd xc = x;
  while (done < 1) {
    const double target = std::min(1.0, done + increment);
    Eigen::VectorXd trial = xc;
    NewtonReport sub = rep;
    if (step(problem, trial, target, sub, reference, origin)) {
      rep = sub;
      rep.message.clear();
      xc = trial;
      done = target;
      increment = std::min(1 - done, 2 * increment);  // grow back after a successful sub-step
      continue;
    }
    rep = sub;
    if (rep.cutbacks >= settings_.max_cutbacks) {
      std::ostringstream m;
      m << rep.message << "; gave up after " << rep.cutbacks << " cut-backs at load factor " << target;
      rep.message = m.str();
      rep.converged = false;
      return rep;
    }
    ++rep.cutbacks;
    increment *= 0.5;
    rep.inverted = false;
  }
  rep.converged = true;
  if (rep.cutbacks > 0) rep.message = "converged after " + std::to_string(rep.cutbacks) + " cut-back(s)";
  x = xc;
  return rep;
}

}  // namespace angio::mechanics
