// The two viscoelastic time schemes (Eqs. 19-20) under refinement of the solves per growth step,
// path by path: one fixed growth history is driven through the mechanics handler with k solves
// per step, each covering dt/k days with the step's sprouts, φ and ρ, exactly as SerialLockstep
// sends them. Without growth in the loop there is no seed noise, so the change between k and 2k
// is the time-discretisation error itself and its observed order can be measured (the coupled
// seed bands cannot resolve it: docs/validation.md, "Convergence in time").
#include <gtest/gtest.h>

#include "fe_helpers.hpp"
#include "handler_helpers.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"
#include "mechanics_service/service/mechanics_handler.hpp"
#include "protocol/defaults.hpp"

#include <cmath>
#include <cstdio>

using namespace angio;
using namespace angio::mechanics;
namespace v1 = protocol::v1;

namespace {

constexpr double kStepDays = mechanics::testing::kHistoryStepDays;
constexpr int kGrowthSteps = mechanics::testing::kHistorySteps;
// a = 270× the paper's value, so that these few sprouts strain the coarse gel by ≈ 4.5 % in three
// steps, the strains of a LAC run near day 4, where the moving configuration matters.
constexpr double kMagnitude = 1e-9;

v1::Envelope init_envelope(v1::ViscoelasticTimeScheme scheme) {
  v1::MechanicsConfig c = protocol::default_mechanics_config();
  c.mutable_fibres()->set_quadrature_points(80);
  c.mutable_viscoelastic()->set_time_scheme(scheme);
  c.mutable_active_stress()->set_magnitude(kMagnitude);
  return mechanics::testing::coarse_lac_init(c);
}

v1::Envelope solve_envelope(int step, double time_step_days) {
  return mechanics::testing::history_solve(step, time_step_days);
}

// ε_yy after kGrowthSteps growth steps of k solves each (after the no-load solve of step 0).
double contraction_after(v1::ViscoelasticTimeScheme scheme, int solves_per_step) {
  MechanicsHandler h(sprout_field_factory());
  h.handle(init_envelope(scheme));
  h.handle(solve_envelope(0, 0.0));
  double eyy = 0;
  for (int step = 1; step <= kGrowthSteps; ++step)
    for (int i = 0; i < solves_per_step; ++i) {
      const v1::Envelope r = h.handle(solve_envelope(step, kStepDays / solves_per_step));
      EXPECT_TRUE(r.has_mechanics_reply() && r.mechanics_reply().report().converged()) << r.DebugString().substr(0, 300);
      eyy = mechanics::testing::coarse_lac_contraction(r.mechanics_reply()).eyy;
    }
  return eyy;
}

}  // namespace

TEST(ViscoelasticTimeScheme, PhysicalSchemeConvergesAtFirstOrderInTheSolvesPerStep) {
  std::vector<double> e;
  for (int k : {1, 2, 4, 8}) e.push_back(contraction_after(v1::PHYSICAL, k));
  std::printf("physical scheme, ε_yy after %d steps at k = 1, 2, 4, 8 solves per step:\n", kGrowthSteps);
  for (double v : e) std::printf("  %.12e\n", v);
  ASSERT_GT(e.back(), 0.0);
  for (std::size_t i = 0; i + 2 < e.size(); ++i) {
    const double coarse = e[i + 1] - e[i], fine = e[i + 2] - e[i + 1];
    const double order = std::log2(std::abs(coarse / fine));
    std::printf("  changes %+.3e → %+.3e: observed order %.3f\n", coarse, fine, order);
    EXPECT_NEAR(order, 1.0, 0.25) << "k = " << (1 << i) << " → " << (2 << i) << " → " << (4 << i);
    EXPECT_GT(coarse * fine, 0.0) << "the changes keep their sign in the asymptotic range";
  }
  // Richardson with p = 1: the time-converged answer, and how far one solve per step is from it.
  const double limit = 2 * e[3] - e[2];
  std::printf("  extrapolated limit %.6e; one solve per step is %+.2f %% off it\n", limit,
              100 * (e[0] - limit) / limit);
  EXPECT_LT(std::abs(e[0] - limit) / limit, 0.10);
}

TEST(ViscoelasticTimeScheme, PublishedSchemeCountsTheSolves) {
  // τ/Δt = 1e-4 per solve, whatever time the solve covers: in this dashpot regime every solve adds
  // roughly the same strain increment, so the answer scales with the solve count instead of
  // converging (why `physical` exists).
  const double one = contraction_after(v1::PUBLISHED, 1), two = contraction_after(v1::PUBLISHED, 2);
  const double four = contraction_after(v1::PUBLISHED, 4);
  std::printf("published scheme, ε_yy at k = 1, 2, 4: %.6e %.6e %.6e\n", one, two, four);
  EXPECT_NEAR(two / one, 2.0, 0.2);
  EXPECT_NEAR(four / two, 2.0, 0.2);
}

TEST(ViscoelasticTimeScheme, PhysicalSchemeConvergesOnShortStepsAndAtZeroTimeStep) {
  // With τ ≪ Δt the passive stress is γ (S_e,n − S_e,n−1), a small difference of large elastic
  // stresses; on a short step R_0 is small too, so the 1e-8 relative tolerance lies below the
  // rounding of S_e. The roundoff floor is measured against the terms before they cancel, so
  // these solves end converged (at the tolerance or the floor) instead of stalling at ~1e-6.
  MechanicsHandler h(sprout_field_factory());
  h.handle(init_envelope(v1::PHYSICAL));
  h.handle(solve_envelope(0, 0.0));
  constexpr int kShortSolves = 25;  // 0.01 d each, τ/Δt = 1.25e-3
  double eyy = 0;
  auto expect_converged = [](const v1::Envelope& r, const std::string& what) {
    ASSERT_TRUE(r.has_mechanics_reply()) << what << ": " << r.DebugString().substr(0, 300);
    const auto& rep = r.mechanics_reply().report();
    EXPECT_TRUE(rep.converged()) << what << ": " << rep.message();
    if (!rep.roundoff_converged() && rep.residual_norms_size() > 0) {
      EXPECT_LE(rep.residual_norms(rep.residual_norms_size() - 1), 1e-8) << what;
    }
  };
  for (int step = 1; step <= kGrowthSteps; ++step)
    for (int i = 0; i < kShortSolves; ++i) {
      const v1::Envelope r = h.handle(solve_envelope(step, kStepDays / kShortSolves));
      expect_converged(r, "step " + std::to_string(step) + " solve " + std::to_string(i + 1));
      eyy = mechanics::testing::coarse_lac_contraction(r.mechanics_reply()).eyy;
    }
  // The first-order sequence above extrapolates to 0.04472; 25 solves per step sit 1/25 of the
  // one-solve error (4.4 %) above it, i.e. ≈ 0.2 %.
  std::printf("physical scheme, %d solves per step: ε_yy %.6e\n", kShortSolves, eyy);
  EXPECT_NEAR(eyy, 0.04472, 0.01 * 0.04472);
  // A loaded solve covering no time (the elastic limit γ = 1, e^(−Δt/τ) = 1).
  expect_converged(h.handle(solve_envelope(kGrowthSteps, 0.0)), "Δt = 0 loaded solve");
}
