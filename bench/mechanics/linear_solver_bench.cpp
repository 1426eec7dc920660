// Linear-solver comparison on the gel's own Newton matrices: prints the markdown table of
// docs/mechanics.md ("Linear solver").
//   linear_solver_bench [--quick] [--block]
// Each row factorises the same tangent three times (the pattern analysed once, as in a solve)
// and solves one right-hand side; "rel. residual" is ‖K x − b‖ / ‖b‖ of the non-symmetric K.
// Matrices: the LAC 1/8 gel (x_min clamped, symmetry at the max faces) with 5,000 sprouts
// linearised at the unloaded state (non-symmetric: ∂σ_A/∂x), and the 16³ neo-Hookean block
// (symmetric) with --block. Candidates: Eigen's SparseLU with COLAMD (with AMD it was 7× slower
// on the block, with METIS more than 50× slower: not listed), UMFPACK, CHOLMOD,
// and GMRES / BiCGSTAB preconditioned by a CHOLMOD factorisation of the symmetric part.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <random>

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>
#include <unsupported/Eigen/IterativeSolvers>

#include "mechanics_service/backend/gel_model.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"
#include "lac_bench_setup.hpp"

using namespace angio::mechanics;
using angio::mechanics::bench::lac;
using angio::mechanics::bench::sprouts;
using SpMat = Eigen::SparseMatrix<double>;

namespace {


// The LAC tangent at u = 0 with 5,000 sprouts (σ_A linearised there: the non-symmetric part).
SpMat lac_tangent(std::array<int, 3> n) {
  const MechanicsSetup s = lac(n);
  MechanicsParameters p;
  p.viscoelastic = {true, 1.08, 0.0, 1.0};
  GelModel g(s, p);
  MechanicsLoads loads;
  loads.time_days = 3.0;
  loads.sprouts = sprouts(5000, 42);
  PhaseTimes times;
  const SolveLoads l = g.prepare_loads(loads);
  const auto field = g.active_stress(l, sprout_field_factory(), true, times);
  FeProblem problem = g.begin_solve(l, field.get(), 1.08e4, times);
  const Eigen::VectorXd x = problem.free_dofs_of(g.displacement());
  field->linearise(problem.gauss_points(x));
  Eigen::VectorXd r;
  problem.evaluate(x, 1.0, true, r);
  return problem.tangent();
}

// The 16³ block's tangent at 5 % stretch (symmetric).
SpMat block_tangent() {
  MechanicsSetup s;
  s.mesh = angio::geometry::make_box_mesh({0, 0, 0}, {1, 1, 1}, {16, 16, 16});
  s.faces = {{"x_min", FaceConstraint::fixed}};
  for (auto node : s.mesh.find_face_set("x_max")->nodes) s.prescribed.push_back({node, 0, 0.05});
  MechanicsParameters p;
  p.passive.matrix = {1.0, 0.3};
  p.passive.fibres.modulus = 0;
  p.viscoelastic.enabled = false;
  GelModel g(s, p);
  PhaseTimes times;
  const SolveLoads l = g.prepare_loads({});
  FeProblem problem = g.begin_solve(l, nullptr, 1.0, times);
  Eigen::VectorXd r;
  problem.evaluate(problem.free_dofs_of(g.displacement()), 1.0, true, r);
  return problem.tangent();
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double cpu() { return double(std::clock()) / CLOCKS_PER_SEC; }

struct Timing {
  double analyse = 0, factorise = 0, factorise_cpu = 0, solve = 0, residual = 0;
  long fill = 0;
  int iterations = 0;
};

// analyse() once, factorise() three times (timed: the mean), solve() once.
Timing measure(const SpMat& k, const std::function<void()>& analyse, const std::function<bool()>& factorise,
               const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& solve) {
  Timing t;
  double t0 = now();
  analyse();
  t.analyse = now() - t0;
  const double c0 = cpu();
  t0 = now();
  for (int i = 0; i < 3; ++i)
    if (!factorise()) return t.residual = NAN, t;
  t.factorise = (now() - t0) / 3;
  t.factorise_cpu = (cpu() - c0) / 3;
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(k.rows(), -1, 1).array().sin();
  t0 = now();
  const Eigen::VectorXd x = solve(b);
  t.solve = now() - t0;
  t.residual = (k * x - b).norm() / b.norm();
  return t;
}

void print(const char* matrix, const char* method, const Timing& t) {
  std::printf("| %s | %s | %.3f | %.3f | %.3f | %.4f | %s | %.1e |\n", matrix, method, t.analyse, t.factorise,
              t.factorise_cpu, t.solve, t.iterations ? std::to_string(t.iterations).c_str() : "–", t.residual);
  std::fflush(stdout);
}

template <class Ordering>
void sparse_lu(const char* name, const SpMat& k, const char* method) {
  Eigen::SparseLU<SpMat, Ordering> lu;
  print(name, method,
        measure(k, [&] { lu.analyzePattern(k); }, [&] { lu.factorize(k); return lu.info() == Eigen::Success; },
                [&](const Eigen::VectorXd& b) { return Eigen::VectorXd(lu.solve(b)); }));
}

// A Krylov method on K preconditioned by a CHOLMOD factorisation of its symmetric part.
struct SymmetricPartPreconditioner {
  using StorageIndex = int;
  const Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>* llt = nullptr;
  SymmetricPartPreconditioner() = default;
  template <class M> explicit SymmetricPartPreconditioner(const M&) {}
  template <class M> SymmetricPartPreconditioner& analyzePattern(const M&) { return *this; }
  template <class M> SymmetricPartPreconditioner& factorize(const M&) { return *this; }
  template <class M> SymmetricPartPreconditioner& compute(const M&) { return *this; }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return llt->solve(b); }
  Eigen::ComputationInfo info() const { return Eigen::Success; }
};

template <class Krylov>
void krylov(const char* name, const SpMat& k, const char* method) {
  Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> llt;
  SpMat sym = 0.5 * (k + SpMat(k.transpose()));
  Krylov solver;
  solver.setTolerance(1e-12);
  solver.setMaxIterations(200);
  Timing t = measure(
      k, [&] { llt.analyzePattern(sym); },
      [&] {
        sym = 0.5 * (k + SpMat(k.transpose()));
        llt.factorize(sym);
        return llt.info() == Eigen::Success;
      },
      [&](const Eigen::VectorXd& b) {
        solver.compute(k);
        solver.preconditioner().llt = &llt;
        Eigen::VectorXd x = solver.solve(b);
        return x;
      });
  t.iterations = int(solver.iterations());
  print(name, method, t);
}

void compare(const char* name, const SpMat& k, bool symmetric) {
  std::fprintf(stderr, "%s: %ld equations, %ld non-zeros\n", name, long(k.rows()), long(k.nonZeros()));
  {
    Eigen::UmfPackLU<SpMat> lu;
    print(name, "umfpack",
          measure(k, [&] { lu.analyzePattern(k); }, [&] { lu.factorize(k); return lu.info() == Eigen::Success; },
                  [&](const Eigen::VectorXd& b) { return Eigen::VectorXd(lu.solve(b)); }));
  }
  if (symmetric) {
    struct O { int ordering; const char* name; };
    for (const auto& [ordering, method] : {O{-1, "cholmod, default orderings"}, O{CHOLMOD_AMD, "cholmod, amd"},
                                           O{CHOLMOD_METIS, "cholmod, metis"}}) {
      Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> llt;
      llt.cholmod().print = 0;
      if (ordering >= 0) llt.cholmod().nmethods = 1, llt.cholmod().method[0].ordering = ordering;
      print(name, method,
            measure(k, [&] { llt.analyzePattern(k); }, [&] { llt.factorize(k); return llt.info() == Eigen::Success; },
                    [&](const Eigen::VectorXd& b) { return Eigen::VectorXd(llt.solve(b)); }));
    }
  } else {
    krylov<Eigen::GMRES<SpMat, SymmetricPartPreconditioner>>(name, k, "gmres, cholmod of sym. part");
    krylov<Eigen::BiCGSTAB<SpMat, SymmetricPartPreconditioner>>(name, k, "bicgstab, cholmod of sym. part");
  }
  sparse_lu<Eigen::COLAMDOrdering<int>>(name, k, "eigen sparse lu, colamd");
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const bool block_only = argc > 1 && std::strcmp(argv[1], "--block") == 0;
  std::printf("| matrix | method | analyse (s) | factorise (s) | factorise CPU (s) | solve (s) | Krylov its | rel. residual |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  if (block_only) {
    compare("block 16³", block_tangent(), true);
    return 0;
  }
  struct M { const char* name; std::array<int, 3> n; };
  std::vector<M> meshes{{"LAC 784", {28, 7, 4}}, {"LAC 3,136", {56, 14, 4}}, {"LAC 6,272", {56, 14, 8}}};
  if (quick) meshes.resize(1);
  for (const auto& m : meshes) compare(m.name, lac_tangent(m.n), false);
  if (!quick) compare("block 16³", block_tangent(), true);
  return 0;
}
