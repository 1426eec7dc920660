#include "mechanics_service/solver/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>

namespace angio::mechanics {

using SpMat = Eigen::SparseMatrix<double>;

struct LinearSolver::Impl {
  Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> cholmod;
  Eigen::UmfPackLU<SpMat> umfpack;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower> ldlt;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
  bool cholmod_analysed = false, umfpack_analysed = false, ldlt_analysed = false, lu_analysed = false;
  enum { none, use_cholmod, use_umfpack, use_ldlt, use_lu } active = none;
  SpMat symmetric_part;
};

LinearSolver::LinearSolver(LinearSolverKind kind) : impl_(std::make_unique<Impl>()), kind_(kind) {
  // A failed Cholesky is an expected event (AUTO falls back and reports it): keep CHOLMOD quiet.
  impl_->cholmod.cholmod().print = 0;
}
LinearSolver::~LinearSolver() = default;

bool LinearSolver::factorize(const SpMat& k, bool symmetric) {
  Impl& m = *impl_;
  const SpMat* sym = &k;
  if (!symmetric && (kind_ == LinearSolverKind::cholmod || kind_ == LinearSolverKind::ldlt)) {
    m.symmetric_part = 0.5 * (k + SpMat(k.transpose()));
    sym = &m.symmetric_part;
  }
  auto try_cholmod = [&]() {
    if (!m.cholmod_analysed) m.cholmod.analyzePattern(*sym), m.cholmod_analysed = true;
    m.cholmod.factorize(*sym);
    return m.cholmod.info() == Eigen::Success;
  };
  auto try_umfpack = [&]() {
    if (!m.umfpack_analysed) m.umfpack.analyzePattern(k), m.umfpack_analysed = true;
    m.umfpack.factorize(k);
    return m.umfpack.info() == Eigen::Success;
  };
  auto try_ldlt = [&]() {
    if (!m.ldlt_analysed) m.ldlt.analyzePattern(*sym), m.ldlt_analysed = true;
    m.ldlt.factorize(*sym);
    return m.ldlt.info() == Eigen::Success;
  };
  auto try_lu = [&]() {
    if (!m.lu_analysed) m.lu.analyzePattern(k), m.lu_analysed = true;
    m.lu.factorize(k);
    return m.lu.info() == Eigen::Success;
  };
  const std::string approx = symmetric ? "" : " (symmetric part of a non-symmetric tangent)";
  switch (kind_) {
    case LinearSolverKind::automatic:
      // Measured (docs/mechanics.md): Eigen's LU factorises the LAC tangent 3× faster than
      // UMFPACK on this machine's reference BLAS; UMFPACK stays as the fallback.
      if (symmetric) {
        if (try_cholmod()) return m.active = Impl::use_cholmod, method_ = "cholmod", true;
        if (try_lu()) return m.active = Impl::use_lu, method_ = "eigen sparse lu (cholmod failed: not SPD)", true;
      } else if (try_lu()) {
        return m.active = Impl::use_lu, method_ = "eigen sparse lu (non-symmetric tangent)", true;
      }
      if (try_umfpack()) return m.active = Impl::use_umfpack, method_ = "umfpack (fallback)", true;
      break;
    case LinearSolverKind::cholmod:
      if (try_cholmod()) return m.active = Impl::use_cholmod, method_ = "cholmod" + approx, true;
      break;
    case LinearSolverKind::umfpack:
      if (try_umfpack()) return m.active = Impl::use_umfpack, method_ = "umfpack", true;
      break;
    case LinearSolverKind::ldlt:
      if (try_ldlt()) return m.active = Impl::use_ldlt, method_ = "ldlt" + approx, true;
      break;
    case LinearSolverKind::sparse_lu:
      if (try_lu()) return m.active = Impl::use_lu, method_ = "eigen sparse lu", true;
      break;
  }
  m.active = Impl::none;
  method_ = "factorisation failed (singular tangent)";
  return false;
}

Eigen::VectorXd LinearSolver::solve(const Eigen::VectorXd& rhs) const {
  switch (impl_->active) {
    case Impl::use_cholmod: return impl_->cholmod.solve(rhs);
    case Impl::use_umfpack: return impl_->umfpack.solve(rhs);
    case Impl::use_ldlt: return impl_->ldlt.solve(rhs);
    case Impl::use_lu: return impl_->lu.solve(rhs);
    default: return Eigen::VectorXd::Constant(rhs.size(), std::numeric_limits<double>::quiet_NaN());
  }
}

}  // namespace angio::mechanics
