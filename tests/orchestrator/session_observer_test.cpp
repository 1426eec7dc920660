// A whole session in this process, on configs/small.yaml with the fake services, and one extra
// RunObserver registered through run_session(config, options, extra_observers): it must hear of
// every step, 0 through the final apply-only one, in the documented order, and of a failure with
// its typed cause.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "orchestrator/session/session.hpp"

namespace fs = std::filesystem;
using namespace angio::orchestrator;

namespace {

class RecordingObserver : public RunObserver {
 public:
  std::vector<std::string> events;
  std::vector<Step> steps;
  std::vector<std::size_t> solves;
  std::vector<bool> had_network;
  std::vector<std::size_t> stats_rows;  // stats.csv lines while each step was reported
  std::string run_dir;
  std::optional<RunOutcome> outcome;

  void run_started(const RunStart& start) override {
    events.push_back("run_started");
    run_dir = start.run_dir;
  }
  void service_started(const ServiceStart& s) override { events.push_back("started " + s.service); }
  void service_ready(const ServiceReady& s) override { events.push_back("ready " + s.service); }
  void step_completed(const StepResult& result, const StepTimings& timings) override {
    events.push_back("step " + std::to_string(result.step.index));
    steps.push_back(result.step);
    solves.push_back(result.solves.size());
    had_network.push_back(result.growth.network().segments_size() > 0);
    EXPECT_GE(timings.wall, 0.0);
    std::ifstream csv(run_dir + "/stats.csv");
    std::string line;
    std::size_t rows = 0;
    while (std::getline(csv, line)) ++rows;
    stats_rows.push_back(rows);
  }
  void run_finished(const RunOutcome& o) override {
    events.push_back("finished");
    outcome = o;
  }
};

class SessionObservers : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "angio-session-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
    else std::cerr << "kept " << dir_ << " for inspection\n";
  }
  // The small config with the fake services; `mechanics_extra`: more fake-service flags.
  RunConfig config(const std::string& name, const std::string& mechanics_extra = "",
                   std::vector<std::string> more = {}) {
    const std::string fake = ANGIO_FAKE_SERVICE;
    LoadOptions options;
    options.overrides = {"run.output_dir=" + dir_ + "/" + name,
                         "growth.launch.command=[\"" + fake + "\", \"--role\", \"growth\"]",
                         "mechanics.launch.command=[\"" + fake + "\", \"--role\", \"mechanics\"" +
                             mechanics_extra + "]"};
    options.overrides.insert(options.overrides.end(), more.begin(), more.end());
    return load_config(std::string(ANGIO_CONFIG_DIR) + "/small.yaml", options);
  }
  int run(const RunConfig& c, RecordingObserver& observer) {
    SessionOptions options;
    options.progress = ProgressMode::kQuiet;
    return run_session(c, options, {&observer});
  }
  std::string dir_;
};

TEST_F(SessionObservers, AnExtraObserverSeesEveryStepFromZeroToTheFinalOne) {
  RecordingObserver seen;
  ASSERT_EQ(run(config("ok"), seen), kExitCompleted);
  // small.yaml: 2 published steps to day 1, so steps 0, 1, 2 and the final apply-only step 3.
  const std::vector<std::string> expected{
      "run_started", "started growth", "started mechanics", "ready growth", "ready mechanics",
      "step 0",      "step 1",         "step 2",            "step 3",       "finished"};
  EXPECT_EQ(seen.events, expected);
  ASSERT_EQ(seen.steps.size(), 4u);
  const StepKind kinds[] = {StepKind::kInitial, StepKind::kCoupled, StepKind::kCoupled,
                            StepKind::kFinal};
  for (std::uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(seen.steps[i].index, i);
    EXPECT_EQ(seen.steps[i].kind, kinds[i]) << i;
  }
  EXPECT_DOUBLE_EQ(seen.steps[0].time_end, 0.0);
  EXPECT_DOUBLE_EQ(seen.steps[2].time_end, 1.0);
  EXPECT_DOUBLE_EQ(seen.steps[3].time_begin, 1.0);  // apply only: an empty growth interval
  EXPECT_DOUBLE_EQ(seen.steps[3].time_end, 1.0);
  EXPECT_EQ(seen.solves, (std::vector<std::size_t>{1, 1, 1, 0}));
  // The frame observer asked for the network at frame steps only (not at step N, the final
  // step stands for it), and our observer got the same replies.
  EXPECT_EQ(seen.had_network, (std::vector<bool>{true, true, false, true}));
  // Built-in observers are notified first: stats.csv already has the step's row (header + rows).
  EXPECT_EQ(seen.stats_rows, (std::vector<std::size_t>{2, 3, 4, 4}));
  ASSERT_TRUE(seen.outcome);
  EXPECT_EQ(seen.outcome->status, "completed");
  EXPECT_EQ(seen.outcome->exit_code, kExitCompleted);
  EXPECT_FALSE(seen.outcome->cause);
  EXPECT_EQ(seen.outcome->last_step, 3u);
  EXPECT_EQ(seen.outcome->last_request, "growth_step");
  EXPECT_TRUE(fs::exists(dir_ + "/ok/summary.json"));
}

TEST_F(SessionObservers, SeveralSolvesPerStepAreAllReported) {
  RecordingObserver seen;
  ASSERT_EQ(run(config("spp", "", {"coupling.solves_per_step=3"}), seen), kExitCompleted);
  EXPECT_EQ(seen.solves, (std::vector<std::size_t>{3, 3, 3, 0}));
}

TEST_F(SessionObservers, AnErrorReplyIsTheMechanicsServicesWithItsCode) {
  RecordingObserver seen;
  EXPECT_EQ(run(config("error", ", \"--error-at-step\", \"1\""), seen), kExitFailed);
  ASSERT_EQ(seen.steps.size(), 1u);  // step 0 only
  ASSERT_TRUE(seen.outcome && seen.outcome->cause);
  EXPECT_EQ(seen.outcome->status, "failed");
  EXPECT_EQ(seen.outcome->cause->origin, Origin::kMechanics);
  EXPECT_EQ(seen.outcome->cause->kind, FailureKind::kErrorReply);
  EXPECT_EQ(seen.outcome->cause->code, v1::SOLVE_FAILED);
  EXPECT_NE(seen.outcome->reason.find("reported an error during step 1 (mechanics_solve)"),
            std::string::npos)
      << seen.outcome->reason;
  EXPECT_EQ(seen.events.back(), "finished");
}

TEST_F(SessionObservers, ACrashIsADeathAndAHangATimeout) {
  RecordingObserver crashed;
  EXPECT_EQ(run(config("crash", ", \"--crash-at-step\", \"2\""), crashed), kExitFailed);
  EXPECT_EQ(crashed.steps.size(), 2u);  // steps 0 and 1
  ASSERT_TRUE(crashed.outcome && crashed.outcome->cause);
  EXPECT_EQ(crashed.outcome->cause->origin, Origin::kMechanics);
  EXPECT_EQ(crashed.outcome->cause->kind, FailureKind::kDied);

  RecordingObserver hung;
  EXPECT_EQ(run(config("stop", ", \"--stop-at-step\", \"1\"",
                       {"mechanics.launch.silence_timeout=1.0"}),
                hung),
            kExitFailed);
  ASSERT_TRUE(hung.outcome && hung.outcome->cause);
  EXPECT_EQ(hung.outcome->cause->origin, Origin::kMechanics);
  EXPECT_EQ(hung.outcome->cause->kind, FailureKind::kTimeout);
  EXPECT_EQ(hung.outcome->cause->code, v1::TIMEOUT);
}

TEST_F(SessionObservers, AGrowthServiceThatCannotStartIsGrowths) {
  RecordingObserver seen;
  RunConfig c = config("nostart");
  c.growth_launch.command.push_back("--role");
  c.growth_launch.command.push_back("neither");  // the fake's last --role wins: it exits 2
  EXPECT_EQ(run(c, seen), kExitFailed);
  EXPECT_TRUE(seen.steps.empty());
  ASSERT_TRUE(seen.outcome && seen.outcome->cause);
  EXPECT_EQ(seen.outcome->cause->origin, Origin::kGrowth);
  EXPECT_EQ(seen.outcome->cause->kind, FailureKind::kDied);
  EXPECT_NE(seen.outcome->reason.find("growth service (pid "), std::string::npos);
  EXPECT_NE(seen.outcome->reason.find("failed while starting: exited with status 2"),
            std::string::npos)
      << seen.outcome->reason;
}

}  // namespace
