// The paper's LAC set-up with the production active-stress field (SproutStressField).
#include <gtest/gtest.h>

#include <cmath>

#include "fe_helpers.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"

using namespace angio::mechanics;
using namespace angio::mechanics::testing;

namespace {
const Vec3 kGelLo(0, 0, 0), kGelHi(10250, 2750, 1500);

void print_history(const SolverReport& r) {
  std::printf("%-4s %-12s %-12s\n", "it", "residual", "displacement");
  for (std::size_t i = 0; i < r.residual_norms.size(); ++i)
    std::printf("%-4zu %-12.3e %-12.3e\n", i + 1, r.residual_norms[i], r.displacement_norms[i]);
  std::printf("linear solver: %s; field evaluations %d; sprout pairs per evaluation: %llu\n", r.linear_solver.c_str(), r.field_evaluations,
              static_cast<unsigned long long>(r.sprout_pairs));
}
}  // namespace

TEST(LacGel, FirstLoadedSolveConvergesTightlyAndContractsInwards) {
  // model.md §4: the reference implementation stalled ~5× above a 1e-3 displacement tolerance on
  // this solve (≈4.2k sprouts × 8 images, 784 elements). Ours must reach 1e-8 / 1e-6.
  auto s = lac_setup({28, 7, 4});
  ASSERT_EQ(s.mesh.element_count(), 784u);
  auto p = gel_parameters();
  p.active.field.cutoff_radius = 2800;
  auto b = make_backend("finite_strain", sprout_field_factory());
  b->initialise(s, p);
  MechanicsLoads init;  // the initial no-load solve
  const auto r0 = b->solve(init, kPublishedDt);
  ASSERT_TRUE(r0.report.converged);
  EXPECT_EQ(r0.report.newton_iterations, 0);
  MechanicsLoads l;
  l.time_days = 0.79;  // end of the first published growth step
  l.sprouts = random_sprouts(4200, kGelLo, kGelHi, 2015);
  const auto r = b->solve(l, kPublishedDt);
  print_history(r.report);
  const auto c = contraction(s, r);
  std::printf("contraction: exx %.6e eyy %.6e ezz %.6e\n", c.exx, c.eyy, c.ezz);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  EXPECT_EQ(r.report.cutbacks, 0);
  ASSERT_FALSE(r.report.residual_norms.empty());
  EXPECT_LE(r.report.residual_norms.back(), 1e-8);
  EXPECT_LE(r.report.displacement_norms.back(), 1e-6);
  EXPECT_LE(r.report.newton_iterations, 8);
  EXPECT_GT(c.eyy, 0);
  EXPECT_GT(c.ezz, 0);
  EXPECT_EQ(c.exx, 0.0);  // the clamped x_min face: exactly zero
  EXPECT_GT(r.report.min_jacobian, 0);
}

TEST(LacGel, ProductionFieldAgreesWithTheDirectSumAtSolveLevel) {
  auto s = lac_setup({7, 2, 1});
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  p.active.time_ramp = false;
  p.active.field.cutoff_radius = 0;  // every pair, exactly: the two must agree to roundoff
  p.active.field.far_field = false;
  p.solver.active_stress_tolerance = 0;  // refresh to the true field: no linearisation error either
  MechanicsLoads l;
  l.sprouts = random_sprouts(60, kGelLo, kGelHi, 4);
  auto a = make_backend("finite_strain", sprout_field_factory());
  auto d = make_backend("finite_strain", direct_sum_factory());
  a->initialise(s, p);
  d->initialise(s, p);
  const auto ra = a->solve(l, kPublishedDt), rd = d->solve(l, kPublishedDt);
  ASSERT_TRUE(ra.report.converged && rd.report.converged);
  const double relative = max_relative_difference(ra.displacement, rd.displacement);
  std::printf("SproutStressField vs direct sum: max |Δu| / max |u| = %.3e\n", relative);
  EXPECT_LT(relative, 1e-7);
}
