// Failure cases the stability map found (bench/mechanics/stability_map.cpp, docs/speed_accuracy.md),
// on the fixed growth history of the time-scheme tests with the load scaled up:
//   × 10: the split active stress's refreshes did not settle (the gel moves ~0.3 of its size in
//         one solve) and the solve failed, where Newton on the exact σ_A converges: the backend now
//         redoes such a solve with the exact σ_A, and its answer is the 1e-12 answer;
//   × 100: elements invert: the solve fails with that cause, never with a converged reply;
// and the service's check of its own reply: a converged solve whose outputs are not finite is an
// Error, never a reply (issue 14).
#include <gtest/gtest.h>

#include <cmath>

#include "handler_helpers.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"
#include "mechanics_service/service/mechanics_handler.hpp"
#include "protocol/defaults.hpp"

using namespace angio;
using namespace angio::mechanics;
namespace v1 = protocol::v1;

namespace {

v1::Envelope scaled_init(double load, double residual_tolerance) {
  v1::MechanicsConfig c = protocol::default_mechanics_config();
  c.mutable_fibres()->set_quadrature_points(80);
  c.mutable_active_stress()->set_magnitude(1e-9 * load);
  c.mutable_solver()->set_residual_tolerance(residual_tolerance);
  c.mutable_solver()->set_displacement_tolerance(residual_tolerance * 100);
  return mechanics::testing::coarse_lac_init(c);
}

struct Driven {
  std::vector<v1::Envelope> replies;
  double eyy = 0;
};

// Init, the no-load solve, then the history's steps at one solve each, stopping at an Error.
Driven drive(double load, double residual_tolerance = 1e-8) {
  MechanicsHandler h(sprout_field_factory());
  Driven d;
  d.replies.push_back(h.handle(scaled_init(load, residual_tolerance)));
  for (int step = 0; step <= mechanics::testing::kHistorySteps; ++step) {
    d.replies.push_back(h.handle(mechanics::testing::history_solve(step, step ? mechanics::testing::kHistoryStepDays : 0)));
    if (!d.replies.back().has_mechanics_reply()) break;
    d.eyy = mechanics::testing::coarse_lac_contraction(d.replies.back().mechanics_reply()).eyy;
  }
  return d;
}

}  // namespace

TEST(Stability, SplitActiveStressFailureIsRedoneWithTheExactOne) {
  const Driven d = drive(10);
  ASSERT_EQ(d.replies.size(), 2u + mechanics::testing::kHistorySteps);  // Init, steps 0 .. 3
  for (std::size_t i = 1; i < d.replies.size(); ++i)
    ASSERT_TRUE(d.replies[i].has_mechanics_reply() && d.replies[i].mechanics_reply().report().converged())
        << "reply " << i << ": " << d.replies[i].DebugString().substr(0, 400);
  const auto& first_loaded = d.replies[2].mechanics_reply().report();
  EXPECT_TRUE(first_loaded.exact_active_stress_fallback()) << first_loaded.message();
  EXPECT_NE(first_loaded.message().find("exact active stress"), std::string::npos) << first_loaded.message();
  // The answer is the converged one: the same history solved to 1e-12.
  const Driven tight = drive(10, 1e-12);
  ASSERT_GT(tight.eyy, 0.3);
  EXPECT_NEAR(d.eyy, tight.eyy, 1e-6 * tight.eyy);
}

TEST(Stability, AnInvertingLoadFailsWithItsCause) {
  const Driven d = drive(100);
  ASSERT_EQ(d.replies.size(), 3u) << "the first loaded solve must fail";
  const v1::Envelope& r = d.replies.back();
  ASSERT_TRUE(r.has_error()) << r.DebugString().substr(0, 400);
  EXPECT_TRUE(r.error().code() == v1::ELEMENT_INVERTED || r.error().code() == v1::SOLVE_FAILED) << r.error().reason();
  EXPECT_FALSE(r.error().reason().empty());
}

namespace {

// The production field, except that it answers NaN when asked for one point per element (the
// output evaluation at the element centres, after the solve converged): a backend fault that
// only the service's check of its own reply can catch.
class PoisonedOutputs final : public ActiveStressSource {
 public:
  PoisonedOutputs(std::unique_ptr<ActiveStressSource> real, std::size_t elements)
      : real_(std::move(real)), elements_(elements) {}
  void evaluate(const std::vector<Vec3>& points, bool with_gradient, std::vector<StressSample>& out) const override {
    real_->evaluate(points, with_gradient, out);
    if (points.size() == elements_)
      for (auto& s : out) s.stress(0, 0) = std::nan("");
  }

 private:
  std::unique_ptr<ActiveStressSource> real_;
  std::size_t elements_;
};

}  // namespace

TEST(MechanicsSelfCheck, AConvergedSolveWithAnInvalidOutputIsAnErrorNotAReply) {
  const ActiveStressFactory real = sprout_field_factory();
  MechanicsHandler h([&](const std::vector<Sprout>& s, const SproutStressParameters& p) {
    return std::unique_ptr<ActiveStressSource>(std::make_unique<PoisonedOutputs>(real(s, p), 14));
  });
  ASSERT_TRUE(h.handle(scaled_init(1, 1e-8)).has_init_reply());
  ASSERT_TRUE(h.handle(mechanics::testing::history_solve(0, 0)).has_mechanics_reply());  // no sprouts, no σ_A
  const v1::Envelope r = h.handle(mechanics::testing::history_solve(1, mechanics::testing::kHistoryStepDays));
  ASSERT_TRUE(r.has_error()) << r.DebugString().substr(0, 300);
  EXPECT_EQ(r.error().code(), v1::SOLVE_FAILED);
  EXPECT_NE(r.error().reason().find("the solve ended on invalid values"), std::string::npos) << r.error().reason();
  EXPECT_NE(r.error().reason().find("active_stress"), std::string::npos) << r.error().reason();
}
