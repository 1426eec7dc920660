#pragma once
// Sparse solves of the Newton systems K δu = −R on the free dofs.
// AUTO (chosen by measurement: docs/mechanics.md, "Linear solver"):
//   * symmetric K: CHOLMOD (supernodal LLᵀ, its own AMD/METIS ordering choice); Eigen's SparseLU
//     when the Cholesky factorisation fails (not positive definite); UMFPACK if that fails too.
//   * non-symmetric K (the active stress makes it so) with at most kDirectLuEquations unknowns:
//     Eigen's SparseLU (COLAMD), as fast there as the alternatives and bit-identical to earlier
//     builds;
//   * larger non-symmetric K: BiCGSTAB on K preconditioned by a CHOLMOD factorisation of the
//     symmetric part ½(K + Kᵀ), converged to a relative residual of kKrylovTolerance (the
//     non-symmetric part is small: 3 iterations on the LAC tangents); when the symmetric part is
//     not positive definite or BiCGSTAB does not converge, SparseLU of K (reported in method()).
// CHOLMOD / LDLT forced on a non-symmetric matrix factorise its symmetric part (an approximate
// tangent: Newton then converges linearly), and say so in method(). sparse_lu is Eigen's own
// supernodal LU (no external BLAS).
// The symbolic analysis of each method runs once (the pattern never changes) and is reused.
#include <memory>
#include <string>

#include <Eigen/Sparse>

namespace angio::mechanics {

enum class LinearSolverKind { automatic, cholmod, umfpack, ldlt, sparse_lu, bicgstab };

// AUTO's switch from SparseLU to BiCGSTAB for non-symmetric tangents, free unknowns (measured
// crossover: equal at 2,956, BiCGSTAB 2.5× faster at 11,405 and 15× at 21,201).
inline constexpr long kDirectLuEquations = 6000;
inline constexpr double kKrylovTolerance = 1e-12;  // ‖K x − b‖ / ‖b‖
inline constexpr int kKrylovMaxIterations = 200;

class LinearSolver {
 public:
  explicit LinearSolver(LinearSolverKind kind);
  ~LinearSolver();
  // Returns false (and sets method() to the reason) when no method could factorise K.
  bool factorize(const Eigen::SparseMatrix<double>& k, bool symmetric);
  // A BiCGSTAB solve that does not converge falls back to SparseLU of the same K (method() says so).
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs);
  const std::string& method() const { return method_; }

 private:
  struct Impl;
  bool factorize_krylov(const Eigen::SparseMatrix<double>& k);
  std::unique_ptr<Impl> impl_;
  LinearSolverKind kind_;
  std::string method_;
};

}  // namespace angio::mechanics
