// The plain block benchmark anyone can repeat in another FE code (e.g. FEBio):
//   block_bench [--solver auto|cholmod|umfpack|ldlt|sparse_lu|bicgstab] [--divisions 16] [--threads 1]
//               [--krylov-forcing C]  (the backend property krylov_forcing; 0 = Krylov solves to 1e-12)
// A unit cube of 16³ hex8 (trilinear, 2×2×2 Gauss points), compressible neo-Hookean
//   W = μ/2 (I₁ − 3) − μ ln J + λ/2 (ln J)²,  E = 1, ν = 0.3,
// the face x = 0 clamped (all three components), the face x = 1 moved to u_x = 0.1 (10 % stretch;
// its y and z free) in 10 equal steps, each solved by full Newton (a new tangent every iteration,
// no line search needed, relative residual 1e-12 and displacement 1e-12). Printed per step: the
// Newton iterations, the relative residual Newton ended on, and the reaction force (the x-sum of
// the internal forces on the pulled face) to 13 and 17 digits; then the times on one thread (wall and CPU) split into assembly, factorisation
// and solve, and how many factorisations the linear solver made (AUTO keeps one as the
// preconditioner of conjugate gradients while it serves: linear_solver.hpp; each Newton
// iteration's CG stops at its inexact-Newton forcing term: newton_solver.hpp).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include <omp.h>

#include "mechanics_service/backend/gel_model.hpp"

using namespace angio::mechanics;

namespace {

// Step k of n: the loads of the continuation go from (k − 1)/n to k/n of the full stretch.
class StepOf final : public NonlinearProblem {
 public:
  StepOf(FeProblem& full, int k, int n) : full_(full), from_(double(k - 1) / n), to_(double(k) / n) {}
  Eigen::Index size() const override { return full_.size(); }
  const Eigen::SparseMatrix<double>& tangent() const override { return full_.tangent(); }
  bool tangent_symmetric() const override { return full_.tangent_symmetric(); }
  ProblemEvaluation evaluate(const Eigen::VectorXd& x, double load, bool with_tangent, Eigen::VectorXd& r) override {
    return full_.evaluate(x, from_ + load * (to_ - from_), with_tangent, r);
  }

 private:
  FeProblem& full_;
  double from_, to_;
};

LinearSolverKind kind(const std::string& s) {
  if (s == "cholmod") return LinearSolverKind::cholmod;
  if (s == "umfpack") return LinearSolverKind::umfpack;
  if (s == "ldlt") return LinearSolverKind::ldlt;
  if (s == "sparse_lu") return LinearSolverKind::sparse_lu;
  if (s == "bicgstab") return LinearSolverKind::bicgstab;
  if (s == "auto") return LinearSolverKind::automatic;
  std::fprintf(stderr, "block_bench: unknown solver '%s'\n", s.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string solver = "auto";
  int divisions = 16, threads = 1;
  double forcing = angio::mechanics::NewtonSettings{}.krylov_forcing;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--solver") == 0) solver = argv[i + 1];
    else if (std::strcmp(argv[i], "--divisions") == 0) divisions = std::stoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--threads") == 0) threads = std::stoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--krylov-forcing") == 0) forcing = std::stod(argv[i + 1]);
    else return std::fprintf(stderr, "block_bench: unknown option %s\n", argv[i]), 2;
  }
  omp_set_num_threads(threads);
  constexpr int kSteps = 10;
  constexpr double kStretch = 0.1;

  MechanicsSetup s;
  s.mesh = angio::geometry::make_box_mesh({0, 0, 0}, {1, 1, 1}, {divisions, divisions, divisions});
  s.faces = {{"x_min", FaceConstraint::fixed}};
  const auto& pulled = s.mesh.find_face_set("x_max")->nodes;
  for (auto node : pulled) s.prescribed.push_back({node, 0, kStretch});
  MechanicsParameters p;
  p.passive.matrix = {1.0, 0.3};
  p.passive.fibres.modulus = 0;  // no fibres, no vessels (φ = 0): the plain neo-Hookean
  p.viscoelastic.enabled = false;
  p.solver.threads = threads;
  p.solver.linear_solver = kind(solver);
  p.solver.newton.residual_tolerance = 1e-12;
  p.solver.newton.displacement_tolerance = 1e-12;
  p.solver.newton.max_iterations = 20;
  p.solver.newton.krylov_forcing = forcing;

  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  DirichletConstraints constraints(s.mesh, s.faces, s.prescribed);
  FiniteStrainAssembly assembly(s.mesh, p.passive, p.viscoelastic, threads);
  ReducedTangent tangent(s.mesh, constraints);
  LinearSolver linear(p.solver.linear_solver);
  const std::vector<double> u_start(constraints.dof_count(), 0.0);
  PhaseTimes times;
  assembly.set_solve(std::vector<double>(s.mesh.element_count(), 0.0),
                     std::vector<double>(8 * s.mesh.element_count(), 0.0), nullptr, 1.0);
  assembly.begin_solve(u_start);
  FeProblem problem(assembly, constraints, tangent, u_start, times);
  std::printf("16³-type block: %d³ hex8, %zu equations, solver %s, %d thread(s)\n", divisions,
              constraints.free_count(), solver.c_str(), threads);
  std::printf("Krylov forcing %g (0 = every Krylov solve to %g)\n\n", forcing, kKrylovTolerance);
  // The 17-digit column compares solvers beyond the 13 printed digits, which can flip at a
  // rounding edge on a change of 1e-16.
  std::printf("| step | stretch | Newton its | final ‖R‖/‖R0‖ | reaction force | to 17 digits |\n|---|---|---|---|---|---|\n");

  Eigen::VectorXd x = Eigen::VectorXd::Zero(problem.size());
  NewtonSolver newton(p.solver.newton, linear);
  int iterations = 0;
  double factorisation = 0, solve = 0;
  std::string method;
  for (int k = 1; k <= kSteps; ++k) {
    StepOf step(problem, k, kSteps);
    const NewtonReport r = newton.solve(step, x);
    if (!r.converged) return std::fprintf(stderr, "block_bench: step %d failed: %s\n", k, r.message.c_str()), 1;
    iterations += r.iterations;
    factorisation += r.factorisation_seconds;
    solve += r.solve_seconds;
    method = r.linear_solver;
    const double load = double(k) / kSteps;
    const auto residual = assembly.evaluate(problem.full(x, load), load, false).residual;
    double reaction = 0;
    for (auto node : pulled) reaction += residual(3 * node);
    std::printf("| %d | %.2f | %d | %.1e | %.12e | %.16e |\n", k, kStretch * load, r.iterations,
                r.residual_norms.empty() ? 0.0 : r.residual_norms.back(), reaction, reaction);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("\nlinear solver: %s\n", method.c_str());
  std::printf("Newton iterations: %d; numerical factorisations: %ld; Krylov solves on a kept factorisation: %ld; "
              "Krylov iterations (as Eigen counts them) %ld\n",
              iterations, linear.factorisations(), linear.kept_factor_solves(), linear.krylov_iterations());
  std::printf("time: %.2f s wall, %.2f s CPU; assembly %.2f s, factorisation %.2f s, solve %.2f s\n", wall, cpu_s,
              times.assembly, factorisation, solve);
  return 0;
}
