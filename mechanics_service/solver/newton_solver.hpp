#pragma once
// Newton–Raphson with a backtracking line search and load cut-back, on any NonlinearProblem.
//
// Convergence (scale-aware: nothing absolute, the gel is soft and the loads tiny):
//   ‖R_k‖ / ‖R_0‖ ≤ residual_tolerance  and  ‖δu_k‖ / ‖u_k − u_start‖ ≤ displacement_tolerance,
// or ‖R_k‖ at the roundoff floor (1e-13 × the norm of the summed absolute element contributions).
// A step whose trial state inverts an element (J ≤ 0), produces NaN, or that runs out of
// iterations fails; solve() then halves the load increment (up to max_cutbacks times) and retries
// from the last converged load level. The sub-steps are a continuation path only: the converged
// end state solves the same equations as a direct step would.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Sparse>

#include "mechanics_service/solver/linear_solver.hpp"

namespace angio::mechanics {

struct ProblemEvaluation {
  double residual_norm = 0;
  double roundoff_floor = 0;  // a residual this small is numerical noise
  bool inverted = false;
  std::uint32_t inverted_element = 0;
  double min_jacobian = 1;
};

class NonlinearProblem {
 public:
  virtual ~NonlinearProblem() = default;
  virtual Eigen::Index size() const = 0;
  // Residual at the free unknowns x and load factor λ ∈ [0, 1] into r; with_tangent also
  // assembles tangent(). λ scales the loads (active stress, prescribed displacements) from the
  // start of the solve (λ = 0) to their full value (λ = 1).
  virtual ProblemEvaluation evaluate(const Eigen::VectorXd& x, double load, bool with_tangent,
                                     Eigen::VectorXd& r) = 0;
  virtual const Eigen::SparseMatrix<double>& tangent() const = 0;
  virtual bool tangent_symmetric() const = 0;
};

struct NewtonSettings {
  int max_iterations = 25;
  double residual_tolerance = 1e-8;
  double displacement_tolerance = 1e-6;
  double energy_tolerance = 0;  // |s δu·R| / |δu_1·R_1|; 0 = not checked
  bool line_search = true;
  int max_cutbacks = 5;
  int max_line_search_steps = 8;
  // Inexact Newton (Dembo, Eisenstat & Steihaug 1982) for the Krylov linear solvers: iteration k
  // solves K δu = −R_k only to the relative residual η_k = c·‖R_k‖/‖R_0‖ (c = krylov_forcing,
  // at most c), which keeps Newton quadratic, and never tighter than the step needs to meet the
  // residual tolerance with a margin of 100. 0 = every Krylov solve to kKrylovTolerance.
  double krylov_forcing = 0.1;
  bool operator==(const NewtonSettings&) const = default;
};

struct NewtonReport {
  bool converged = false;
  // The last iteration ended at the roundoff floor, not within residual_tolerance (its relative
  // residual may be above it): the reply says so, for the orchestrator's check of the residual.
  bool roundoff_converged = false;
  int iterations = 0;       // summed over sub-steps
  int cutbacks = 0;
  std::vector<double> residual_norms, displacement_norms, energy_norms;  // relative, per iteration
  std::string linear_solver;
  std::string message;
  bool inverted = false;
  std::uint32_t inverted_element = 0;
  double min_jacobian = 1;
  std::uint32_t min_jacobian_element = 0;
  double factorisation_seconds = 0, solve_seconds = 0;
  double initial_residual = 0;  // ‖R‖ at the start (the reference of the relative norms)
};

// The relative residual at which iteration k's Krylov solve stops (NewtonSettings::krylov_forcing),
// from ‖R_k‖, the reference ‖R_0‖ and the roundoff floor; kKrylovTolerance when forcing is off.
double krylov_forcing_term(const NewtonSettings& s, double residual, double r0, double roundoff_floor);

class NewtonSolver {
 public:
  // The linear solver is borrowed so that its symbolic analyses survive across solves.
  NewtonSolver(const NewtonSettings& settings, LinearSolver& linear);
  // x: free unknowns at the start (the last converged state), overwritten by the solution when
  // converged (unchanged otherwise). reference_residual > 0 measures the residual relative to it
  // instead of the start residual (and accepts the start state at once when it already meets the
  // tolerance); origin, when given, is the state displacement norms are measured from. Both let
  // a caller restart Newton within one solve (the frozen active-stress passes of the backend).
  NewtonReport solve(NonlinearProblem& problem, Eigen::VectorXd& x, double reference_residual = 0,
                     const Eigen::VectorXd* origin = nullptr);

 private:
  bool step(NonlinearProblem& problem, Eigen::VectorXd& x, double load, NewtonReport& report,
            double reference_residual, const Eigen::VectorXd* origin);
  NewtonSettings settings_;
  LinearSolver& linear_;
};

}  // namespace angio::mechanics
