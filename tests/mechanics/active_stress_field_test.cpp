// The active stress kernel against independent truth: the closed form of Eq. (8) written here
// with ψ from acos (the library uses the half-angle identity), its symmetries, the mirror images
// as explicit sprouts, the gradient against central finite differences, and the time ramp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "mechanics_service/active_stress/sprout_stress_field.hpp"

using namespace angio::mechanics;

namespace {

// Eq. (8) without S(t) s_ρ: σ = a e^(−b‖r‖) cos^N(ψ/2) r̂⊗r̂, r = x_s − x, ψ = ∠(v̂, r).
Mat3 closed_form(const Sprout& s, const Vec3& x, double a, double b, double N) {
  const Vec3 r = s.position - x;
  const double rho = r.norm();
  const Vec3 u = r / rho;
  const double psi = std::acos(std::clamp(s.direction.normalized().dot(u), -1.0, 1.0));
  return a * std::exp(-b * rho) * std::pow(std::cos(psi / 2), N) * u * u.transpose();
}

double rel(const Mat3& got, const Mat3& want) { return (got - want).norm() / want.norm(); }

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Vec3 v(g(rng), g(rng), g(rng));
  return v.normalized();
}

Mat3 rotation(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// max over k of ‖analytic ∂σ/∂x_k − central difference‖ / max_k ‖analytic‖
double gradient_error(const SproutStressField& field, const Vec3& x, double step = 1e-2) {
  const StressSample s = field.evaluate(x, true);
  double err = 0, scale = 0;
  for (int k = 0; k < 3; ++k) {
    Vec3 xp = x, xm = x;
    xp[k] += step;
    xm[k] -= step;
    const Mat3 fd = (field.evaluate(xp, false).stress - field.evaluate(xm, false).stress) / (2 * step);
    err = std::max(err, (s.gradient[k] - fd).norm());
    scale = std::max(scale, s.gradient[k].norm());
  }
  return err / scale;
}

}  // namespace

TEST(ActiveStressKernel, OneSproutMatchesClosedFormForSeveralExponents) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> box(-600, 600);
  const Sprout s{{100, 200, 300}, Vec3(0.3, -0.5, 0.8).normalized()};
  for (double N : {0.0, 1.0, 2.0, 3.5, 4.0, 7.0, 8.0, 15.0}) {
    SproutStressParameters p;
    p.angular_exponent = N;
    const SproutStressField field({s}, p);
    EXPECT_EQ(field.source_count(), 1u);
    for (int i = 0; i < 50; ++i) {
      const Vec3 x = s.position + Vec3(box(rng), box(rng), box(rng));
      const Mat3 want = closed_form(s, x, p.magnitude, p.decay, N);
      const StressSample got = field.evaluate(x, false);
      EXPECT_LT(rel(got.stress, want), 1e-12) << "N = " << N << " point " << i;
      EXPECT_EQ(got.pairs, 1u);
    }
  }
}

TEST(ActiveStressKernel, SymmetricAndInvariantUnderRotationAboutTheSproutAxis) {
  const Sprout s{{0, 0, 0}, Vec3(1, 2, 2).normalized()};
  const SproutStressField field({s}, SproutStressParameters{});
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> box(-400, 400);
  for (int i = 0; i < 20; ++i) {
    const Vec3 x(box(rng), box(rng), box(rng));
    const Mat3 sigma = field.evaluate(x, false).stress;
    EXPECT_EQ((sigma - sigma.transpose()).norm(), 0.0);  // built symmetric, not just nearly
    for (double angle : {0.7, 2.0, -1.3}) {
      const Mat3 R = rotation(s.direction, angle);
      const Mat3 rotated = field.evaluate(R * x, false).stress;
      EXPECT_LT(rel(rotated, R * sigma * R.transpose()), 1e-12);
    }
  }
}

TEST(ActiveStressKernel, AngularWeightIsMaximalBehindTheTipAndZeroAhead) {
  // At fixed distance d the trace is a e^(−bd) cos^N(ψ/2) (tr r̂⊗r̂ = 1). ψ = 0 means r = x_s − x
  // along +v̂, i.e. the matrix point lies BEHIND the tip (x = x_s − d v̂): the maximum.
  SproutStressParameters p;
  const Sprout s{{10, 20, 30}, {0, 0, 1}};
  const double d = 300;
  for (double N : {2.0, 5.0}) {
    p.angular_exponent = N;
    const SproutStressField field({s}, p);
    const double peak = p.magnitude * std::exp(-p.decay * d);
    for (double psi = 0; psi <= M_PI + 1e-12; psi += M_PI / 12) {
      // r̂ at angle ψ from v̂ in the x–z plane; x = x_s − d r̂.
      const Vec3 rhat(std::sin(psi), 0, std::cos(psi));
      const double tr = field.evaluate(s.position - d * rhat, false).stress.trace();
      EXPECT_NEAR(tr / peak, std::pow(std::cos(psi / 2), N), 1e-12) << "psi " << psi;
      EXPECT_LE(tr, peak * (1 + 1e-14));
    }
    EXPECT_EQ(field.evaluate(s.position + Vec3(0, 0, d), false).stress.norm(), 0.0);  // ψ = π
    const Mat3 behind = field.evaluate(s.position - Vec3(0, 0, d), false).stress;
    EXPECT_NEAR(behind(2, 2), peak, 1e-15 * peak);  // uniaxial along the sprout axis
    EXPECT_EQ(behind(0, 0), 0.0);
  }
}

TEST(ActiveStressKernel, CoincidentPointContributesNothing) {
  const Sprout s{{1, 2, 3}, {1, 0, 0}};
  const SproutStressField field({s}, SproutStressParameters{});
  const StressSample at = field.evaluate(s.position, true);
  EXPECT_EQ(at.stress.norm(), 0.0);
  for (const Mat3& g : at.gradient) EXPECT_EQ(g.norm(), 0.0);
}

TEST(ActiveStressImages, EqualTheExplicitSumOfTheSevenReflectedSprouts) {
  const Vec3 S(10250, 2750, 1500);
  const Sprout s{{9800, 2500, 1200}, Vec3(0.4, 0.7, -0.6).normalized()};
  SproutStressParameters with;
  with.far_field = false;
  with.mirror_planes = {{0, S[0]}, {1, S[1]}, {2, S[2]}};
  const SproutStressField imaged({s}, with);
  EXPECT_EQ(imaged.source_count(), 8u);

  std::vector<Sprout> explicit_images;
  for (int mask = 0; mask < 8; ++mask) {  // reflect each chosen coordinate by hand
    Sprout m = s;
    for (int a = 0; a < 3; ++a)
      if (mask & (1 << a)) {
        m.position[a] = 2 * S[a] - m.position[a];
        m.direction[a] = -m.direction[a];
      }
    explicit_images.push_back(m);
  }
  SproutStressParameters without;
  without.far_field = false;
  const SproutStressField plain(explicit_images, without);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 30; ++i) {
    const Vec3 x(S[0] * u(rng), S[1] * u(rng), S[2] * u(rng));
    Mat3 want = Mat3::Zero();
    for (const Sprout& m : explicit_images) want += closed_form(m, x, with.magnitude, with.decay, 2);
    EXPECT_LT(rel(imaged.evaluate(x, false).stress, want), 1e-12);
    EXPECT_LT(rel(imaged.evaluate(x, false).stress, plain.evaluate(x, false).stress), 1e-12);
  }
  // A point on a mirror plane: the tensor is symmetric under the reflection (σ_xy = σ_xz = 0).
  const Mat3 on = imaged.evaluate(Vec3(S[0], 1000, 700), false).stress;
  EXPECT_LT(std::abs(on(0, 1)) + std::abs(on(0, 2)), 1e-12 * on.norm());
}

TEST(ActiveStressGradient, MatchesCentralDifferencesForSeveralExponentsWithDefaultSettings) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> box(0, 2000);
  std::vector<Sprout> sprouts;
  for (int i = 0; i < 200; ++i) sprouts.push_back({{box(rng), box(rng), box(rng)}, random_unit(rng)});
  for (double N : {2.0, 3.5, 6.0, 0.0}) {
    SproutStressParameters p;
    p.angular_exponent = N;
    const SproutStressField field(sprouts, p);
    for (int i = 0; i < 10; ++i) {
      const Vec3 x(box(rng), box(rng), box(rng));
      EXPECT_LT(gradient_error(field, x), 1e-6) << "N " << N;
    }
  }
}

TEST(ActiveStressGradient, MatchesCentralDifferencesInsideTheCutoffTaper) {
  // One sprout and points whose distance lies inside the taper band [0.8 r_c, r_c].
  SproutStressParameters p;
  p.cutoff_radius = 1000;
  p.cutoff_taper = 0.2;
  const Sprout s{{0, 0, 0}, Vec3(0, 1, 1).normalized()};
  const SproutStressField field({s}, p);
  std::mt19937_64 rng(5);
  for (double d : {850.0, 900.0, 955.0, 990.0}) {
    const Vec3 x = -d * random_unit(rng);
    EXPECT_LT(gradient_error(field, x), 1e-6) << d;
  }
  // Taper values: untouched before the band, zero from r_c on, ½ in the middle.
  const SproutStressField uncut({s}, SproutStressParameters{});
  const Vec3 dir = -Vec3(0, 1, 1).normalized();
  EXPECT_EQ(field.evaluate(700 * dir, false).stress, uncut.evaluate(700 * dir, false).stress);
  EXPECT_EQ(field.evaluate(1000.01 * dir, false).stress.norm(), 0.0);
  EXPECT_LT(field.evaluate(1000 * dir, false).stress.norm(),  // ‖r‖ = r_c up to rounding
            1e-12 * uncut.evaluate(1000 * dir, false).stress.norm());
  EXPECT_NEAR(field.evaluate(900 * dir, false).stress.trace(),
              0.5 * uncut.evaluate(900 * dir, false).stress.trace(), 1e-13 * p.magnitude);
}

TEST(ActiveStressGradient, MatchesCentralDifferencesWithTheFarFieldActive) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Sprout> sprouts;
  for (int i = 0; i < 3000; ++i)
    sprouts.push_back({{3000 * u(rng), 2000 * u(rng), 1500 * u(rng)}, random_unit(rng)});
  for (const auto& [N, blend] : {std::pair{2.0, 1.0}, {2.0, 0.25}, {4.0, 1.0}}) {
    SproutStressParameters p;
    p.angular_exponent = N;
    p.far_field = true;
    p.far_field_opening = 2.0;
    p.far_field_blend = blend;
    p.cutoff_radius = 2500;
    p.mirror_planes = {{2, 1500}};
    const SproutStressField field(sprouts, p);
    ASSERT_TRUE(field.far_field_active());
    for (int i = 0; i < 12; ++i) {
      const Vec3 x(3000 * u(rng), 2000 * u(rng), 1500 * u(rng));
      EXPECT_LT(gradient_error(field, x), 1e-6) << "N " << N << " point " << i;
    }
  }
}

TEST(ActiveStressRamp, KnownValues) {
  const std::array<double, 4> r{-0.004, 1.0081, 3.0, 0.5436};  // model.md §4
  EXPECT_DOUBLE_EQ(active_stress_ramp(3.0, r), -0.004 + 1.0081 / 2);  // midpoint at t = r2
  EXPECT_NEAR(active_stress_ramp(60.0, r), -0.004 + 1.0081, 1e-15);    // saturated
  EXPECT_NEAR(active_stress_ramp(-60.0, r), -0.004, 1e-15);            // before onset
  // A logistic is point-symmetric about its midpoint: S(r2 + d) + S(r2 − d) = 2 r0 + r1.
  for (double d : {0.1, 0.5, 1.7})
    EXPECT_NEAR(active_stress_ramp(3 + d, r) + active_stress_ramp(3 - d, r), 2 * -0.004 + 1.0081,
                1e-15);
  // Hand-evaluated: t = 0, exp(3/0.5436) = 249.3266..., S = −0.004 + 1.0081/250.3266... = 2.7138e-5
  EXPECT_NEAR(active_stress_ramp(0.0, r), 2.71385e-5, 1e-9);
  EXPECT_THROW(active_stress_ramp(1.0, {0, 1, 3, 0}), std::invalid_argument);
}

// Tilted mirror planes: the field of sprouts turned by R with the planes turned by R is the
// turned field, σ'(R x) = R σ(x) Rᵀ: exactly for the exact sum; for the production field (the
// far field's cells are fixed in space, so turning moves sprouts between cells) to its own error.
TEST(ActiveStressImages, FollowTiltedPlanes) {
  const Vec3 S(10250, 2750, 1500);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Sprout> sprouts;
  for (int i = 0; i < 400; ++i) sprouts.push_back({Vec3(S[0] * u(rng), S[1] * u(rng), S[2] * u(rng)), random_unit(rng)});
  const Mat3 r = rotation(Vec3(1, 2, 3), 0.7);
  std::vector<Sprout> turned = sprouts;
  for (auto& s : turned) s.position = r * s.position, s.direction = r * s.direction;
  for (const bool far : {false, true}) {
    SproutStressParameters axis, tilted;
    axis.far_field = tilted.far_field = far;
    axis.mirror_planes = {{0, S[0]}, {1, S[1]}, {2, S[2]}};
    for (int a = 0; a < 3; ++a) tilted.mirror_planes.push_back({-1, (r * Vec3::Unit(a)).dot(r * S), r * Vec3::Unit(a)});
    const SproutStressField plain(sprouts, axis), rotated(turned, tilted);
    EXPECT_EQ(rotated.source_count(), 8 * sprouts.size());
    double worst = 0;
    for (int i = 0; i < 40; ++i) {
      const Vec3 x(S[0] * u(rng), S[1] * u(rng), S[2] * u(rng));
      const Mat3 want = r * plain.evaluate(x, false).stress * r.transpose();
      worst = std::max(worst, rel(rotated.evaluate(r * x, false).stress, want));
    }
    std::printf("tilted planes, far field %s: max relative difference from the turned field %.2e\n", far ? "on" : "off", worst);
    EXPECT_LT(worst, far ? 3e-3 : 1e-11);
  }
  SproutStressParameters q;  // planes at 60°: their images are no longer the 2^k reflections
  q.mirror_planes = {{-1, 0, Vec3(1, 0, 0)}, {-1, 0, Vec3(0.5, std::sqrt(0.75), 0)}};
  EXPECT_THROW(SproutStressField(sprouts, q), std::invalid_argument);
  q.mirror_planes = {{-1, 0, Vec3(1, 1, 0)}};  // not a unit normal
  EXPECT_THROW(SproutStressField(sprouts, q), std::invalid_argument);
}

TEST(ActiveStressInput, BadInputIsRejectedWithAReason) {
  const Sprout good{{0, 0, 0}, {1, 0, 0}};
  const SproutStressParameters p;
  EXPECT_THROW(SproutStressField({{{0, 0, 0}, {0, 0, 0}}}, p), std::invalid_argument);
  EXPECT_THROW(SproutStressField({{{NAN, 0, 0}, {1, 0, 0}}}, p), std::invalid_argument);
  auto bad = [&](auto mutate) {
    SproutStressParameters q;
    mutate(q);
    EXPECT_THROW(SproutStressField({good}, q), std::invalid_argument);
  };
  bad([](auto& q) { q.cutoff_radius = -1; });
  bad([](auto& q) { q.cutoff_taper = 1.0; });
  bad([](auto& q) { q.angular_exponent = -2; });
  bad([](auto& q) { q.decay = NAN; });
  bad([](auto& q) { q.far_field_opening = 1.0; });
  bad([](auto& q) { q.far_field_blend = 0.0; });
  bad([](auto& q) { q.mirror_planes = {{0, 1}, {0, 2}}; });
  bad([](auto& q) { q.mirror_planes = {{3, 1}}; });
  const SproutStressField field({good}, p);
  EXPECT_THROW(field.evaluate(Vec3(0, INFINITY, 0), false), std::invalid_argument);
  std::vector<StressSample> out;
  EXPECT_THROW(field.evaluate({Vec3(1, 1, 1), Vec3(NAN, 0, 0)}, false, out), std::invalid_argument);
  try {
    SproutStressField({{{0, 0, 0}, {0, 0, 0}}}, p);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("direction"), std::string::npos);
  }
  // Widely spread sprouts: the grid stays small and the sum exact (the far one contributes 0).
  const Sprout near_one{{0, 0, 0}, {0, 0, 1}}, far_one{{1e12, -1e12, 3e11}, {1, 0, 0}};
  const SproutStressField spread({near_one, far_one}, p);
  const Vec3 x(10, 20, -300);
  EXPECT_LT(rel(spread.evaluate(x, false).stress, closed_form(near_one, x, p.magnitude, p.decay, 2)),
            1e-12);
  EXPECT_THROW(SproutStressField({good, {{1e308, 0, 0}, {1, 0, 0}}, {{-1e308, 0, 0}, {1, 0, 0}}}, p),
               std::invalid_argument);
  // No sprouts is valid: zero stress.
  const SproutStressField none({}, p);
  EXPECT_EQ(none.evaluate(Vec3(1, 2, 3), true).stress.norm(), 0.0);
}
