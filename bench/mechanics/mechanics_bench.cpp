// Mechanics solve benchmark: prints markdown tables for docs/mechanics.md ("Performance").
//   mechanics_bench [--quick | --solvers | --no-solvers | --accuracy | --scaling | --refined]
// --refined: only the refined-mesh target rows (56×14×8, 5,000 sprouts: first loaded, steady warm).
// Each solve is the first loaded solve after the no-load one (or, for the steady-state rows, the
// k-th loaded solve of a sequence with the same sprouts, t advancing by Δt = 3 h per solve as in a
// run), on the LAC 1/8 gel with the model's materials (320-point fibre rule, τ/Δt = 1e-4),
// sprouts uniform in the gel, t = 3 d. Field settings: the protocol defaults (no cutoff, far field
// on) unless a table says otherwise.
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <utility>

#include <omp.h>

#include "bench/fitted_exponent.hpp"
#include "geometry/probes.hpp"
#include "mechanics_service/backend/finite_strain_backend.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"
#include "lac_bench_setup.hpp"

using namespace angio::mechanics;
using angio::mechanics::bench::lac;
using angio::mechanics::bench::sprouts;

namespace {



struct Run {
  MechanicsResult r;
  double seconds;
  double cpu_seconds;  // process CPU time over all threads: the figure that load does not inflate
  double eyy = 0, ezz = 0;  // the box's contraction, as angio-run's probes read it
};

Run run(std::array<int, 3> n, std::size_t ns, double cutoff, std::size_t fibre_points = 320,
        LinearSolverKind linear = LinearSolverKind::automatic, bool frozen = true, bool far_field = true,
        int solve_index = 1, bool warm_start = true, bool fast_cells = false) {
  MechanicsParameters p;
  p.active.field.far_field = far_field;
  if (fast_cells) p.active.field.cell_size = 625, p.active.field.far_field_opening = 2;
  p.solver.linear_solver = linear;
  p.solver.frozen_active_stress = frozen;
  p.solver.warm_start = warm_start;
  p.viscoelastic = {true, 1.08, 0.0, 1.0};
  p.active.field.cutoff_radius = cutoff;
  p.passive.fibres.quadrature_points = fibre_points;
  auto b = make_backend("finite_strain", sprout_field_factory());
  b->initialise(lac(n), p);
  b->solve({}, 1.08e4);
  MechanicsLoads l;
  l.time_days = 3.0;
  l.sprouts = sprouts(ns, 42);
  for (int k = 1; k < solve_index; ++k, l.time_days += 1.08e4 / 86400) {
    const auto r = b->solve(l, 1.08e4);
    if (!r.report.converged) std::printf("  (solve %d did not converge: %s)\n", k, r.report.message.c_str());
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  Run out{b->solve(l, 1.08e4), 0, 0};
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!out.r.report.converged) std::printf("  (did not converge: %s)\n", out.r.report.message.c_str());
  const auto c = angio::geometry::box_contraction(lac(n).mesh, out.r.displacement);
  out.eyy = c[1], out.ezz = c[2];
  return out;
}

void row(const char* mesh, const char* which, std::size_t elements, std::size_t ns, const Run& x) {
  const auto& t = x.r.times;
  std::printf("| %s | %s | %zu | %zu | %d | %d (%d) | %.1e | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n", mesh,
              which, elements, ns, x.r.report.newton_iterations, x.r.report.field_evaluations,
              x.r.report.gradient_evaluations, x.r.report.active_stress_linearisation_error, t.active_stress,
              t.assembly, t.factorisation, t.linear_solve, x.seconds, x.cpu_seconds);
}

// Time per solve against elements (5,000 sprouts) and against sprouts (784 elements): solve 2 of a
// sequence, the first warm-started one (what a run repeats), protocol defaults, AUTO solver.
void scaling_table() {
  std::printf("### Scaling: time per warm-started solve (solve 2), protocol defaults, AUTO linear solver\n\n");
  std::printf("| elements | sprouts | Newton its | linear solver | active stress | assembly | factorisation | solve | total wall | total CPU |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  auto one = [](std::array<int, 3> n, std::size_t ns) {
    const Run x = run(n, ns, 0, 320, LinearSolverKind::automatic, true, true, 2, true);
    const auto& t = x.r.times;
    std::printf("| %d | %zu | %d | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n", n[0] * n[1] * n[2], ns,
                x.r.report.newton_iterations, x.r.report.linear_solver.c_str(), t.active_stress, t.assembly,
                t.factorisation, t.linear_solve, x.seconds, x.cpu_seconds);
    std::fflush(stdout);
    return x;
  };
  std::vector<std::pair<double, double>> by_elements, by_elements_cpu, by_sprouts, by_sprouts_cpu;
  for (const auto& n : {std::array<int, 3>{28, 7, 4}, {56, 14, 4}, {56, 14, 8}, {112, 28, 8}}) {
    const Run x = one(n, 5000);
    by_elements.push_back({double(n[0] * n[1] * n[2]), x.seconds});
    by_elements_cpu.push_back({double(n[0] * n[1] * n[2]), x.cpu_seconds});
    if (n[0] == 28) by_sprouts.push_back({5000.0, x.seconds}), by_sprouts_cpu.push_back({5000.0, x.cpu_seconds});
  }
  for (std::size_t ns : {20000u, 80000u}) {
    const Run x = one({28, 7, 4}, ns);
    by_sprouts.push_back({double(ns), x.seconds});
    by_sprouts_cpu.push_back({double(ns), x.cpu_seconds});
  }
  using angio::bench::fitted_exponent;
  std::printf("\nfitted exponents (least squares of log t): elements %.2f wall / %.2f CPU, sprouts %.2f wall / %.2f CPU\n",
              fitted_exponent(by_elements), fitted_exponent(by_elements_cpu), fitted_exponent(by_sprouts),
              fitted_exponent(by_sprouts_cpu));
}

const char* kTimeHeader =
    "| mesh | solve | elements | sprouts | Newton its | field evals (with gradient) | σ_A linearisation error | "
    "active stress | assembly | factorisation | solve | total wall | total CPU |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

// The refined-mesh targets of docs/performance.md on their own: a quicker command to profile.
void refined_rows() {
  std::printf("### Time per solve (s), 56×14×8, 5000 sprouts, protocol defaults\n\n%s", kTimeHeader);
  constexpr int kSteady = 4;
  for (const auto& [which, index] : {std::pair{"first loaded", 1}, std::pair{"steady state, warm start", kSteady}}) {
    row("56×14×8 (8×)", which, 56 * 14 * 8, 5000, run({56, 14, 8}, 5000, 0, 320, LinearSolverKind::automatic, true, true, index, true));
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--scaling") == 0) return scaling_table(), 0;
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const bool solvers_only = argc > 1 && std::strcmp(argv[1], "--solvers") == 0;
  const bool skip_solvers = argc > 1 && std::strcmp(argv[1], "--no-solvers") == 0;
  const bool accuracy_only = argc > 1 && std::strcmp(argv[1], "--accuracy") == 0;
  std::printf("threads: %d\n\n", omp_get_max_threads());
  if (argc > 1 && std::strcmp(argv[1], "--refined") == 0) return refined_rows(), 0;
  if (!skip_solvers && !accuracy_only) {
    std::printf("### Linear solver and active-stress update (28×7×4, 5000 sprouts, protocol defaults: no cutoff, far field on)\n\n");
    std::printf("| linear solver | σ_A update | Newton its | field evaluations | active stress | factorisation | total | final ‖R‖/‖R0‖ |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    struct S { LinearSolverKind k; const char* name; };
    for (const auto& [k, name] : {S{LinearSolverKind::automatic, "auto"}, S{LinearSolverKind::cholmod, "cholmod"},
                                  S{LinearSolverKind::umfpack, "umfpack"}})
      for (bool frozen : {true, false}) {
        if (!frozen && k != LinearSolverKind::automatic) continue;
        const Run x = run({28, 7, 4}, 5000, 0, 320, k, frozen);
        std::printf("| %s | %s | %d | %d | %.3f | %.3f | %.3f | %.2e |\n", x.r.report.linear_solver.c_str(),
                    frozen ? "frozen, refreshed" : "every residual", x.r.report.newton_iterations,
                    x.r.report.field_evaluations, x.r.times.active_stress, x.r.times.factorisation, x.seconds,
                    x.r.report.residual_norms.empty() ? 0.0 : x.r.report.residual_norms.back());
        std::fflush(stdout);
      }
    std::printf("\n");
    if (solvers_only) return 0;
  }
  if (!accuracy_only) {
  std::printf("### Time per solve (s): protocol defaults (no cutoff, far field on)\n\n%s", kTimeHeader);
  struct M { const char* name; std::array<int, 3> n; };
  const std::vector<M> meshes = quick ? std::vector<M>{{"28×7×4", {28, 7, 4}}}
                                      : std::vector<M>{{"28×7×4", {28, 7, 4}}, {"56×14×4 (4×)", {56, 14, 4}},
                                                       {"56×14×8 (8×)", {56, 14, 8}}};
  // "steady state": solve k = 4 of a sequence with the same sprouts (what a run repeats ~46
  // times), with and without the warm start.
  constexpr int kSteady = 4;
  struct W { const char* name; int index; bool warm; };
  for (const auto& m : meshes)
    for (std::size_t ns : {5000u, 20000u})
      for (const auto& [which, index, warm] : {W{"first loaded", 1, true}, W{"steady state, cold start", kSteady, false},
                                                W{"steady state, warm start", kSteady, true}}) {
        if (m.n[0] != 28 && index != 1 && !warm) continue;
        const auto r = run(m.n, ns, 0, 320, LinearSolverKind::automatic, true, true, index, warm);
        row(m.name, which, std::size_t(m.n[0]) * m.n[1] * m.n[2], ns, r);
        std::fflush(stdout);
        if (ns == 20000 && m.n[0] == 28) {
          std::printf("\n(history of that solve:");
          for (double v : r.r.report.residual_norms) std::printf(" %.1e", v);
          std::printf(")\n\n");
        }
      }

  }
  std::printf("\n### Active-stress cutoff and far field at solve level (28×7×4, 5000 sprouts; reference: exact sum, no cutoff)\n\n");
  std::printf("| cutoff (µm) | far field | eyy | ezz | max |Δu| / max |u| | eyy rel. error | active stress (s) | solve (s) | pairs per evaluation |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const Run ref = run({28, 7, 4}, 5000, 0, 320, LinearSolverKind::automatic, true, false);
  double umax = 0;
  for (double v : ref.r.displacement) umax = std::max(umax, std::abs(v));
  struct C { double rc; bool ff; bool fast; };
  for (const auto& [rc, ff, fast] : {C{0, false, false}, C{1700, false, false}, C{2800, false, false},
                                     C{4000, false, false}, C{0, true, false}, C{2800, true, false}, C{0, true, true}}) {
    const Run x = (rc == 0 && !ff) ? ref
                                   : run({28, 7, 4}, 5000, rc, 320, LinearSolverKind::automatic, true, ff, 1, true, fast);
    double du = 0;
    for (std::size_t i = 0; i < x.r.displacement.size(); ++i)
      du = std::max(du, std::abs(x.r.displacement[i] - ref.r.displacement[i]));
    std::printf("| %s | %s | %.6e | %.6e | %.2e | %.2e | %.3f | %.3f | %llu |\n",
                rc == 0 ? "none" : std::to_string(int(rc)).c_str(), ff ? (fast ? "on, 625 µm / opening 2" : "on") : "off", x.eyy,
                x.ezz, du / umax, std::abs(x.eyy / ref.eyy - 1),
                x.r.times.active_stress, x.seconds, static_cast<unsigned long long>(x.r.report.sprout_pairs));
    std::fflush(stdout);
  }

  if (accuracy_only) return 0;
  std::printf("\n### Fibre rule size (28×7×4, 5000 sprouts, protocol defaults: no cutoff, far field on)\n\n");
  std::printf("| rule points | eyy | ezz | assembly (s) | total (s) |\n|---|---|---|---|---|\n");
  for (std::size_t q : {80u, 320u, 1280u}) {
    const Run x = run({28, 7, 4}, 5000, 0, q);
    std::printf("| %zu | %.6e | %.6e | %.3f | %.3f |\n", q, x.eyy, x.ezz,
                x.r.times.assembly, x.seconds);
    std::fflush(stdout);
  }
  return 0;
}
