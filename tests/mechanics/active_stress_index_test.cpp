// The spatial index, the cutoff and the far field against brute force and against the analytic
// share of σ_A beyond r_c; thread-count independence of the batch evaluation.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <random>

#include "mechanics_service/active_stress/sprout_stress_field.hpp"

using namespace angio::mechanics;

namespace {

const Vec3 kGel(10250, 2750, 1500);  // the 1/8 model; mirror planes at its max faces

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

std::vector<Sprout> random_sprouts(std::size_t count, const Vec3& box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Sprout> s;
  for (std::size_t i = 0; i < count; ++i)
    s.push_back({{box[0] * u(rng), box[1] * u(rng), box[2] * u(rng)}, random_unit(rng)});
  return s;
}

std::vector<Vec3> random_points(std::size_t count, const Vec3& box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> x;
  for (std::size_t i = 0; i < count; ++i) x.emplace_back(box[0] * u(rng), box[1] * u(rng), box[2] * u(rng));
  return x;
}

// Independent brute force: every sprout and every reflection, Eq. (8) with ψ from acos and the
// documented cubic taper T.
Mat3 brute_force(const std::vector<Sprout>& sprouts, const SproutStressParameters& p, const Vec3& x) {
  Mat3 sum = Mat3::Zero();
  const std::size_t k = p.mirror_planes.size();
  for (const Sprout& s : sprouts)
    for (std::size_t mask = 0; mask < (std::size_t{1} << k); ++mask) {
      Vec3 xs = s.position, v = s.direction;
      for (std::size_t m = 0; m < k; ++m)
        if (mask >> m & 1) {
          const int a = p.mirror_planes[m].axis;
          xs[a] = 2 * p.mirror_planes[m].coordinate - xs[a];
          v[a] = -v[a];
        }
      const Vec3 r = xs - x;
      const double rho = r.norm();
      double T = 1;
      if (p.cutoff_radius > 0) {
        const double start = p.cutoff_radius * (1 - p.cutoff_taper);
        if (rho >= p.cutoff_radius) T = 0;
        else if (rho > start) {
          const double s01 = (rho - start) / (p.cutoff_radius - start);
          T = 1 - 3 * s01 * s01 + 2 * s01 * s01 * s01;
        }
      }
      const Vec3 u = r / rho;
      const double psi = std::acos(std::clamp(v.dot(u), -1.0, 1.0));
      sum += T * p.magnitude * std::exp(-p.decay * rho) *
             std::pow(std::cos(psi / 2), p.angular_exponent) * u * u.transpose();
    }
  return sum;
}

// The exact sum (far field off; the library default is on) with the gel's three mirror planes.
SproutStressParameters gel_parameters() {
  SproutStressParameters p;
  p.far_field = false;
  p.mirror_planes = {{0, kGel[0]}, {1, kGel[1]}, {2, kGel[2]}};
  return p;
}

// Frobenius norm over all points of the difference, relative to that of the reference.
double field_error(const std::vector<StressSample>& got, const std::vector<StressSample>& want) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    num += (got[i].stress - want[i].stress).squaredNorm();
    den += want[i].stress.squaredNorm();
  }
  return std::sqrt(num / den);
}

// Expected share lost beyond the cutoff for a uniform density: 1 − ∫T r² e^(−br) dr / ∫ r² e^(−br) dr.
double expected_loss(double b, double rc, double taper) {
  if (taper == 0) {
    const double x = b * rc;
    return std::exp(-x) * (1 + x + x * x / 2);  // model.md §4
  }
  const double start = rc * (1 - taper);
  const int n = 20000;  // Simpson on [start, rc] of (1 − T) r² e^(−br), plus the tail beyond r_c
  double integral = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = start + (rc - start) * i / n;
    const double s = static_cast<double>(i) / n;
    const double g = (3 * s * s - 2 * s * s * s) * r * r * std::exp(-b * r);
    integral += g * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  integral *= (rc - start) / n / 3;
  const double total = 2 / (b * b * b);
  const double x = b * rc;
  return integral / total + std::exp(-x) * (1 + x + x * x / 2);
}

}  // namespace

TEST(ActiveStressIndex, NoCutoffNoFarFieldEqualsBruteForce) {
  const auto sprouts = random_sprouts(400, kGel, 11);
  for (double N : {2.0, 3.5}) {
    SproutStressParameters p = gel_parameters();
    p.angular_exponent = N;
    p.cell_size = 300;  // many cells: exercises the row runs
    const SproutStressField field(sprouts, p);
    EXPECT_EQ(field.source_count(), 3200u);
    for (const Vec3& x : random_points(25, kGel, 12)) {
      const StressSample got = field.evaluate(x, false);
      const Mat3 want = brute_force(sprouts, p, x);
      EXPECT_LT((got.stress - want).norm() / want.norm(), 1e-12);
      EXPECT_EQ(got.pairs, 3200u);
    }
  }
}

TEST(ActiveStressIndex, CutoffPruningEqualsBruteForceWithTheSameCutoff) {
  const auto sprouts = random_sprouts(400, kGel, 13);
  for (double taper : {0.0, 0.1, 0.5}) {
    SproutStressParameters p = gel_parameters();
    p.cutoff_radius = 1200;
    p.cutoff_taper = taper;
    p.cell_size = 170;
    const SproutStressField field(sprouts, p);
    for (const Vec3& x : random_points(25, kGel, 14)) {
      const StressSample got = field.evaluate(x, false);
      const Mat3 want = brute_force(sprouts, p, x);
      EXPECT_LT((got.stress - want).norm(), 1e-12 * want.norm()) << "taper " << taper;
      EXPECT_LT(got.pairs, 3200u);  // the index skipped sources
    }
  }
}

TEST(ActiveStressIndex, ShareLostBeyondTheCutoffMatchesTheUniformDensityFormula) {
  // 1.5·10⁵ sprouts uniform in a ball of radius 5000 µm; 27 points on a 400 µm lattice around
  // the centre, so each point's ball of radius 4300 lies inside (share missing beyond it: 5e-6).
  // Sampling noise of the loss estimate for N = 2 (var = b³/(48π n_density) per point): ≈3.9 %
  // per point, ≈0.75 % for the 27 nearly independent points; tolerance 5 % of the expected share
  // (the two cutoffs' shares differ by a factor 34, so a wrong law cannot pass).
  const double R = 5000;
  const std::size_t count = 150000;
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(-R, R);
  std::vector<Sprout> sprouts;
  sprouts.reserve(count);
  while (sprouts.size() < count) {
    const Vec3 x(u(rng), u(rng), u(rng));
    if (x.norm() < R) sprouts.push_back({x, random_unit(rng)});
  }
  std::vector<Vec3> points;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) points.emplace_back(400.0 * i, 400.0 * j, 400.0 * k);
  SproutStressParameters p;
  p.far_field = false;
  std::vector<StressSample> full, cut;
  SproutStressField(sprouts, p).evaluate(points, false, full);
  auto trace_sum = [](const std::vector<StressSample>& s) {
    double t = 0;
    for (const auto& x : s) t += x.stress.trace();
    return t;
  };
  for (const auto& [rc, taper] : {std::pair{1700.0, 0.0}, {1700.0, 0.1}, {2800.0, 0.0}}) {
      p.cutoff_radius = rc;
      p.cutoff_taper = taper;
      SproutStressField(sprouts, p).evaluate(points, false, cut);
      const double loss = 1 - trace_sum(cut) / trace_sum(full);
      const double want = expected_loss(p.decay, rc, taper);
      EXPECT_NEAR(loss / want, 1.0, 0.05) << "r_c " << rc << " taper " << taper << " loss " << loss;
      std::printf("r_c %.0f taper %.1f: share lost %.4g, expected %.4g\n", rc, taper, loss, want);
    }
  // The formula itself at the figures model.md quotes.
  EXPECT_NEAR(expected_loss(0.004, 1700, 0), 0.0344, 1e-4);
  EXPECT_NEAR(expected_loss(0.004, 2800, 0), 1.02e-3, 1e-5);
}

TEST(ActiveStressFarField, ExactWhenEveryCellHoldsOneSource) {
  // One source per cell: the aggregate's centroid is the source, its covariance is 0 and the
  // direction moments are exact, so the far field must reproduce the exact sum to rounding.
  // The first sprout sits at the lattice origin (20, 20, 20) = the grid origin; the others are
  // jittered by [0, 60) µm inside their own 100 µm cell.
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> jitter(0, 60);
  std::vector<Sprout> sprouts;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 6; ++k) {
        const bool origin = i == 0 && j == 0 && k == 0;
        const Vec3 d = origin ? Vec3::Zero() : Vec3(jitter(rng), jitter(rng), jitter(rng));
        sprouts.push_back({Vec3(100.0 * i + 20, 100.0 * j + 20, 100.0 * k + 20) + d, random_unit(rng)});
      }
  // Even N ≤ 8 use the binomial weight; 10 and 16 the Chebyshev interpolant, which is exact (to
  // rounding) for a polynomial of its own degree.
  for (double N : {0.0, 2.0, 4.0, 8.0, 10.0, 16.0}) {
    SproutStressParameters p;
    p.angular_exponent = N;
    p.cell_size = 100;
    p.far_field_opening = 1.5;
    SproutStressParameters exact = p;
    exact.far_field = false;
    p.far_field = true;
    const SproutStressField far(sprouts, p), ref(sprouts, exact);
    ASSERT_TRUE(far.far_field_active());
    const double tol = N <= 8 ? 1e-12 : 1e-10;
    for (const Vec3& x : random_points(20, Vec3(1200, 800, 600), 17)) {
      const StressSample a = far.evaluate(x, true), b = ref.evaluate(x, true);
      EXPECT_LT((a.stress - b.stress).norm(), tol * b.stress.norm()) << "N " << N;
      for (int kk = 0; kk < 3; ++kk)
        EXPECT_LT((a.gradient[kk] - b.gradient[kk]).norm(), 10 * tol * b.gradient[kk].norm()) << "N " << N;
    }
  }
  SproutStressParameters narrow;
  narrow.angular_exponent = 16.5;  // beyond degree 8: every cell summed exactly
  EXPECT_FALSE(SproutStressField(sprouts, narrow).far_field_active());
}

// Far-field error against the exact sum on the 1/8 gel with images: {σ, ∇σ} Frobenius error
// over the points, and the pair counts of both.
struct FarFieldError {
  double stress, gradient, pair_share;
};

FarFieldError far_field_error_on_gel(double N, std::size_t sprouts_count, std::size_t points_count) {
  const auto sprouts = random_sprouts(sprouts_count, kGel, 18);
  const auto points = random_points(points_count, kGel, 19);
  SproutStressParameters p = gel_parameters();
  p.angular_exponent = N;
  std::vector<StressSample> exact, approx;
  SproutStressField(sprouts, p).evaluate(points, true, exact);
  p.far_field = true;
  const SproutStressField far(sprouts, p);
  EXPECT_EQ(far.cell_size(), 500.0);
  EXPECT_TRUE(far.far_field_active());
  far.evaluate(points, true, approx);
  std::uint64_t pa = 0, pe = 0;
  double gnum = 0, gden = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    pa += approx[i].pairs;
    pe += exact[i].pairs;
    for (int k = 0; k < 3; ++k) {
      gnum += (approx[i].gradient[k] - exact[i].gradient[k]).squaredNorm();
      gden += exact[i].gradient[k].squaredNorm();
    }
  }
  return {field_error(approx, exact), std::sqrt(gnum / gden), double(pa) / double(pe)};
}

TEST(ActiveStressFarField, ErrorOnTheGelBelowItsStatedBound) {
  // 5000 random sprouts with images in the 1/8 gel, default far field (cells 2/b = 500 µm, exact
  // zone 3 cells): the bound is the documented figure (docs/active_stress.md) with a margin.
  const FarFieldError e = far_field_error_on_gel(2.0, 5000, 100);
  RecordProperty("far_field_error", std::to_string(e.stress));
  EXPECT_LT(e.stress, 1e-3);     // measured 3.4e-4 here, 1.8e-4 with 20k sprouts (bench)
  EXPECT_LT(e.gradient, 3e-3);   // measured 6.5e-4 with 20k sprouts (bench)
  EXPECT_GT(e.stress, 1e-7);     // it is an approximation: the test would notice a silent fallback
  EXPECT_LT(e.pair_share, 0.25); // and worth having
  std::printf("far-field error %.3g (gradient %.3g), pairs %.3g of exact\n", e.stress, e.gradient,
              e.pair_share);
}

TEST(ActiveStressFarField, InterpolatedAngularWeightKeepsTheBoundOffTheEvenIntegers) {
  // N off the even integers: the far cells' angular weight is a Chebyshev interpolant of
  // ((1 + t)/2)^(N/2), whose own error (largest for N = 1, the sqrt-like fan) adds to the
  // cumulant error. The paper's sensitivity values around N = 2, a wide fan, narrow ones, with
  // even N (exact weight) among them: the error is smooth in N (measured 2.8e-4 at N = 1, 4.3e-4
  // at 2, 5.5e-4 at 3, 6.5e-4 at 4, 1.31e-3 at 15, 1.35e-3 at 16), so it is the cumulant's, which
  // grows as the fan narrows, not the interpolant's.
  for (double N : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 15.0, 16.0}) {
    const FarFieldError e = far_field_error_on_gel(N, 2000, 40);
    EXPECT_LT(e.stress, N <= 6 ? 1e-3 : 2e-3) << "N " << N;
    EXPECT_LT(e.gradient, 3e-3) << "N " << N;
    EXPECT_LT(e.pair_share, 0.5) << "N " << N;
    std::printf("N %4.1f: far-field error %.3g (gradient %.3g), pairs %.3g of exact\n", N,
                e.stress, e.gradient, e.pair_share);
  }
}

namespace {
// The batch evaluation with its gradient on 1 and on 2 OpenMP threads.
std::pair<std::vector<StressSample>, std::vector<StressSample>> with_one_and_two_threads(
    const SproutStressField& field, const std::vector<Vec3>& points) {
  std::vector<StressSample> one, two;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  field.evaluate(points, true, one);
  omp_set_num_threads(2);
  field.evaluate(points, true, two);
  omp_set_num_threads(saved);
  return {one, two};
}
}  // namespace

TEST(ActiveStressDeterminism, BatchIsBitwiseIdenticalForOneAndTwoThreads) {
  const auto sprouts = random_sprouts(3000, kGel, 20);
  const auto points = random_points(150, kGel, 21);
  SproutStressParameters p = gel_parameters();
  p.cutoff_radius = 1700;
  p.far_field = true;
  const SproutStressField field(sprouts, p);
  const auto [one, two] = with_one_and_two_threads(field, points);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(std::memcmp(one[i].stress.data(), two[i].stress.data(), sizeof(Mat3)), 0);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::memcmp(one[i].gradient[k].data(), two[i].gradient[k].data(), sizeof(Mat3)), 0);
    EXPECT_EQ(one[i].pairs, two[i].pairs);
    // and the single-point call is the same computation
    const StressSample s = field.evaluate(points[i], true);
    EXPECT_EQ(std::memcmp(s.stress.data(), one[i].stress.data(), sizeof(Mat3)), 0);
  }
}

// The batch evaluation of a cut-off exact sum shares candidates among runs of 8 points (an
// element's Gauss points). Each point must still get its own ball: against brute force, against
// the single-point call (the per-point rows: another code path), for tight clusters, a cluster
// too spread to share (summed point by point), and a last cluster of fewer than 8 points.
TEST(ActiveStressClusters, EachPointOfAClusterGetsItsOwnCutoffBall) {
  const auto sprouts = random_sprouts(600, kGel, 31);
  SproutStressParameters p = gel_parameters();
  p.cutoff_radius = 600;
  p.cutoff_taper = 0.5;
  p.cell_size = 300;  // as the split's near part: r_c / 2
  const SproutStressField field(sprouts, p);
  std::vector<Vec3> points;
  for (const Vec3& c : random_points(24, kGel, 33))
    for (int q = 0; q < 8; ++q)  // the 2×2×2 Gauss points of a 120 µm element around c
      points.push_back(c + 35.0 * Vec3(q & 1 ? 1 : -1, q & 2 ? 1 : -1, q & 4 ? 1 : -1));
  for (const Vec3& x : random_points(8, kGel, 34)) points.push_back(x);  // spread: no sharing
  for (int q = 0; q < 3; ++q) points.push_back(points[q] + Vec3(5, 0, 0));  // a short last cluster
  const auto [one, two] = with_one_and_two_threads(field, points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Mat3 want = brute_force(sprouts, p, points[i]);
    ASSERT_GT(want.norm(), 0) << i;
    EXPECT_LT((one[i].stress - want).norm(), 1e-12 * want.norm()) << "point " << i;
    const StressSample single = field.evaluate(points[i], true);
    for (int k = 0; k < 3; ++k)
      EXPECT_LT((one[i].gradient[k] - single.gradient[k]).norm(), 1e-12 * single.gradient[k].norm()) << i;
    EXPECT_GE(one[i].pairs, single.pairs);  // the shared run holds every source of the point's ball
    EXPECT_EQ(std::memcmp(one[i].stress.data(), two[i].stress.data(), sizeof(Mat3)), 0) << i;
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::memcmp(one[i].gradient[k].data(), two[i].gradient[k].data(), sizeof(Mat3)), 0) << i;
  }
  // The spread cluster is summed point by point: the same bits as the single-point call.
  for (std::size_t i = 192; i < 200; ++i) {
    const StressSample single = field.evaluate(points[i], true);
    EXPECT_EQ(std::memcmp(single.stress.data(), one[i].stress.data(), sizeof(Mat3)), 0) << i;
    EXPECT_EQ(single.pairs, one[i].pairs);
  }
}
