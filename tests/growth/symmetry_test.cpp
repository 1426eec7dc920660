// x <-> y symmetry of growth on a square gel (docs/growth.md, "x <-> y symmetry on a square gel").
//
// The gel 5000 × 5000 × 1500 µm in 14 × 14 × 4 elements, x_min and y_min clamped, symmetry planes
// at the max faces, z_min free, is the same under x <-> y, so the length-weighted histograms of
// the angle to x and of the angle to y must agree in expectation. A single seed does not show
// that: its network inherits the anisotropy of its own ~1100 random nodal fibrils (seed-to-seed SD
// of the x - y difference ≈ 0.008 per 10° bin at day 6), which is how a square gel came to look
// "y-aligned" in seeds 1-7. So the tests take apart the two ways a real asymmetry could enter:
//   1. seeding (nodal fibrils, fragments): many seeds, cheap, x against y per bin;
//   2. the growth rules: each realisation is grown next to its mirror image (fibrils and fragments
//      reflected across x = y) with the same random stream. Rules that treat x and y alike make B
//      the mirror image of A up to rounding, so the pair mean of the two x - y differences cancels
//      the realisation and keeps only what the rules add. A control with a fibril field stretched
//      along x shows that the statistic sees a bias far smaller than the reported one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "growth_service/alignment.hpp"
#include "growth_service/growth_model.hpp"
#include "growth_test_util.hpp"

namespace angio::growth {
namespace {

constexpr int kBins = 9;  // 10° bins over 0-90°
using Histogram = std::array<double, kBins>;
struct AxisHistograms {
  Histogram x{}, y{};
};

geometry::HexMesh square_gel() {
  return geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(5000, 5000, 1500), {14, 14, 4});
}

std::map<std::string, BoundaryKind> square_gel_boundaries() {
  std::map<std::string, BoundaryKind> k;
  for (const char* f : {"x_min", "y_min", "x_max", "y_max", "z_max"}) k[f] = BoundaryKind::Mesh;  // clamped, symmetry
  k["z_min"] = BoundaryKind::Construct;                                                         // free surface
  return k;
}

Vec3 swap_xy(const Vec3& v) { return {v(1), v(0), v(2)}; }

int bin_of(const Vec3& d, int axis) {
  const double a = std::acos(std::min(1.0, std::abs(d(axis)) / d.norm())) * 180 / std::numbers::pi;
  return std::min(kBins - 1, int(a / 10));
}

// Fractions per bin of the angle to x and to y, each direction weighted by `weight`.
template <class Directions>
AxisHistograms axis_histograms(const Directions& directions) {
  AxisHistograms h;
  double total = 0;
  for (const auto& [d, w] : directions) {
    if (!(d.norm() > 0)) continue;
    h.x[bin_of(d, 0)] += w;
    h.y[bin_of(d, 1)] += w;
    total += w;
  }
  for (int b = 0; b < kBins; ++b) h.x[b] /= total, h.y[b] /= total;
  return h;
}

AxisHistograms network_histograms(const VesselNetwork& net, std::size_t segments) {
  std::vector<std::pair<Vec3, double>> d;
  for (std::size_t s = 0; s < segments; ++s) {
    const Vec3 v = net.points[net.segments[s][1]] - net.points[net.segments[s][0]];
    d.emplace_back(v, v.norm());
  }
  return axis_histograms(d);
}

AxisHistograms fibril_histograms(const std::vector<Vec3>& theta) {
  std::vector<std::pair<Vec3, double>> d;
  for (const auto& t : theta) d.emplace_back(t, 1.0);
  return axis_histograms(d);
}

Histogram x_minus_y(const AxisHistograms& h) {
  Histogram d;
  for (int b = 0; b < kBins; ++b) d[b] = h.x[b] - h.y[b];
  return d;
}

struct BinStatistics {
  Histogram mean{}, se{};
  double max_abs_t = 0;
  int worst_bin = 0;
};

// Mean over samples and its standard error, per bin.
BinStatistics statistics(const std::vector<Histogram>& samples) {
  BinStatistics s;
  const double n = double(samples.size());
  for (int b = 0; b < kBins; ++b) {
    double m = 0, v = 0;
    for (const auto& x : samples) m += x[b];
    m /= n;
    for (const auto& x : samples) v += (x[b] - m) * (x[b] - m);
    s.mean[b] = m;
    s.se[b] = std::sqrt(v / (n - 1) / n);
    const double t = s.se[b] > 0 ? std::abs(m) / s.se[b] : (m == 0 ? 0.0 : INFINITY);
    if (t > s.max_abs_t) s.max_abs_t = t, s.worst_bin = b;
  }
  return s;
}

void print(const char* title, const BinStatistics& s) {
  std::printf("%s: mean x - y per 10-degree bin (SE)\n ", title);
  for (int b = 0; b < kBins; ++b) std::printf(" %+.5f(%.5f)", s.mean[b], s.se[b]);
  std::printf("\n  max |mean|/SE %.2f in bin %d-%d\n", s.max_abs_t, 10 * s.worst_bin, 10 * s.worst_bin + 10);
}

std::vector<double> steps_to(double t_end) {
  std::vector<double> t;
  for (double s : published_step_times(6.0))
    if (s < t_end - 1e-12) t.push_back(s);
  t.push_back(t_end);
  return t;
}

// Fibrils of a structured (NX = NY) mesh reflected across x = y: node (i, j, k) takes the swapped
// direction of node (j, i, k).
std::vector<Vec3> mirrored_fibrils(const std::vector<Vec3>& theta, const geometry::HexMesh& mesh) {
  const int nx = mesh.divisions[0] + 1, ny = mesh.divisions[1] + 1;
  std::vector<Vec3> out(theta.size());
  for (std::size_t n = 0; n < theta.size(); ++n) {
    const int i = int(n % nx), j = int(n / nx % ny), k = int(n / (nx * ny));
    out[std::size_t(j + nx * (i + ny * k))] = swap_xy(theta[n]);
  }
  return out;
}

struct PairResult {
  Histogram single;  // x - y of the realisation alone
  Histogram pair;    // mean of the realisation's and its mirror image's x - y
};

// Grows realisation `seed` of the square gel and its mirror image to t_end with one random
// stream; `stretch_x` (1 = none) scales the fibrils' x component before both runs (the control).
PairResult grow_mirror_pair(std::uint64_t seed, double t_end, double stretch_x = 1.0) {
  const auto mesh = square_gel();
  const auto kinds = square_gel_boundaries();
  const GrowthParameters p = test::default_parameters();
  GrowthModel source(mesh, kinds, p, seed);
  source.initialise();
  std::vector<Vec3> theta = source.ecm().fibrils();
  std::vector<Vec3> mirrored = mirrored_fibrils(theta, mesh);
  for (auto* field : {&theta, &mirrored})
    for (auto& t : *field) t(0) *= stretch_x;
  GrowthModel a(mesh, kinds, p, seed + 7919), b(mesh, kinds, p, seed + 7919);
  a.ecm().set_fibrils(theta);
  b.ecm().set_fibrils(mirrored);
  const auto& net = source.network();
  for (std::uint32_t s = 0; s < net.fragments; ++s) {
    const Vec3 p0 = net.points[net.segments[s][0]], p1 = net.points[net.segments[s][1]];
    a.add_fragment(p0, p1);
    b.add_fragment(swap_xy(p0), swap_xy(p1));
  }
  double t = 0;
  for (double t1 : steps_to(t_end)) {
    a.grow(t, t1);
    b.grow(t, t1);
    t = t1;
  }
  const Histogram da = x_minus_y(network_histograms(a.network(), a.network().segments.size()));
  const Histogram db = x_minus_y(network_histograms(b.network(), b.network().segments.size()));
  PairResult r;
  for (int k = 0; k < kBins; ++k) r.single[k] = da[k], r.pair[k] = 0.5 * (da[k] + db[k]);
  return r;
}

// Seeding: the nodal fibrils (uniform on the sphere, one per node) and the fragments (along the
// interpolated fibril, Eq. 1) put the same share of directions at each angle to x as to y, and
// the share the isotropic law cos θ1 - cos θ2 gives.
TEST(GrowthSymmetry, SeedingTreatsXAndYAlikeOnASquareGel) {
  const auto mesh = square_gel();
  const auto kinds = square_gel_boundaries();
  const auto iso = isotropic_alignment(10);
  std::vector<Histogram> fibril_d, fragment_d, fibril_x_iso, fibril_y_iso;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    GrowthModel m(mesh, kinds, test::default_parameters(), seed);
    m.initialise();
    const auto f = fibril_histograms(m.ecm().fibrils());
    fibril_d.push_back(x_minus_y(f));
    fragment_d.push_back(x_minus_y(network_histograms(m.network(), m.network().fragments)));
    Histogram xi, yi;
    for (int b = 0; b < kBins; ++b) xi[b] = f.x[b] - iso[b], yi[b] = f.y[b] - iso[b];
    fibril_x_iso.push_back(xi);
    fibril_y_iso.push_back(yi);
  }
  // 40 seeds, 39 dof: |t| > 4 has probability 3e-4 per bin for an unbiased quantity.
  const auto fd = statistics(fibril_d), gd = statistics(fragment_d);
  const auto fx = statistics(fibril_x_iso), fy = statistics(fibril_y_iso);
  print("nodal fibrils, 40 seeds", fd);
  print("initial fragments, 40 seeds", gd);
  EXPECT_LT(fd.max_abs_t, 4.0);
  EXPECT_LT(gd.max_abs_t, 4.0);
  EXPECT_LT(fx.max_abs_t, 4.0) << "angle to x of the nodal fibrils differs from the isotropic law";
  EXPECT_LT(fy.max_abs_t, 4.0) << "angle to y of the nodal fibrils differs from the isotropic law";
}

struct PairStatistics {
  BinStatistics single, pair;
  bool pairs_pass = true;  // |pair mean| < 4 SE in every bin
};

// `pairs` realisations (seeds 1, 2, …), each grown to t_end with its mirror image. The criterion
// is |pair mean| < 4 SE in every bin: with 7 dof a bias-free statistic exceeds it with
// probability 5e-3 per bin.
PairStatistics mirror_pair_statistics(int pairs, double t_end, double stretch_x = 1.0) {
  std::vector<Histogram> single, pair;
  for (int k = 1; k <= pairs; ++k) {
    const PairResult r = grow_mirror_pair(std::uint64_t(k), t_end, stretch_x);
    single.push_back(r.single);
    pair.push_back(r.pair);
  }
  PairStatistics out{statistics(single), statistics(pair)};
  for (int b = 0; b < kBins; ++b) out.pairs_pass = out.pairs_pass && std::abs(out.pair.mean[b]) < 4 * out.pair.se[b] + 1e-12;
  return out;
}

// Growth rules: 8 realisations grown to day 3, each with its mirror image. The pair means of the
// x - y differences vanish within 4 SE in every bin, and the pairing has removed the
// realisation's own anisotropy (the single realisations' spread is tens of times larger).
TEST(GrowthSymmetry, GrowthRulesTreatXAndYAlikeOnASquareGel) {
  const auto r = mirror_pair_statistics(8, 3.0);
  print("single realisations (seed noise), day 3", r.single);
  print("mirror pairs (what the rules add), day 3", r.pair);
  EXPECT_TRUE(r.pairs_pass) << "worst bin " << 10 * r.pair.worst_bin << "-" << 10 * r.pair.worst_bin + 10
                            << ": |mean| / SE = " << r.pair.max_abs_t;
  double var_single = 0, var_pair = 0;
  for (int b = 0; b < kBins; ++b) var_single += r.single.se[b] * r.single.se[b], var_pair += r.pair.se[b] * r.pair.se[b];
  EXPECT_LT(var_pair, 0.05 * var_single) << "the mirror image did not cancel the realisation";
}

// Control: the same statistic, with fibril fields stretched by 3% along x in both members of each
// pair, must fail the criterion above and show the x preference, with fewer pairs and a shorter
// time (cheaper). The stretch moves the 20-30° bin by ≈0.002, a quarter of the reported x - y
// difference.
TEST(GrowthSymmetry, MirrorPairsDetectAThreePercentFibrilStretch) {
  const auto r = mirror_pair_statistics(5, 2.5, 1.03);
  print("mirror pairs, fibrils stretched 3% along x, day 2.5", r.pair);
  EXPECT_FALSE(r.pairs_pass);
  EXPECT_GT(r.pair.max_abs_t, 6.0);
  EXPECT_GT(r.pair.mean[0] + r.pair.mean[1] + r.pair.mean[2], 0.0) << "the stretch must favour small angles to x";
}

// growth.mirror_realisation_xy builds the mirror image inside the model (what angio-run runs):
// the same seed's fibrils and fragments reflected exactly, and the grown network B = mirror(A)
// to rounding for the first steps. A mesh that is not the same under x <-> y is refused.
TEST(GrowthSymmetry, MirrorRealisationOptionGrowsTheMirrorImage) {
  const auto mesh = square_gel();
  const auto kinds = square_gel_boundaries();
  GrowthParameters p = test::default_parameters();
  GrowthModel a(mesh, kinds, p, 5);
  p.mirror_realisation_xy = true;
  GrowthModel b(mesh, kinds, p, 5);
  a.initialise();
  b.initialise();
  ASSERT_EQ(b.ecm().fibrils(), mirrored_fibrils(a.ecm().fibrils(), mesh)) << "bitwise, node by node";
  ASSERT_EQ(a.network().fragments, b.network().fragments);
  for (std::size_t q = 0; q < a.network().points.size(); ++q)
    ASSERT_EQ(b.network().points[q], swap_xy(a.network().points[q]));
  double t = 0;
  for (double t1 : {0.25, 0.5, 0.75}) a.grow(t, t1), b.grow(t, t1), t = t1;
  ASSERT_EQ(a.network().points.size(), b.network().points.size());
  double worst = 0;
  for (std::size_t q = 0; q < a.network().points.size(); ++q)
    worst = std::max(worst, (b.network().points[q] - swap_xy(a.network().points[q])).norm());
  EXPECT_LT(worst, 1e-6) << "µm after 3 steps";

  const auto oblong = geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(5000, 4000, 1500), {14, 14, 4});
  GrowthModel c(oblong, kinds, p, 5);
  try {
    c.initialise();
    FAIL() << "an oblong gel has no mirror image";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not the same under x <-> y"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace angio::growth
