// Growth benchmark (issue 4): time of one growth step and of the whole 46-step, 6-day growth
// without mechanics on the 784-element gel mesh (28×7×4, 10250×2750×1500 µm, LAC boundaries)
// with the default seeding (≈2,114 fragments) and with 10× that. Prints per-step statistics.
//   usage: growth_bench [--quiet] [--seed N] [--delta UM] [--single]
// --delta sets the anastomosis distance (the released code's effective 5 µm, say); --single skips
// the 10× run.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <string>

#include "growth_service/growth_model.hpp"
#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"

using namespace angio;
using growth::BoundaryKind;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(double seeding_factor, std::uint64_t seed, bool quiet, double delta) {
  const auto mesh = geometry::make_box_mesh(geometry::Vec3(0, 0, 0), geometry::Vec3(10250, 2750, 1500), {28, 7, 4});
  const std::map<std::string, BoundaryKind> lac{{"x_min", BoundaryKind::Mesh},      {"y_min", BoundaryKind::Construct},
                                                {"z_min", BoundaryKind::Construct}, {"x_max", BoundaryKind::Mesh},
                                                {"y_max", BoundaryKind::Mesh},      {"z_max", BoundaryKind::Mesh}};
  growth::GrowthParameters p = growth::parameters_from_proto(protocol::default_growth_config());
  p.seeding_density_per_ml *= seeding_factor;
  if (delta >= 0) p.anastomosis_distance = delta;
  auto t0 = std::chrono::steady_clock::now();
  growth::GrowthModel m(mesh, lac, p, seed);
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

}  // namespace

int main(int argc, char** argv) {
  bool quiet = false;
  std::uint64_t seed = 1;
  double delta = -1;
  bool single = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quiet")) quiet = true;
    else if (!std::strcmp(argv[i], "--single")) single = true;
    else if (!std::strcmp(argv[i], "--delta") && i + 1 < argc) delta = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) seed = std::stoull(argv[++i]);
    else {
      std::fprintf(stderr, "usage: growth_bench [--quiet] [--seed N] [--delta UM] [--single]\n");
      return 2;
    }
  }
  run(1.0, seed, quiet, delta);
  if (!single) run(10.0, seed, true, delta);
  return 0;
}
