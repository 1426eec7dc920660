#include "mechanics_service/solver/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>

#include <algorithm>
#include <string>
#include <tuple>

namespace angio::mechanics {

using SpMat = Eigen::SparseMatrix<double>;
using Cholesky = Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>;

namespace {

// BiCGSTAB's preconditioner: the kept CHOLMOD factorisation of the symmetric part of K, set by
// the owner after each factorisation (Eigen's compute() hooks are then no-ops).
struct SymmetricPartPreconditioner {
  using StorageIndex = int;
  const Cholesky* factor = nullptr;
  SymmetricPartPreconditioner() = default;
  template <class M> explicit SymmetricPartPreconditioner(const M&) {}
  template <class M> SymmetricPartPreconditioner& analyzePattern(const M&) { return *this; }
  template <class M> SymmetricPartPreconditioner& factorize(const M&) { return *this; }
  template <class M> SymmetricPartPreconditioner& compute(const M&) { return *this; }
  template <class V> Eigen::VectorXd solve(const V& b) const { return factor->solve(Eigen::VectorXd(b)); }
  Eigen::ComputationInfo info() const { return Eigen::Success; }
};

}  // namespace

struct LinearSolver::Impl {
  Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> cholmod;
  Eigen::UmfPackLU<SpMat> umfpack;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower> ldlt;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
  Cholesky symmetric_part_factor;  // the Krylov solvers' preconditioner, kept across tangents
  Eigen::BiCGSTAB<SpMat, SymmetricPartPreconditioner> bicgstab;
  Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, SymmetricPartPreconditioner> cg;
  bool cholmod_analysed = false, umfpack_analysed = false, ldlt_analysed = false, lu_analysed = false,
       symmetric_part_analysed = false;
  enum { none, use_cholmod, use_umfpack, use_ldlt, use_lu, use_bicgstab, use_cg } active = none;
  SpMat symmetric_part;
  const SpMat* k = nullptr;  // the K a Krylov solver solves (for its refresh and LU fallback)
  bool k_symmetric = false;
  bool have_factor = false;   // symmetric_part_factor holds a usable (possibly older) factorisation
  bool factor_fresh = false;  // ... of the current K
  int last_iterations = 0;    // of the last Krylov solve
};

LinearSolver::LinearSolver(LinearSolverKind kind) : impl_(std::make_unique<Impl>()), kind_(kind) {
  // A failed Cholesky is an expected event (AUTO falls back and reports it): keep CHOLMOD quiet.
  impl_->cholmod.cholmod().print = 0;
  impl_->symmetric_part_factor.cholmod().print = 0;
  impl_->bicgstab.setTolerance(kKrylovTolerance);
  impl_->bicgstab.setMaxIterations(kKrylovMaxIterations);
  impl_->cg.setTolerance(kKrylovTolerance);
  impl_->cg.setMaxIterations(kKrylovMaxIterations);
}

// CHOLMOD of K (symmetric) or of ½(K + Kᵀ) as the Krylov preconditioner; false when it is not
// positive definite.
bool LinearSolver::refresh_preconditioner(const SpMat& k, bool symmetric) {
  Impl& m = *impl_;
  if (!symmetric) m.symmetric_part = 0.5 * (k + SpMat(k.transpose()));
  const SpMat& sym = symmetric ? k : m.symmetric_part;
  if (!m.symmetric_part_analysed)
    m.symmetric_part_factor.analyzePattern(sym), m.symmetric_part_analysed = true;
  m.symmetric_part_factor.factorize(sym);
  ++factorisations_;
  m.have_factor = m.factor_fresh = m.symmetric_part_factor.info() == Eigen::Success;
  return m.have_factor;
}

// The kept factorisation serves while the last solve converged in kKeptFactorIterations.
bool LinearSolver::factorize_krylov(const SpMat& k, bool symmetric) {
  Impl& m = *impl_;
  const bool keep = m.have_factor && m.k_symmetric == symmetric && m.last_iterations <= kKeptFactorIterations;
  if (keep)
    m.factor_fresh = false;
  else if (!refresh_preconditioner(k, symmetric))
    return false;
  if (symmetric) {
    m.cg.compute(k);
    m.cg.preconditioner().factor = &m.symmetric_part_factor;
  } else {
    m.bicgstab.compute(k);
    m.bicgstab.preconditioner().factor = &m.symmetric_part_factor;
  }
  m.k = &k;
  m.k_symmetric = symmetric;
  return true;
}
LinearSolver::~LinearSolver() = default;

void LinearSolver::forget_kept_factorisation() { impl_->have_factor = false; }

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
    ++factorisations_;
    return m.cholmod.info() == Eigen::Success;
  };
  auto try_umfpack = [&]() {
    if (!m.umfpack_analysed) m.umfpack.analyzePattern(k), m.umfpack_analysed = true;
    m.umfpack.factorize(k);
    ++factorisations_;
    return m.umfpack.info() == Eigen::Success;
  };
  auto try_ldlt = [&]() {
    if (!m.ldlt_analysed) m.ldlt.analyzePattern(*sym), m.ldlt_analysed = true;
    m.ldlt.factorize(*sym);
    ++factorisations_;
    return m.ldlt.info() == Eigen::Success;
  };
  auto try_lu = [&]() {
    if (!m.lu_analysed) m.lu.analyzePattern(k), m.lu_analysed = true;
    m.lu.factorize(k);
    ++factorisations_;
    return m.lu.info() == Eigen::Success;
  };
  const std::string approx = symmetric ? "" : " (symmetric part of a non-symmetric tangent)";
  switch (kind_) {
    case LinearSolverKind::automatic:
      // Measured (docs/mechanics.md, "Linear solver"); UMFPACK stays as the last fallback.
      if (symmetric && k.rows() > kDirectCholeskyEquations && factorize_krylov(k, true)) {
        return m.active = Impl::use_cg, method_ = "cg, kept cholmod", true;
      } else if (symmetric) {
        if (try_cholmod()) return m.active = Impl::use_cholmod, method_ = "cholmod", true;
        if (try_lu()) return m.active = Impl::use_lu, method_ = "eigen sparse lu (cholmod failed: not SPD)", true;
      } else if (factorize_krylov(k, false)) {
        return m.active = Impl::use_bicgstab, method_ = "bicgstab, kept cholmod of the symmetric part", true;
      } else if (try_lu()) {
        return m.active = Impl::use_lu, method_ = "eigen sparse lu (symmetric part not SPD)", true;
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
    case LinearSolverKind::bicgstab:
      if (symmetric && try_cholmod()) return m.active = Impl::use_cholmod, method_ = "cholmod (symmetric tangent)", true;
      if (factorize_krylov(k, false)) return m.active = Impl::use_bicgstab, method_ = "bicgstab, kept cholmod of the symmetric part", true;
      if (try_lu()) return m.active = Impl::use_lu, method_ = "eigen sparse lu (symmetric part not SPD)", true;
      break;
  }
  m.active = Impl::none;
  method_ = "factorisation failed (singular tangent)";
  return false;
}

Eigen::VectorXd LinearSolver::solve(const Eigen::VectorXd& rhs, double krylov_tolerance) {
  Impl& m = *impl_;
  if (m.active == Impl::use_bicgstab || m.active == Impl::use_cg) {
    const double tolerance = std::max(krylov_tolerance, kKrylovTolerance);
    m.cg.setTolerance(tolerance);
    m.bicgstab.setTolerance(tolerance);
    auto krylov = [&](int& iterations) -> std::pair<Eigen::VectorXd, bool> {
      if (m.active == Impl::use_cg) {
        Eigen::VectorXd x = m.cg.solve(rhs);
        iterations = int(m.cg.iterations());
        krylov_iterations_ += iterations;
        return {x, m.cg.info() == Eigen::Success};
      }
      Eigen::VectorXd x = m.bicgstab.solve(rhs);
      iterations = int(m.bicgstab.iterations());
      krylov_iterations_ += iterations;
      return {x, m.bicgstab.info() == Eigen::Success};
    };
    if (!m.factor_fresh) ++kept_factor_solves_;
    auto [x, ok] = krylov(m.last_iterations);
    if (!ok && !m.factor_fresh && refresh_preconditioner(*m.k, m.k_symmetric)) {
      --kept_factor_solves_;  // it was not solved on the kept one after all
      std::tie(x, ok) = krylov(m.last_iterations);
    }
    if (ok) return x;
    // Not converged (or broke down): the exact LU of the same K instead.
    m.have_factor = false;
    if (!m.lu_analysed) m.lu.analyzePattern(*m.k), m.lu_analysed = true;
    m.lu.factorize(*m.k);
    ++factorisations_;
    const char* which = m.active == Impl::use_cg ? "cg" : "bicgstab";
    if (m.lu.info() != Eigen::Success) {
      m.active = Impl::none;
      method_ = std::string(which) + " did not converge and sparse lu failed (singular tangent)";
      return Eigen::VectorXd::Constant(rhs.size(), std::numeric_limits<double>::quiet_NaN());
    }
    m.active = Impl::use_lu;
    method_ = "eigen sparse lu (" + std::string(which) + " did not converge in " +
              std::to_string(kKrylovMaxIterations) + " iterations)";
  }
  switch (impl_->active) {
    case Impl::use_cholmod: return impl_->cholmod.solve(rhs);
    case Impl::use_umfpack: return impl_->umfpack.solve(rhs);
    case Impl::use_ldlt: return impl_->ldlt.solve(rhs);
    case Impl::use_lu: return impl_->lu.solve(rhs);
    default: return Eigen::VectorXd::Constant(rhs.size(), std::numeric_limits<double>::quiet_NaN());
  }
}

}  // namespace angio::mechanics
