// The serial lockstep scheme on its own, against in-memory services: the call order it promises
// (coupling/coupling_scheme.hpp, coupling/serial_lockstep.hpp) and what each request carries.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "orchestrator/coupling/serial_lockstep.hpp"

namespace {

using namespace angio::orchestrator;

// Answers every request with closed forms and writes down what it was asked, in order.
class ScriptedServices : public CoupledServices {
 public:
  std::vector<std::string>* log;
  std::vector<v1::GrowthStep> grows;
  std::vector<v1::MechanicsSolve> solves;

  explicit ScriptedServices(std::vector<std::string>* l) : log(l) {}

  v1::GrowthReply grow(std::uint32_t step, v1::GrowthStep request) override {
    log->push_back("grow " + std::to_string(step));
    grows.push_back(request);
    v1::GrowthReply reply;
    reply.mutable_sprouts()->add_positions(step);  // one sprout, marked by its step
    reply.add_phi(0.1 * step);
    reply.add_density(2.0);
    return reply;
  }
  v1::MechanicsReply solve(std::uint32_t step, std::uint32_t iteration,
                           v1::MechanicsSolve request) override {
    log->push_back("solve " + std::to_string(step) + "." + std::to_string(iteration));
    solves.push_back(request);
    v1::MechanicsReply reply;
    auto* k = reply.mutable_kinematics();
    k->add_displacement(10.0 * step + iteration);  // the totals of this solve
    k->add_displacement_increment(1.0 + iteration);
    k->add_jacobian(1.0 - 0.01 * step);
    return reply;
  }
};

class RecordingListener : public StepListener {
 public:
  std::vector<std::string>* log;
  std::vector<Step> completed;
  std::vector<std::size_t> solve_counts;

  explicit RecordingListener(std::vector<std::string>* l) : log(l) {}

  void step_started(const Step& step) override {
    log->push_back("started " + std::to_string(step.index));
  }
  bool needs_network(const Step& step) override {
    log->push_back("needs_network " + std::to_string(step.index));
    return step.kind != StepKind::kCoupled;
  }
  void step_completed(const StepResult& result) override {
    log->push_back("completed " + std::to_string(result.step.index));
    completed.push_back(result.step);
    solve_counts.push_back(result.solves.size());
  }
};

TEST(SerialLockstep, KeepsTheDocumentedCallOrder) {
  std::vector<std::string> log;
  ScriptedServices services(&log);
  RecordingListener listener(&log);
  SerialLockstep scheme({0.5, 1.0}, 2);
  scheme.run(services, listener);
  const std::vector<std::string> expected{
      "started 0", "needs_network 0", "grow 0", "solve 0.0", "solve 0.1", "completed 0",
      "started 1", "needs_network 1", "grow 1", "solve 1.0", "solve 1.1", "completed 1",
      "started 2", "needs_network 2", "grow 2", "solve 2.0", "solve 2.1", "completed 2",
      "started 3", "needs_network 3", "grow 3",                           "completed 3"};
  EXPECT_EQ(log, expected);
  ASSERT_EQ(listener.completed.size(), 4u);
  EXPECT_EQ(listener.completed[0].kind, StepKind::kInitial);
  EXPECT_EQ(listener.completed[1].kind, StepKind::kCoupled);
  EXPECT_EQ(listener.completed[2].kind, StepKind::kCoupled);
  EXPECT_EQ(listener.completed[3].kind, StepKind::kFinal);
  EXPECT_EQ(listener.solve_counts, (std::vector<std::size_t>{2, 2, 2, 0}));
}

TEST(SerialLockstep, GrowthIntervalsAndApplyOnlySteps) {
  std::vector<std::string> log;
  ScriptedServices services(&log);
  RecordingListener listener(&log);
  SerialLockstep scheme({0.5, 1.0}, 1);
  scheme.run(services, listener);
  ASSERT_EQ(services.grows.size(), 4u);
  const double begin[] = {0, 0, 0.5, 1.0}, end[] = {0, 0.5, 1.0, 1.0};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(services.grows[i].time_begin(), begin[i]) << i;
    EXPECT_DOUBLE_EQ(services.grows[i].time_end(), end[i]) << i;
    // The network and fields exactly where the listener asked for them.
    EXPECT_EQ(services.grows[i].include_network(), i == 0 || i == 3) << i;
    EXPECT_EQ(services.grows[i].include_fields(), i == 0 || i == 3) << i;
  }
  EXPECT_FALSE(services.grows[0].has_kinematics());  // nothing has moved before step 0
  for (std::size_t i = 1; i < 4; ++i) EXPECT_TRUE(services.grows[i].has_kinematics()) << i;
}

TEST(SerialLockstep, TheInitialSolveHasNoSproutsAndLaterOnesHaveTheirStepsSprouts) {
  std::vector<std::string> log;
  ScriptedServices services(&log);
  RecordingListener listener(&log);
  SerialLockstep scheme({0.5, 1.0}, 1);
  scheme.run(services, listener);
  ASSERT_EQ(services.solves.size(), 3u);
  EXPECT_FALSE(services.solves[0].has_sprouts());
  EXPECT_DOUBLE_EQ(services.solves[0].time(), 0.0);
  for (std::size_t n = 1; n < 3; ++n) {
    ASSERT_EQ(services.solves[n].sprouts().positions_size(), 1);
    EXPECT_DOUBLE_EQ(services.solves[n].sprouts().positions(0), n);
    EXPECT_DOUBLE_EQ(services.solves[n].phi(0), 0.1 * n);
    EXPECT_DOUBLE_EQ(services.solves[n].density(0), 2.0);
  }
  EXPECT_DOUBLE_EQ(services.solves[1].time(), 0.5);
  EXPECT_DOUBLE_EQ(services.solves[2].time(), 1.0);
}

TEST(SerialLockstep, SeveralSolvesHandGrowthTheLastTotalsAndTheSumOfIncrements) {
  std::vector<std::string> log;
  ScriptedServices services(&log);
  RecordingListener listener(&log);
  SerialLockstep scheme({1.0}, 3);
  scheme.run(services, listener);
  ASSERT_EQ(services.grows.size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) {
    const auto& k = services.grows[i].kinematics();
    const double step = static_cast<double>(i - 1);  // the step whose solves it carries
    EXPECT_DOUBLE_EQ(k.displacement(0), 10.0 * step + 2);  // the third solve's totals
    EXPECT_DOUBLE_EQ(k.displacement_increment(0), 1.0 + 2.0 + 3.0);
    EXPECT_DOUBLE_EQ(k.jacobian(0), 1.0 - 0.01 * step);
  }
}

}  // namespace
