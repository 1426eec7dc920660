// The split active stress (docs/mechanics.md, "Split active stress"): σ_A = σ_near + σ_rest with
// the near sources summed exactly and only the smooth remainder linearised. Truth here is the
// production field itself evaluated at the moved points, and the strict scheme (refresh until
// the true residual converges) at solve level.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <omp.h>

#include "fe_helpers.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"

using namespace angio::mechanics;
using namespace angio::mechanics::testing;

namespace {
const Vec3 kGelLo(0, 0, 0), kGelHi(10250, 2750, 1500);

SproutStressParameters lac_field() {
  SproutStressParameters p;  // the model's a, b, N; far field on: the production default
  p.mirror_planes = {{0, 10250}, {1, 2750}, {2, 1500}};
  return p;
}

struct Errors {
  double split = 0, whole = 0;  // max ‖σ_model − σ_A‖ / ‖σ_A‖ over the points
};

// Expands σ_A about random points and compares both expansions with the field at points moved
// by `distance` in random directions.
Errors expansion_errors(const ActiveStressSource& field, const ActiveStressSource& near, double distance,
                        unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g;
  std::vector<Vec3> at(400), moved(at.size());
  for (std::size_t i = 0; i < at.size(); ++i) {
    at[i] = Vec3(10250 * u(rng), 2750 * u(rng), 1500 * u(rng));
    moved[i] = at[i] + distance * Vec3(g(rng), g(rng), g(rng)).normalized();
  }
  std::vector<StressSample> f0, n0, f1, n1;
  field.evaluate(at, true, f0);
  near.evaluate(at, true, n0);
  field.evaluate(moved, false, f1);
  near.evaluate(moved, false, n1);
  Errors e;
  for (std::size_t i = 0; i < at.size(); ++i) {
    const Vec3 d = moved[i] - at[i];
    Mat3 whole = f0[i].stress, rest = f0[i].stress - n0[i].stress;
    for (int k = 0; k < 3; ++k) {
      whole += f0[i].gradient[k] * d(k);
      rest += (f0[i].gradient[k] - n0[i].gradient[k]) * d(k);
    }
    const double scale = f1[i].stress.norm();
    e.whole = std::max(e.whole, (whole - f1[i].stress).norm() / scale);
    e.split = std::max(e.split, (rest + n1[i].stress - f1[i].stress).norm() / scale);
  }
  return e;
}

MechanicsParameters split_parameters(double tolerance) {
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  p.solver.active_stress_tolerance = tolerance;
  return p;
}

}  // namespace

TEST(SplitActiveStress, RemainderIsLinearisedToSecondOrderInTheDecayLength) {
  // The remainder holds only sources beyond ~r_near/2 = 0.8/b, so its second derivatives are
  // ~b²‖σ‖: the expansion error is bounded by ½(b d)². Linearising the whole field instead is
  // limited by the nearest sprouts ((d/r)² with r the distance to them), far worse.
  const auto field = sprout_field_factory()(random_sprouts(5000, kGelLo, kGelHi, 11), lac_field());
  const double b = lac_field().decay;
  const auto near = field->near_part(1.6 / b, 0.5);
  ASSERT_NE(near, nullptr);
  const Errors e1 = expansion_errors(*field, *near, 1.0, 5), e4 = expansion_errors(*field, *near, 4.0, 5);
  std::printf("d = 1 µm: split %.3e, whole %.3e; d = 4 µm: split %.3e, whole %.3e; ½(bd)² = %.3e, %.3e\n",
              e1.split, e1.whole, e4.split, e4.whole, 0.5 * b * b, 8 * b * b);
  EXPECT_LT(e1.split, 0.5 * b * b * 1.0);
  EXPECT_LT(e4.split, 0.5 * b * b * 16.0);
  // Second order: four times the distance, ~sixteen times the error.
  EXPECT_GT(e4.split / e1.split, 10.0);
  EXPECT_LT(e4.split / e1.split, 22.0);
  EXPECT_GT(e1.whole, 20 * e1.split);
}

TEST(SplitActiveStress, NearPartOfAShortCutoffFieldIsTheWholeField) {
  auto p = lac_field();
  p.cutoff_radius = 300;
  const auto field = sprout_field_factory()(random_sprouts(500, kGelLo, kGelHi, 3), p);
  const auto near = field->near_part(400, 0.5);
  std::vector<Vec3> x{{1000, 500, 700}, {9000, 2700, 1490}};
  std::vector<StressSample> a, n;
  field->evaluate(x, true, a);
  near->evaluate(x, true, n);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ((a[i].stress - n[i].stress).norm(), 0.0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ((a[i].gradient[k] - n[i].gradient[k]).norm(), 0.0);
  }
}

TEST(SplitActiveStress, SolvesAgreeWithTheStrictSchemeAndReportTheirError) {
  // Two consecutive solves (cold, then warm-started) of a coarse LAC gel: the split scheme with
  // the default tolerance against the strict scheme (refresh until the true residual converges).
  const auto s = lac_setup({14, 4, 2});
  const double tolerance = SolverParameters{}.active_stress_tolerance;
  auto split = make_backend("finite_strain", sprout_field_factory());
  auto strict = make_backend("finite_strain", sprout_field_factory());
  split->initialise(s, split_parameters(tolerance));
  strict->initialise(s, split_parameters(0));
  MechanicsLoads l;
  l.time_days = 3;
  l.sprouts = random_sprouts(3000, kGelLo, kGelHi, 7);
  int split_evaluations = 0, strict_evaluations = 0;
  for (int i = 0; i < 3; ++i, l.time_days += kPublishedDt / 86400) {
    const auto a = split->solve(l, kPublishedDt), b = strict->solve(l, kPublishedDt);
    ASSERT_TRUE(a.report.converged && b.report.converged) << a.report.message << b.report.message;
    const double du = max_relative_difference(a.displacement, b.displacement);
    std::printf("solve %d: field evaluations split %d strict %d, linearisation error %.2e, max |Δu|/max |u| %.2e\n",
                i + 1, a.report.field_evaluations, b.report.field_evaluations,
                a.report.active_stress_linearisation_error, du);
    EXPECT_LE(a.report.active_stress_linearisation_error, tolerance);
    EXPECT_EQ(b.report.active_stress_linearisation_error, 0.0);  // strict: ends on the true field
    // A σ_A error ε moves the answer by about ε relative (the load is linear in σ_A).
    EXPECT_LT(du, tolerance);
    split_evaluations += a.report.field_evaluations;
    strict_evaluations += b.report.field_evaluations;
  }
  EXPECT_LT(split_evaluations, strict_evaluations);
}

TEST(SplitActiveStress, ATightToleranceRefreshesUntilTheTrueField) {
  const auto s = lac_setup({14, 4, 2});
  auto tight = make_backend("finite_strain", sprout_field_factory());
  auto strict = make_backend("finite_strain", sprout_field_factory());
  tight->initialise(s, split_parameters(1e-14));
  strict->initialise(s, split_parameters(0));
  MechanicsLoads l;
  l.time_days = 3;
  l.sprouts = random_sprouts(3000, kGelLo, kGelHi, 7);
  const auto a = tight->solve(l, kPublishedDt), b = strict->solve(l, kPublishedDt);
  ASSERT_TRUE(a.report.converged && b.report.converged);
  EXPECT_GE(a.report.field_evaluations, 2);  // the check failed and the field was refreshed
  EXPECT_EQ(a.report.active_stress_linearisation_error, 0.0);
  EXPECT_LT(max_relative_difference(a.displacement, b.displacement), 1e-9);
}

TEST(SplitActiveStress, BadSettingsAreRejectedAtInitialise) {
  const auto s = lac_setup({7, 2, 1});
  auto bad = [&](auto change) {
    auto p = split_parameters(1e-5);
    change(p.solver);
    auto b = make_backend("finite_strain", sprout_field_factory());
    EXPECT_THROW(b->initialise(s, p), std::invalid_argument);
  };
  bad([](SolverParameters& sp) { sp.active_stress_tolerance = -1; });
  bad([](SolverParameters& sp) { sp.active_stress_tolerance = std::nan(""); });
  bad([](SolverParameters& sp) { sp.near_radius = -400; });
  bad([](SolverParameters& sp) { sp.near_taper = 1; });
  bad([](SolverParameters& sp) { sp.linearisation_check_points = 0; });
}

TEST(SplitActiveStress, ResultsDoNotDependOnTheThreadCount) {
  // The near part, the check's sample and the field are evaluated in parallel; each point's sum
  // runs in a fixed order, so one thread and two must give the same bits.
  const auto s = lac_setup({14, 4, 2});
  MechanicsLoads l;
  l.time_days = 3;
  l.sprouts = random_sprouts(2000, kGelLo, kGelHi, 9);
  std::vector<std::vector<double>> answers;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    auto p = split_parameters(SolverParameters{}.active_stress_tolerance);
    p.solver.threads = threads;
    auto b = make_backend("finite_strain", sprout_field_factory());
    b->initialise(s, p);
    std::vector<double> all;
    for (int i = 0; i < 2; ++i, l.time_days += kPublishedDt / 86400) {
      const auto r = b->solve(l, kPublishedDt);
      ASSERT_TRUE(r.report.converged);
      all.insert(all.end(), r.displacement.begin(), r.displacement.end());
      all.push_back(r.report.active_stress_linearisation_error);
    }
    answers.push_back(all);
    l.time_days = 3;
  }
  omp_set_num_threads(2);
  ASSERT_EQ(answers[0].size(), answers[1].size());
  for (std::size_t i = 0; i < answers[0].size(); ++i) ASSERT_EQ(answers[0][i], answers[1][i]) << "entry " << i;
}
