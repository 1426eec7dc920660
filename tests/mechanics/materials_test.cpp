// Material classes alone: closed forms, finite-difference tangents, the sphere rule, relaxation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "mechanics_service/materials/fibre_distribution.hpp"
#include "mechanics_service/materials/first_piola.hpp"
#include "mechanics_service/materials/maxwell_viscoelastic.hpp"
#include "mechanics_service/materials/neo_hookean.hpp"
#include "mechanics_service/materials/passive_mixture.hpp"

using namespace angio::mechanics;
using Vec3 = Eigen::Vector3d;

namespace {

Mat3 test_f() {
  Mat3 f;
  f << 1.12, 0.07, -0.03, 0.02, 0.95, 0.05, -0.04, 0.06, 1.08;
  return f;
}

// ∂S/∂E by central differences of S(C), C = I + 2E, perturbing E in Voigt (engineering shear).
template <class Response>
Mat6 fd_tangent(const Response& s_of_c, const Mat3& c) {
  Mat6 t;
  const double h = 1e-6;
  for (int q = 0; q < 6; ++q) {
    Mat3 de = Mat3::Zero();
    const int i = kVoigtI[q], j = kVoigtJ[q];
    if (i == j) de(i, i) = h; else de(i, j) = de(j, i) = 0.5 * h;  // engineering shear h
    t.col(q) = (s_of_c(Mat3(c + 2 * de)) - s_of_c(Mat3(c - 2 * de))) / (2 * h);
  }
  return t;
}

double rel(const Mat6& a, const Mat6& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST(NeoHookean, UniaxialClosedFormNuZero) {
  const double e = 3.452e-5;
  NeoHookean m({e, 0.0});
  for (double l : {0.6, 0.9, 1.3, 2.0}) {
    Mat3 f = Mat3::Identity();
    f(0, 0) = l;
    const Mat3 s = from_voigt(m.response(f.transpose() * f, false).stress);
    const Mat3 sigma = f * s * f.transpose() / f.determinant();
    // Eq. (14): σ = E/(2J)(B − I); lateral stresses exactly zero for ν = 0.
    EXPECT_NEAR(sigma(0, 0), e / (2 * l) * (l * l - 1), 1e-12 * e);
    EXPECT_NEAR(sigma(1, 1), 0.0, 1e-14 * e);
    EXPECT_NEAR(sigma(2, 2), 0.0, 1e-14 * e);
  }
}

TEST(NeoHookean, TangentMatchesFiniteDifferences) {
  for (double nu : {0.0, 0.3, 0.45}) {
    NeoHookean m({2.0, nu});
    const Mat3 f = test_f(), c = f.transpose() * f;
    auto s = [&](const Mat3& cc) { return Vec6(m.response(cc, false).stress); };
    EXPECT_LT(rel(m.response(c, true).tangent, fd_tangent(s, c)), 1e-6) << "nu " << nu;
  }
}

TEST(NeoHookean, RejectsBadParameters) {
  EXPECT_THROW(NeoHookean({-1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(NeoHookean({1.0, 0.5}), std::invalid_argument);
}

TEST(UnitSphereRule, WeightsSumToSphereAreaAndIntegrateMoments) {
  for (std::size_t n : {20u, 80u, 320u, 160u, 640u, 32u, 200u}) {
    const auto r = UnitSphereRule::with_size(n);
    EXPECT_EQ(r.size(), n);
    double area = 0, x2 = 0, x4 = 0;
    for (std::size_t q = 0; q < r.hemisphere_weights().size(); ++q) {
      const double w = r.hemisphere_weights()[q], x = r.hemisphere_directions()[q].x();
      area += w;
      x2 += w * x * x;
      x4 += w * std::pow(x, 4);
      EXPECT_NEAR(r.hemisphere_directions()[q].norm(), 1.0, 1e-14);
    }
    EXPECT_NEAR(area, 4 * std::numbers::pi, 1e-12);
    // ∫ x² dA = 4π/3, ∫ x⁴ dA = 4π/5; the product rule of 2m² points is exact for these.
    const double tol = n >= 80 ? 2e-2 : 0.2;
    EXPECT_NEAR(x2 / (4 * std::numbers::pi / 3), 1.0, n == 32 || n == 200 ? 1e-13 : tol);
    EXPECT_NEAR(x4 / (4 * std::numbers::pi / 5), 1.0, n == 32 || n == 200 ? 1e-13 : tol);
  }
  EXPECT_THROW(UnitSphereRule::with_size(33), std::invalid_argument);
}

namespace {
// Whether the rule is the same under the permutation of axes (a, b): every direction, with its
// axes swapped, is a direction of the rule (or its antipode) with the same weight.
bool rule_invariant_under_swap(const UnitSphereRule& r, int a, int b) {
  const auto& d = r.hemisphere_directions();
  const auto& w = r.hemisphere_weights();
  for (std::size_t q = 0; q < d.size(); ++q) {
    Vec3 s = d[q];
    std::swap(s(a), s(b));
    bool found = false;
    for (std::size_t p = 0; p < d.size() && !found; ++p)
      found = std::min((d[p] - s).norm(), (d[p] + s).norm()) < 1e-12 && std::abs(w[p] - w[q]) < 1e-14;
    if (!found) return false;
  }
  return true;
}
}  // namespace

// The square gel is the same under x <-> y, so the fibre integral must be too. The icosahedral
// rule is not (its mirror planes are the coordinate planes, not x = y): it treats x and y
// differently by its quadrature error. Joined with its mirror image it has every symmetry of the
// cube; the product rule with an even m is the same under x <-> y (not x <-> z: its poles are ±z).
TEST(UnitSphereRule, SymmetriesOfTheRules) {
  EXPECT_FALSE(rule_invariant_under_swap(UnitSphereRule::with_size(320), 0, 1));
  for (int a = 0; a < 3; ++a)
    EXPECT_TRUE(rule_invariant_under_swap(UnitSphereRule::with_size(640), a, (a + 1) % 3)) << "axes " << a;
  EXPECT_TRUE(rule_invariant_under_swap(UnitSphereRule::with_size(392), 0, 1));   // m = 14
  EXPECT_FALSE(rule_invariant_under_swap(UnitSphereRule::with_size(392), 0, 2));
  EXPECT_FALSE(rule_invariant_under_swap(UnitSphereRule::with_size(338), 0, 1));  // m = 13: odd
}

// The consequence for the stress: with P the x <-> y swap, S(P C P) = P S(C) P holds to rounding
// for the mirrored rule and misses by ~1e-4 (relative) for the icosahedral one.
TEST(FibreDistribution, StressIsMirrorEquivariantWithTheMirroredRule) {
  Mat3 p = Mat3::Zero();
  p(0, 1) = p(1, 0) = p(2, 2) = 1;
  const Mat3 f = test_f(), c = f.transpose() * f;
  auto defect = [&](std::size_t n) {
    FibreDistribution fd({3.452e-4, 2.5, n});
    const Mat3 s = from_voigt(fd.response(c, false).stress);
    const Mat3 sm = from_voigt(fd.response(p * c * p, false).stress);
    return (sm - p * s * p).norm() / s.norm();
  };
  std::printf("|S(PCP) - P S(C) P| / |S|: 320 icosahedral %.2e, 640 mirrored %.2e\n", defect(320), defect(640));
  EXPECT_LT(defect(640), 1e-13);
  EXPECT_GT(defect(320), 1e-6);
}

namespace {
// S_xx of the fibre distribution under F = diag(λ, 1, 1) by an independent 1-D integral:
// I_n − 1 = (λ² − 1) c², c = cos θ, so S_xx = 2π ∫_{−1}^{1} 2 β ξ ((λ²−1) c²)^(β−1) c² dc,
// evaluated with a 200-point Gauss–Legendre rule on each half (the integrand is smooth there).
double fibre_sxx_reference(double lambda, double xi, double beta) {
  std::vector<double> z, w;
  gauss_legendre(200, z, w);
  double sum = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double c = 0.5 * (z[i] + 1);  // [0, 1]
    const double stretch = (lambda * lambda - 1) * c * c;
    if (stretch > 0) sum += 0.5 * w[i] * 2 * beta * xi * std::pow(stretch, beta - 1) * c * c;
  }
  return 2 * std::numbers::pi * 2 * sum;  // both halves of [−1, 1]
}
}  // namespace

TEST(FibreDistribution, UniaxialTensionMatchesSphereIntegral) {
  const double xi = 3.452e-4, beta = 2.5, lambda = 1.2;
  const double ref = fibre_sxx_reference(lambda, xi, beta);
  // Closed form of the same integral: 8πβξ(λ²−1)^(β−1)/(2β+1).
  EXPECT_NEAR(ref, 8 * std::numbers::pi * beta * xi * std::pow(lambda * lambda - 1, beta - 1) / (2 * beta + 1),
              1e-10 * ref);
  Mat3 f = Mat3::Identity();
  f(0, 0) = lambda;
  const Mat3 c = f.transpose() * f;
  double previous_error = 1;
  for (std::size_t n : {80u, 320u, 1280u}) {
    FibreDistribution fd({xi, beta, n});
    const Vec6 s = fd.response(c, false).stress;
    const double err = std::abs(s(0) / ref - 1);
    std::printf("fibre rule %zu points: S_xx relative error %.3e\n", n, err);
    EXPECT_LT(err, n == 80 ? 2e-2 : 5e-3);
    EXPECT_LT(err, previous_error);
    previous_error = err;
  }
  // The mirrored rule averages the icosahedral one with its mirror image: never worse than it.
  FibreDistribution mirrored({xi, beta, 640});
  EXPECT_LE(std::abs(mirrored.response(c, false).stress(0) / ref - 1), 9.3e-5);
  // The product rule converges fast for this smooth axisymmetric integrand.
  FibreDistribution gp({xi, beta, 288});
  EXPECT_NEAR(gp.response(c, false).stress(0) / ref, 1.0, 1e-3);
}

TEST(FibreDistribution, NoStressInCompression) {
  FibreDistribution fd({3.452e-4, 2.5, 320});
  Mat3 f = Mat3::Identity() * 0.9;
  f(0, 0) = 0.8;
  const MaterialPoint p = fd.response(f.transpose() * f, true);
  EXPECT_EQ(p.stress.norm(), 0.0);
  EXPECT_EQ(p.tangent.norm(), 0.0);
}

TEST(FibreDistribution, TangentMatchesFiniteDifferences) {
  for (double beta : {2.0, 2.5, 3.0}) {
    FibreDistribution fd({3.452e-4, beta, 320});
    const Mat3 f = test_f(), c = f.transpose() * f;
    auto s = [&](const Mat3& cc) { return Vec6(fd.response(cc, false).stress); };
    EXPECT_LT(rel(fd.response(c, true).tangent, fd_tangent(s, c)), 1e-6) << "beta " << beta;
  }
}

TEST(PassiveMixture, WeightsByPhiAndTangentMatchesFiniteDifferences) {
  PassiveMixtureParameters p;
  PassiveMixture mix(p);
  NeoHookean m(p.matrix), v(p.vessel);
  FibreDistribution fd(p.fibres);
  const Mat3 f = test_f(), c = f.transpose() * f;
  const double phi = 0.3;
  const Vec6 expect = phi * v.response(c, false).stress +
                      (1 - phi) * (m.response(c, false).stress + fd.response(c, false).stress);
  EXPECT_LT((mix.response(c, phi, false).stress - expect).norm(), 1e-14 * expect.norm());
  auto s = [&](const Mat3& cc) { return Vec6(mix.response(cc, phi, false).stress); };
  EXPECT_LT(rel(mix.response(c, phi, true).tangent, fd_tangent(s, c)), 1e-6);
  EXPECT_THROW(mix.response(c, 1.5, false), std::invalid_argument);
}

TEST(MaxwellViscoelastic, TangentMatchesFiniteDifferences) {
  PassiveMixture mix(PassiveMixtureParameters{});
  MaxwellViscoelastic ve({true, 1.08, 0.2, 0.8});
  const Mat3 f = test_f(), c = f.transpose() * f;
  ViscoelasticHistory h;
  h.h << 1e-6, -2e-6, 3e-7, 1e-7, 0, 2e-7;
  const Vec6 se_prev = mix.response(Mat3::Identity() * 1.01, 0.1, false).stress;
  auto s = [&](const Mat3& cc) {
    return Vec6(ve.response(mix.response(cc, 0.1, false), se_prev, h, 0.5, false).stress);
  };
  const Mat6 t = ve.response(mix.response(c, 0.1, true), se_prev, h, 0.5, true).tangent;
  EXPECT_LT(rel(t, fd_tangent(s, c)), 1e-6);
}

TEST(MaxwellViscoelastic, StepStrainRelaxesExponentially) {
  NeoHookean m({1.0, 0.0});
  const double tau = 2.0, dt = 0.01;  // Δt/τ = 5e-3: the rule's error is O(Δt/τ)
  MaxwellViscoelastic ve({true, tau, 0.0, 1.0});
  Mat3 f = Mat3::Identity();
  f(0, 0) = 1.1;
  const Vec6 se = m.response(f.transpose() * f, false).stress;
  ViscoelasticHistory h;
  Vec6 se_prev = Vec6::Zero();
  for (int n = 1; n <= 400; ++n) {  // the strain steps at n = 1 and is held
    const MaterialPoint out = ve.response({se, Mat6::Zero()}, se_prev, h, dt, false);
    const double t = n * dt;
    // Exact Maxwell relaxation of a step applied over the first interval: S_e e^(−(t − Δt)/τ)·γ,
    // and γ → 1, i.e. S_e e^(−t/τ) within O(Δt/τ).
    EXPECT_NEAR(out.stress(0) / se(0), std::exp(-t / tau), 3 * dt / tau) << "t " << t;
    if (n > 1) {
      EXPECT_NEAR(out.stress(0) / se(0), ve.increment_factor(dt) * std::exp(-(t - dt) / tau), 1e-12);
    }
    h = ve.advance(se, se_prev, h, dt);
    se_prev = se;
  }
}

TEST(MaxwellViscoelastic, PublishedRatioIsADashpot) {
  // τ/Δt = 1e-4: the stress is τ/Δt × the elastic increment (a dashpot of viscosity E τ) and the
  // previous history has decayed away completely (e^(−1e4) = 0).
  NeoHookean m({3.452e-5, 0.0});
  const double tau = 1.08, dt = 1.08e4;
  MaxwellViscoelastic ve({true, tau, 0.0, 1.0});
  EXPECT_NEAR(ve.increment_factor(dt), tau / dt, 1e-15);
  ViscoelasticHistory h;
  h.h = Vec6::Constant(1e-3);
  const Vec6 se_prev = m.response(Mat3::Identity() * 1.01, false).stress;
  const Vec6 se = m.response(Mat3::Identity() * 1.02, false).stress;
  const Vec6 s = ve.response({se, Mat6::Zero()}, se_prev, h, dt, false).stress;
  EXPECT_LT((s - (tau / dt) * (se - se_prev)).norm(), 1e-12 * s.norm());
}

TEST(FirstPiola, PassiveAndActiveTangentsMatchFiniteDifferences) {
  PassiveMixture mix(PassiveMixtureParameters{});
  Mat3 sigma0;
  sigma0 << 2e-9, 1e-9, 0.5e-9, 1e-9, 3e-9, -1e-9, 0.5e-9, -1e-9, 1e-9;
  std::array<Mat3, 3> grad;
  for (int k = 0; k < 3; ++k) grad[k] = sigma0 * (0.001 * (k + 1)) + Mat3::Identity() * 1e-12 * k;
  const Vec3 x0(1, 2, 3);
  auto sigma_at = [&](const Vec3& x) {
    Mat3 s = sigma0;
    for (int k = 0; k < 3; ++k) s += grad[k] * (x(k) - x0(k));
    return s;
  };
  auto p_of = [&](const Mat3& f, const Vec3& x) {
    FirstPiolaPoint p;
    add_passive_first_piola(f, mix.response(f.transpose() * f, 0.2, false), false, p);
    add_active_first_piola(f, sigma_at(x), grad, false, p);
    return Mat3(p.stress);
  };
  const Mat3 f = test_f();
  FirstPiolaPoint p;
  add_passive_first_piola(f, mix.response(f.transpose() * f, 0.2, true), true, p);
  add_active_first_piola(f, sigma_at(x0), grad, true, p);
  Mat9 fd;
  Mat93 fdx;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      Mat3 df = Mat3::Zero();
      df(k, l) = h;
      const Mat3 d = (p_of(f + df, x0) - p_of(f - df, x0)) / (2 * h);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) fd(3 * i + j, 3 * k + l) = d(i, j);
    }
  for (int k = 0; k < 3; ++k) {
    Vec3 dx = Vec3::Zero();
    dx(k) = 1.0;  // σ_A is linear in x here: a large step avoids cancellation against P_passive
    const Mat3 d = (p_of(f, x0 + dx) - p_of(f, x0 - dx)) / 2.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) fdx(3 * i + j, k) = d(i, j);
  }
  EXPECT_LT((p.tangent - fd).norm() / fd.norm(), 1e-6);
  EXPECT_LT((p.position_tangent - fdx).norm() / fdx.norm(), 1e-6);
}
