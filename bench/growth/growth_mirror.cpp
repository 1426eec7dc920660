// Mirror probe: grows one network (A) and its x <-> y mirror image (B: fibrils and fragments
// reflected across the plane x = y) with the same random stream, and reports after every step the
// largest distance between A's points, mirrored, and B's. Growth rules that treat x and y alike
// give B = mirror(A) to rounding; the first step with a real difference shows where they do not.
//   usage: growth_mirror [--div NX NY NZ] [--seed S] [--steps N] [--no-branch] [--no-anastomosis]
//                        [--fibril-weight W]
#include <cstdio>
#include <string>
#include <vector>

#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"
#include "growth_service/growth_model.hpp"

using namespace angio;
using growth::BoundaryKind;
using geometry::Vec3;

namespace {
Vec3 swap_xy(const Vec3& v) { return {v(1), v(0), v(2)}; }
}  // namespace

int main(int argc, char** argv) {
  std::array<int, 3> div{14, 14, 4};
  std::uint64_t seed = 1;
  int steps = 46;
  growth::GrowthParameters p = growth::parameters_from_proto(protocol::default_growth_config());
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--div" && i + 3 < argc) for (int d = 0; d < 3; ++d) div[d] = std::stoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::stoull(argv[++i]);
    else if (a == "--steps" && i + 1 < argc) steps = std::stoi(argv[++i]);
    else if (a == "--fibril-weight" && i + 1 < argc) p.fibril_weight = std::stod(argv[++i]);
    else if (a == "--no-branch") p.branch_rate = 0, p.initial_branch_probability = 0;
    else if (a == "--no-anastomosis") p.anastomosis_distance = 0;
    else {
      std::fprintf(stderr, "growth_mirror: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (div[0] != div[1]) {
    std::fprintf(stderr, "growth_mirror: needs NX = NY\n");
    return 2;
  }
  const auto mesh = geometry::make_box_mesh(Vec3::Zero(), Vec3(5000, 5000, 1500), div);
  std::map<std::string, BoundaryKind> kinds;
  for (const char* f : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}) kinds[f] = BoundaryKind::Mesh;
  kinds["z_min"] = BoundaryKind::Construct;

  // One realisation (fibrils, fragments) from the model's own seeding.
  growth::GrowthModel src(mesh, kinds, p, seed);
  src.initialise();
  const auto theta = src.ecm().fibrils();
  const int nx = div[0] + 1, ny = div[1] + 1;
  std::vector<Vec3> mirrored(theta.size());
  for (std::size_t n = 0; n < theta.size(); ++n) {
    const int i = int(n % nx), j = int(n / nx % ny), k = int(n / (nx * ny));
    mirrored[std::size_t(j + nx * (i + ny * k))] = swap_xy(theta[n]);
  }
  growth::GrowthModel a(mesh, kinds, p, seed + 1000), b(mesh, kinds, p, seed + 1000);
  a.ecm().set_fibrils(theta);
  b.ecm().set_fibrils(mirrored);
  const auto& net0 = src.network();
  for (std::uint32_t s = 0; s < net0.fragments; ++s) {
    const Vec3 p0 = net0.points[net0.segments[s][0]], p1 = net0.points[net0.segments[s][1]];
    a.add_fragment(p0, p1);
    b.add_fragment(swap_xy(p0), swap_xy(p1));
  }
  const auto times = growth::published_step_times(6.0);
  double t = 0;
  for (int n = 0; n < steps && n < int(times.size()); ++n) {
    a.grow(t, times[n]);
    b.grow(t, times[n]);
    t = times[n];
    const auto& na = a.network();
    const auto& nb = b.network();
    double worst = 0;
    std::size_t worst_point = 0;
    const std::size_t np = std::min(na.points.size(), nb.points.size());
    for (std::size_t i = 0; i < np; ++i) {
      const double d = (swap_xy(na.points[i]) - nb.points[i]).norm();
      if (d > worst) worst = d, worst_point = i;
    }
    std::printf("step %2d day %.3f: points A %zu B %zu, segments A %zu B %zu, max |mirror(A) - B| = %.3g um at "
                "point %zu\n",
                n + 1, t, na.points.size(), nb.points.size(), na.segments.size(), nb.segments.size(), worst,
                worst_point);
    if (worst > 1e-6 || na.points.size() != nb.points.size()) {
      std::size_t first = 0;
      while (first < np && (swap_xy(na.points[first]) - nb.points[first]).norm() <= 1e-6) ++first;
      for (std::size_t i = first >= 2 ? first - 2 : 0; i < std::min(np, first + 3); ++i) {
        const Vec3 pa = na.points[i], pb = nb.points[i];
        std::printf("  point %zu: A (%.9f %.9f %.9f)  mirror(B) (%.9f %.9f %.9f)\n", i, pa(0), pa(1), pa(2), pb(1),
                    pb(0), pb(2));
      }
      std::printf("  fusions A %u B %u, branches A %u B %u\n", a.statistics().anastomoses, b.statistics().anastomoses,
                  a.statistics().branch_points, b.statistics().branch_points);
      break;
    }
  }
  return 0;
}
