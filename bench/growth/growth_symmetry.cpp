// Axis-symmetry probe of growth alone (no mechanics): on a gel that is symmetric under x <-> y,
// the length-weighted histograms of the angle to x and of the angle to y must agree within seed
// noise. Prints, per 10° bin, the mean over seeds of both histograms, their paired difference and
// its standard error, for the grown network, the initial fragments and the fibril field (nodal
// and interpolated at random points). Switches turn parts of the growth off to narrow a bias down.
//   usage: growth_symmetry [--div NX NY NZ] [--size X Y Z] [--seeds N] [--first-seed S]
//                          [--t-end DAYS] [--fibril-weight W] [--no-branch] [--no-anastomosis]
//                          [--walls] [--no-sign-follow] [--fragments N]
//                          [--antithetic]
// --walls makes z_min a mesh boundary too; --antithetic also grows each realisation's x <-> y
// mirror image (and then grows the realisation itself with the stream 1000000 + seed, the same
// for both, so "grown network" is that run).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"
#include "growth_service/growth_model.hpp"

using namespace angio;
using growth::BoundaryKind;
using geometry::Vec3;

namespace {

constexpr int kBins = 9;

int bin_of(const Vec3& d, int axis) {
  const double n = d.norm();
  if (!(n > 0)) return -1;
  const double a = std::acos(std::min(1.0, std::abs(d(axis)) / n)) * 180 / std::numbers::pi;
  return std::min(kBins - 1, int(a / 10));
}

struct Hist {
  std::vector<double> h = std::vector<double>(kBins, 0.0);
  double total = 0;
  void add(const Vec3& d, int axis, double w) {
    const int b = bin_of(d, axis);
    if (b < 0) return;
    h[b] += w;
    total += w;
  }
  std::vector<double> fractions() const {
    std::vector<double> f = h;
    if (total > 0)
      for (double& v : f) v /= total;
    return f;
  }
};

// Per seed, per axis (0 = x, 1 = y, 2 = z): the fraction per bin.
using Sample = std::array<std::vector<double>, 3>;

void report(const char* title, const std::vector<Sample>& s) {
  const std::size_t n = s.size();
  std::printf("\n-- %s (%zu seeds): mean fraction per 10-degree bin; d = x - y paired, SE over seeds\n", title, n);
  std::printf("%8s %8s %8s %8s %9s %8s %6s\n", "bin", "x", "y", "z", "d(x-y)", "SE", "d/SE");
  for (int b = 0; b < kBins; ++b) {
    double mx = 0, my = 0, mz = 0, md = 0;
    for (const auto& r : s) mx += r[0][b], my += r[1][b], mz += r[2][b], md += r[0][b] - r[1][b];
    mx /= n, my /= n, mz /= n, md /= n;
    double v = 0;
    for (const auto& r : s) v += std::pow(r[0][b] - r[1][b] - md, 2);
    const double se = n > 1 ? std::sqrt(v / (n - 1) / n) : 0;
    std::printf("%3d-%2d   %8.4f %8.4f %8.4f %+9.4f %8.4f %+6.1f\n", 10 * b, 10 * b + 10, mx, my, mz, md, se,
                se > 0 ? md / se : 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::array<int, 3> div{14, 14, 4};
  Vec3 size(5000, 5000, 1500);
  int seeds = 7;
  std::uint64_t first = 1;
  double t_end = 6.0;
  double fibril_weight = -1;
  bool no_branch = false, no_anast = false, walls = false, no_sign = false;
  std::size_t fragments_n = 0;
  bool antithetic = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--div" && i + 3 < argc) for (int d = 0; d < 3; ++d) div[d] = std::stoi(argv[++i]);
    else if (a == "--size" && i + 3 < argc) for (int d = 0; d < 3; ++d) size(d) = std::stod(argv[++i]);
    else if (a == "--seeds" && i + 1 < argc) seeds = std::stoi(argv[++i]);
    else if (a == "--first-seed" && i + 1 < argc) first = std::stoull(argv[++i]);
    else if (a == "--t-end" && i + 1 < argc) t_end = std::stod(argv[++i]);
    else if (a == "--fibril-weight" && i + 1 < argc) fibril_weight = std::stod(argv[++i]);
    else if (a == "--no-branch") no_branch = true;
    else if (a == "--no-anastomosis") no_anast = true;
    else if (a == "--walls") walls = true;
    else if (a == "--no-sign-follow") no_sign = true;
    else if (a == "--antithetic") antithetic = true;
    else if (a == "--fragments" && i + 1 < argc) fragments_n = std::stoul(argv[++i]);
    else {
      std::fprintf(stderr, "growth_symmetry: unknown argument %s (see the source header)\n", a.c_str());
      return 2;
    }
  }
  if (antithetic && (div[0] != div[1] || size(0) != size(1))) {
    std::fprintf(stderr, "growth_symmetry: --antithetic needs a square gel and mesh (NX = NY, X = Y)\n");
    return 2;
  }
  const auto mesh = geometry::make_box_mesh(Vec3::Zero(), size, div);
  // x_min, y_min clamped and the max faces symmetry planes: mesh boundaries; z_min the free surface.
  std::map<std::string, BoundaryKind> kinds;
  for (const char* f : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}) kinds[f] = BoundaryKind::Mesh;
  if (!walls) kinds["z_min"] = BoundaryKind::Construct;
  growth::GrowthParameters p = growth::parameters_from_proto(protocol::default_growth_config());
  if (fibril_weight >= 0) p.fibril_weight = fibril_weight;
  if (no_branch) p.branch_rate = 0, p.initial_branch_probability = 0;
  if (no_anast) p.anastomosis_distance = 0;
  if (no_sign) p.fibril_sign_follows_parent = false;
  if (fragments_n > 0) p.fragment_count = fragments_n;
  std::printf("mesh %dx%dx%d over %.0fx%.0fx%.0f um, t_end %.2f d, fibril weight %.1f, branching %s, anastomosis "
              "%s, z_min %s\n",
              div[0], div[1], div[2], size(0), size(1), size(2), t_end, p.fibril_weight, no_branch ? "off" : "on",
              no_anast ? "off" : "on", walls ? "wall" : "free");

  std::vector<Sample> grown, fragments, nodal, interpolated, antithetic_pairs;
  std::vector<double> times;
  for (double t : growth::published_step_times(6.0))
    if (t < t_end - 1e-12) times.push_back(t);
  times.push_back(t_end);
  for (int k = 0; k < seeds; ++k) {
    growth::GrowthModel m(mesh, kinds, p, first + k);
    m.initialise();
    Sample fr, nd, ip;
    {
      std::array<Hist, 3> h;
      const auto& net = m.network();
      for (std::uint32_t s = 0; s < net.fragments; ++s) {
        const Vec3 d = net.points[net.segments[s][1]] - net.points[net.segments[s][0]];
        for (int a = 0; a < 3; ++a) h[a].add(d, a, d.norm());
      }
      for (int a = 0; a < 3; ++a) fr[a] = h[a].fractions();
    }
    {
      std::array<Hist, 3> h;
      for (const auto& t : m.ecm().fibrils())
        for (int a = 0; a < 3; ++a) h[a].add(t, a, 1);
      for (int a = 0; a < 3; ++a) nd[a] = h[a].fractions();
    }
    {
      // Eq. (1) at random points (a separate stream, so the model's own stream is untouched).
      growth::Random rng(1000003 + k);
      std::array<Hist, 3> h;
      for (int i = 0; i < 200000; ++i) {
        Vec3 x;
        for (int d = 0; d < 3; ++d) x(d) = rng.uniform() * size(d);
        const auto loc = m.locator().locate(x);
        if (!loc) continue;
        const Vec3 t = m.ecm().fibril_at(mesh.elements[loc->element], geometry::hex8_shape(loc->xi));
        for (int a = 0; a < 3; ++a) h[a].add(t, a, 1);
      }
      for (int a = 0; a < 3; ++a) ip[a] = h[a].fractions();
    }
    auto grow_all = [&](growth::GrowthModel& g) {
      double t = 0;
      for (double t1 : times) g.grow(t, t1), t = t1;
      Sample out;
      std::array<Hist, 3> h;
      const auto& net = g.network();
      for (std::uint32_t s = 0; s < net.segments.size(); ++s) {
        const Vec3 d = net.points[net.segments[s][1]] - net.points[net.segments[s][0]];
        for (int a = 0; a < 3; ++a) h[a].add(d, a, d.norm());
      }
      for (int a = 0; a < 3; ++a) out[a] = h[a].fractions();
      return out;
    };
    if (antithetic) {
      // The same realisation and its x <-> y mirror image, grown with the same random stream:
      // with rules that treat x and y alike the pair's x - y differences cancel up to the
      // divergence that rounding starts, so their mean estimates a rule-made bias with far less
      // realisation noise than independent seeds.
      const auto theta = m.ecm().fibrils();
      const int nx = div[0] + 1, ny = div[1] + 1;
      std::vector<Vec3> mirrored(theta.size());
      for (std::size_t n = 0; n < theta.size(); ++n) {
        const int i = int(n % nx), j = int(n / nx % ny), kk = int(n / (nx * ny));
        mirrored[std::size_t(j + nx * (i + ny * kk))] = Vec3(theta[n](1), theta[n](0), theta[n](2));
      }
      growth::GrowthModel ga(mesh, kinds, p, 1000000 + first + k), gb(mesh, kinds, p, 1000000 + first + k);
      ga.ecm().set_fibrils(theta);
      gb.ecm().set_fibrils(mirrored);
      const auto& net = m.network();
      auto sw = [](const Vec3& v) { return Vec3(v(1), v(0), v(2)); };
      for (std::uint32_t s = 0; s < net.fragments; ++s) {
        const Vec3 p0 = net.points[net.segments[s][0]], p1 = net.points[net.segments[s][1]];
        ga.add_fragment(p0, p1);
        gb.add_fragment(sw(p0), sw(p1));
      }
      const Sample sa = grow_all(ga), sb = grow_all(gb);
      Sample pair;  // x: mean of A's x and B's x; y likewise: d = (dA + dB) / 2
      for (int a = 0; a < 3; ++a) {
        pair[a].resize(kBins);
        for (int b = 0; b < kBins; ++b) pair[a][b] = 0.5 * (sa[a][b] + sb[a][b]);
      }
      std::printf("seed %llu pair: 20-30 A x %.4f y %.4f, B x %.4f y %.4f\n", (unsigned long long)(first + k),
                  sa[0][2], sa[1][2], sb[0][2], sb[1][2]);
      antithetic_pairs.push_back(pair);
      grown.push_back(sa), fragments.push_back(fr), nodal.push_back(nd), interpolated.push_back(ip);
      continue;
    }
    const Sample gr = grow_all(m);
    const auto st = m.statistics();
    std::printf("seed %llu: %u fragments, %u segments, %.0f um, %u branches, %u anastomoses; grown 20-30: x %.4f y "
                "%.4f, 80-90: x %.4f y %.4f\n",
                (unsigned long long)(first + k), st.fragments, st.segments, st.total_length, st.branch_points,
                st.anastomoses, gr[0][2], gr[1][2], gr[0][8], gr[1][8]);
    std::fflush(stdout);
    grown.push_back(gr), fragments.push_back(fr), nodal.push_back(nd), interpolated.push_back(ip);
  }
  report("grown network, whole gel", grown);
  if (antithetic) report("antithetic pairs (realisation + its mirror image), whole gel", antithetic_pairs);
  report("initial fragments", fragments);
  report("nodal fibrils", nodal);
  report("interpolated fibril field, 200k random points", interpolated);
  return 0;
}
