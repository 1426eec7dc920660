#pragma once
// Sparse direct solves of the Newton systems K δu = −R on the free dofs. sparse_lu is Eigen's
// own supernodal LU (no external BLAS), for comparison with UMFPACK.
// AUTO: CHOLMOD (supernodal LLᵀ) when the tangent is symmetric; Eigen's SparseLU when it is not
// (the active stress makes it non-symmetric) or when the Cholesky factorisation fails (not
// positive definite); UMFPACK if that fails too. CHOLMOD / LDLT forced on a non-symmetric matrix factorise its symmetric part (an
// approximate tangent: Newton then converges linearly), and say so in method().
// The symbolic analysis of each method runs once (the pattern never changes) and is reused.
#include <memory>
#include <string>

#include <Eigen/Sparse>

namespace angio::mechanics {

enum class LinearSolverKind { automatic, cholmod, umfpack, ldlt, sparse_lu };

class LinearSolver {
 public:
  explicit LinearSolver(LinearSolverKind kind);
  ~LinearSolver();
  // Returns false (and sets method() to the reason) when no method could factorise K.
  bool factorize(const Eigen::SparseMatrix<double>& k, bool symmetric);
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const;
  const std::string& method() const { return method_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LinearSolverKind kind_;
  std::string method_;
};

}  // namespace angio::mechanics
