// Growth benchmark (issue 4): time of one growth step and of the whole 46-step, 6-day growth
// without mechanics on the 784-element gel mesh (28×7×4, 10250×2750×1500 µm, LAC boundaries)
// with the default seeding (≈2,114 fragments) and with 10× that. Prints per-step statistics.
//   usage: growth_bench [--quiet] [--seed N] [--delta UM] [--single] [--scaling]
// --delta sets the anastomosis distance (the released code's effective 5 µm, say); --single skips
// the 10× run. --scaling prints the coupled step's cost against elements and against sprouts
// (docs/performance.md): each step as in a coupled run, the gel's deformation applied and then
// the growth, with a synthetic deformation in place of the mechanics.
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <string>

#include "bench/fitted_exponent.hpp"
#include "growth_service/growth_model.hpp"
#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"

using namespace angio;
using growth::BoundaryKind;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The LAC gel's boundary kinds for growth: walls where the gel is held or mirrored, free faces
// where tips continue along them.
std::map<std::string, BoundaryKind> lac_boundaries() {
  return {{"x_min", BoundaryKind::Mesh}, {"y_min", BoundaryKind::Construct}, {"z_min", BoundaryKind::Construct},
          {"x_max", BoundaryKind::Mesh}, {"y_max", BoundaryKind::Mesh},      {"z_max", BoundaryKind::Mesh}};
}

void run(double seeding_factor, std::uint64_t seed, bool quiet, double delta) {
  const auto mesh = geometry::make_box_mesh(geometry::Vec3(0, 0, 0), geometry::Vec3(10250, 2750, 1500), {28, 7, 4});
  growth::GrowthParameters p = growth::parameters_from_proto(protocol::default_growth_config());
  p.seeding_density_per_ml *= seeding_factor;
  if (delta >= 0) p.anastomosis_distance = delta;
  auto t0 = std::chrono::steady_clock::now();
  growth::GrowthModel m(mesh, lac_boundaries(), p, seed);
  m.initialise();
  const double t_init = seconds_since(t0);
  const auto times = growth::published_step_times(6.0);
  std::printf("\n== seeding %.0f x default: %u fragments, seed %llu; initialise %.4f s\n", seeding_factor,
              m.statistics().fragments, (unsigned long long)seed, t_init);
  if (!quiet) std::printf("%4s %7s %10s %8s %9s %12s %8s %7s %9s %10s\n", "step", "day", "step_ms", "tips", "segments",
                          "length_um", "branch", "anast", "free_end", "mean_phi");
  double total = 0, slowest = 0;
  double t = 0;
  const std::clock_t cpu0 = std::clock();
  for (std::size_t n = 0; n < times.size(); ++n) {
    t0 = std::chrono::steady_clock::now();
    m.grow(t, times[n]);
    const double dt = seconds_since(t0);
    total += dt;
    slowest = std::max(slowest, dt);
    t = times[n];
    if (!quiet || n + 1 == times.size()) {
      const auto s = m.statistics();
      std::printf("%4zu %7.4f %10.3f %8u %9u %12.1f %8u %7u %9u %10.6f\n", n + 1, t, 1e3 * dt, s.active_tips,
                  s.segments, s.total_length, s.branch_points, s.anastomoses, s.free_ends, s.mean_phi);
    }
  }
  const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;  // excludes printing only roughly
  const auto s = m.statistics();
  std::printf("whole growth (%zu steps, no mechanics): %.3f s wall (%.3f s CPU incl. statistics); mean step %.2f ms, "
              "slowest step %.2f ms\n",
              times.size(), total, cpu, 1e3 * total / times.size(), 1e3 * slowest);
  t0 = std::chrono::steady_clock::now();
  const auto st = m.statistics();
  const double t_stats = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const std::string cp = m.checkpoint();
  const double t_cp = seconds_since(t0);
  std::printf("statistics %.2f ms, checkpoint %.2f ms (%.1f MB)\n", 1e3 * t_stats, 1e3 * t_cp, cp.size() / 1e6);
  std::printf("day 6: active tips %u, stress sprouts %u, segments %u, total length %.0f um, branch points %u, "
              "anastomoses %u, free ends %u, mean phi %.5f\n",
              s.active_tips, s.stress_sprouts, s.segments, s.total_length, s.branch_points, s.anastomoses, s.free_ends,
              s.mean_phi);
  std::printf("alignment (10 deg bins, imaged region):");
  for (double h : st.alignment_histogram) std::printf(" %.3f", h);
  std::printf("\n");
}

// The LAC gel contracting across x by ε(t) = 0.15 t/6 d, homogeneously, about its symmetry
// planes (y = 2750, z = 1500): u = −ε (0, y − 2750, z − 1500), F = diag(1, 1 − ε, 1 − ε). The
// coupled step's work does not depend on the field's shape, only on the mesh and the network.
growth::Kinematics contraction(const geometry::HexMesh& mesh, double eps, const std::vector<double>& previous) {
  growth::Kinematics k;
  const std::size_t nn = mesh.node_count();
  k.displacement.resize(3 * nn);
  k.deformation_gradient.assign(9 * nn, 0.0);
  k.jacobian.assign(nn, (1 - eps) * (1 - eps));
  for (std::size_t j = 0; j < nn; ++j) {
    const auto& x = mesh.nodes[j];
    k.displacement[3 * j] = 0;
    k.displacement[3 * j + 1] = -eps * (x(1) - 2750);
    k.displacement[3 * j + 2] = -eps * (x(2) - 1500);
    k.deformation_gradient[9 * j] = 1;
    k.deformation_gradient[9 * j + 4] = k.deformation_gradient[9 * j + 8] = 1 - eps;
  }
  k.displacement_increment.resize(3 * nn);
  for (std::size_t i = 0; i < 3 * nn; ++i) k.displacement_increment[i] = k.displacement[i] - previous[i];
  return k;
}

struct CoupledRun {
  std::size_t elements;
  double seeding;
  std::uint32_t sprouts, segments;  // stress sprouts and segments at day 6
  double mean_step, last_step, cpu;
};

CoupledRun coupled(std::array<int, 3> div, double seeding_factor, std::uint64_t seed) {
  const auto mesh = geometry::make_box_mesh(geometry::Vec3(0, 0, 0), geometry::Vec3(10250, 2750, 1500), div);
  growth::GrowthParameters p = growth::parameters_from_proto(protocol::default_growth_config());
  p.seeding_density_per_ml *= seeding_factor;
  growth::GrowthModel m(mesh, lac_boundaries(), p, seed);
  m.initialise();
  const auto times = growth::published_step_times(6.0);
  std::vector<double> u(3 * mesh.node_count(), 0.0);
  double t = 0, total = 0, last = 0;
  const std::clock_t cpu0 = std::clock();
  for (double next : times) {
    const auto t0 = std::chrono::steady_clock::now();
    m.grow(t, next);
    const auto k = contraction(mesh, 0.15 * next / 6.0, u);
    m.apply_kinematics(k);
    u = k.displacement;
    last = seconds_since(t0);
    total += last;
    t = next;
  }
  const auto st = m.statistics();
  return {mesh.element_count(), seeding_factor, st.stress_sprouts, st.segments, total / times.size(), last,
          double(std::clock() - cpu0) / CLOCKS_PER_SEC};
}

void scaling(std::uint64_t seed) {
  std::printf("### Scaling: growth's coupled step (grow, then the gel's deformation applied), 46 published steps, one thread\n\n");
  std::printf("| elements | seeding × default | stress sprouts at day 6 | segments at day 6 | mean step (s) | last step (s) | whole run CPU (s) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  std::vector<std::pair<double, double>> by_elements, by_sprouts, by_segments;
  auto row = [](const CoupledRun& r) {
    std::printf("| %zu | %.1f | %u | %u | %.4f | %.4f | %.2f |\n", r.elements, r.seeding, r.sprouts, r.segments,
                r.mean_step, r.last_step, r.cpu);
    std::fflush(stdout);
  };
  for (const auto& div : {std::array<int, 3>{28, 7, 4}, {56, 14, 4}, {56, 14, 8}, {112, 28, 8}}) {
    const CoupledRun r = coupled(div, 1.0, seed);
    row(r);
    by_elements.push_back({double(r.elements), r.mean_step});
    if (div[0] == 28) by_sprouts.push_back({double(r.sprouts), r.mean_step}), by_segments.push_back({double(r.segments), r.mean_step});
  }
  for (double f : {0.5, 2.0, 8.0}) {
    const CoupledRun r = coupled({28, 7, 4}, f, seed);
    row(r);
    by_sprouts.push_back({double(r.sprouts), r.mean_step});
    by_segments.push_back({double(r.segments), r.mean_step});
  }
  // Anastomosis caps the tips: more seeding makes the network, not the sprouts, grow, so the
  // step's cost is read against the segments; against the sprouts it looks steeper than it is.
  std::printf("\nfitted exponents (least squares of log t, mean step): elements %.2f, day-6 segments %.2f, "
              "day-6 stress sprouts %.2f\n",
              bench::fitted_exponent(by_elements), bench::fitted_exponent(by_segments),
              bench::fitted_exponent(by_sprouts));
}

}  // namespace

int main(int argc, char** argv) {
  bool quiet = false;
  std::uint64_t seed = 1;
  double delta = -1;
  bool single = false, scaling_table = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quiet")) quiet = true;
    else if (!std::strcmp(argv[i], "--scaling")) scaling_table = true;
    else if (!std::strcmp(argv[i], "--single")) single = true;
    else if (!std::strcmp(argv[i], "--delta") && i + 1 < argc) delta = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) seed = std::stoull(argv[++i]);
    else {
      std::fprintf(stderr, "usage: growth_bench [--quiet] [--seed N] [--delta UM] [--single] [--scaling]\n");
      return 2;
    }
  }
  if (scaling_table) return scaling(seed), 0;
  run(1.0, seed, quiet, delta);
  if (!single) run(10.0, seed, true, delta);
  return 0;
}
