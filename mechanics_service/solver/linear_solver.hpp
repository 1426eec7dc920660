#pragma once
// Sparse solves of the Newton systems K δu = −R on the free dofs.
// AUTO (chosen by measurement: docs/mechanics.md, "Linear solver"):
//   * symmetric K (no sprouts) with at most kDirectCholeskyEquations unknowns: CHOLMOD
//     (supernodal LLᵀ, its own AMD/METIS ordering choice); Eigen's SparseLU when the Cholesky
//     factorisation fails (not positive definite); UMFPACK if that fails too.
//   * non-symmetric K (the active stress makes it so), at every size: BiCGSTAB on K
//     preconditioned by a CHOLMOD factorisation of the symmetric part ½(K + Kᵀ), converged to a
//     relative residual of kKrylovTolerance (or the Newton solver's forcing term; the
//     non-symmetric part is small: 3 iterations on the LAC tangents); when the symmetric part is
//     not positive definite or BiCGSTAB does not converge, SparseLU of K (reported in method()).
//     At 11,405 and 21,201 unknowns it is 2.5× and 15× cheaper than a LU per iteration; on the
//     paper's mesh (2,956) the kept factorisation saves two of a steady solve's three.
//   * larger symmetric K: conjugate gradients preconditioned by a CHOLMOD factorisation of K.
//   In both Krylov paths the factorisation is KEPT: later tangents (the next Newton iterations,
//   and the next solves unless forget_kept_factorisation() is called between them) are solved
//   with it as their preconditioner for as long as the last solve
//   needed at most kKeptFactorIterations iterations; then it is refactorised from the current K.
//   A solve that does not converge on a kept factorisation is retried on a fresh one. The answer
//   is K⁻¹b to kKrylovTolerance either way; only the cost changes.
// CHOLMOD / LDLT forced on a non-symmetric matrix factorise its symmetric part (an approximate
// tangent: Newton then converges linearly), and say so in method(). sparse_lu is Eigen's own
// supernodal LU (no external BLAS).
// The symbolic analysis of each method runs once (the pattern never changes) and is reused.
#include <memory>
#include <string>

#include <Eigen/Sparse>

namespace angio::mechanics {

enum class LinearSolverKind { automatic, cholmod, umfpack, ldlt, sparse_lu, bicgstab };

// AUTO's switch, for symmetric tangents, from a CHOLMOD factorisation per Newton iteration to
// conjugate gradients on a kept one, in free unknowns (the kept factor was measured on the 16³
// block, 13,583 unknowns; symmetric tangents below this size are not the LAC run's).
inline constexpr long kDirectCholeskyEquations = 6000;
inline constexpr double kKrylovTolerance = 1e-12;  // ‖K x − b‖ / ‖b‖
inline constexpr int kKrylovMaxIterations = 200;
// Refactorise the kept preconditioner once a solve needs more iterations than this (measured:
// docs/mechanics.md, "Linear solver": on the 16³ block a fresh factorisation costs as much as
// 20–50 of them, and refreshing after 8 or 4 was slower).
inline constexpr int kKeptFactorIterations = 12;

class LinearSolver {
 public:
  explicit LinearSolver(LinearSolverKind kind);
  ~LinearSolver();
  // Returns false (and sets method() to the reason) when no method could factorise K.
  bool factorize(const Eigen::SparseMatrix<double>& k, bool symmetric);
  // A BiCGSTAB solve that does not converge falls back to SparseLU of the same K (method() says so).
  // krylov_tolerance is the relative residual ‖K x − b‖/‖b‖ a Krylov method stops at (the
  // Newton solver's forcing term; never below kKrylovTolerance); direct methods ignore it.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs, double krylov_tolerance = kKrylovTolerance);
  const std::string& method() const { return method_; }
  // The next Krylov factorize() makes a fresh factorisation (the mechanics backend calls it at
  // the start of every solve, so that a solve's answer does not depend on the solves before it).
  void forget_kept_factorisation();
  // Numerical factorisations so far, and Krylov solves run on a kept (older) factorisation.
  long factorisations() const { return factorisations_; }
  long kept_factor_solves() const { return kept_factor_solves_; }
  long krylov_iterations() const { return krylov_iterations_; }  // summed over every Krylov solve

 private:
  struct Impl;
  bool factorize_krylov(const Eigen::SparseMatrix<double>& k, bool symmetric);
  bool refresh_preconditioner(const Eigen::SparseMatrix<double>& k, bool symmetric);
  long factorisations_ = 0, kept_factor_solves_ = 0, krylov_iterations_ = 0;
  std::unique_ptr<Impl> impl_;
  LinearSolverKind kind_;
  std::string method_;
};

}  // namespace angio::mechanics
