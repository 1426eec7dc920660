// angio-run end to end, on configs/small.yaml: with the fake service (whose answers are closed
// forms, and which crashes, hangs or errs on demand) and with the real services when built.
#include <gtest/gtest.h>

#include <regex>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "e2e_support.hpp"
#include "protocol/trace.hpp"

namespace fs = std::filesystem;
using angio::test::AngioRun;
using nlohmann::json;

namespace {

std::string small_config() { return std::string(ANGIO_CONFIG_DIR) + "/small.yaml"; }

// Larger than every output of a fake run of the small config but its trace, which passes it
// after a few of the steps to day 6 (measured: trace.pb grows by ~10 KiB per step).
constexpr std::size_t kTraceLimitKiB = 48;

std::string slurp(const fs::path& p) { return angio::test::slurp(p.string()); }

using angio::test::fake_command;

class E2e : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = angio::test::make_temp_dir("angio-e2e"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
    else std::cerr << "kept " << dir_ << " for inspection\n";
  }
  std::string run_dir(const std::string& name) const { return dir_ + "/" + name; }

  // Arguments for a run of the small config into run_dir(name) with the fake services.
  std::vector<std::string> fake_args(const std::string& name, const std::string& mechanics_extra = "",
                                     std::vector<std::string> more = {}, const std::string& growth_extra = "") {
    std::vector<std::string> a{small_config(), "--progress", "json",
                               "--set", "run.output_dir=" + run_dir(name),
                               "--set", "growth.launch.command=" + fake_command("growth", growth_extra),
                               "--set", "mechanics.launch.command=" + fake_command("mechanics", mechanics_extra)};
    for (auto& m : more) {
      a.push_back("--set");
      a.push_back(m);
    }
    return a;
  }
  std::unique_ptr<AngioRun> start(const std::vector<std::string>& args, const std::string& name) {
    return std::make_unique<AngioRun>(args, dir_ + "/" + name + ".stderr");
  }
  // The pids of the services, from the "started" events.
  std::vector<int> service_pids(const AngioRun& run) {
    std::vector<int> pids;
    for (const auto& e : run.events())
      if (e.value("event", "") == "started" && e.contains("pid")) pids.push_back(e["pid"].get<int>());
    return pids;
  }
  int pid_of(const AngioRun& run, const std::string& service) {
    for (const auto& e : run.events())
      if (e.value("event", "") == "started" && e.value("service", "") == service) return e["pid"].get<int>();
    return -1;
  }
  void expect_no_orphans(const AngioRun& run) {
    const auto pids = service_pids(run);
    EXPECT_EQ(pids.size(), 2u);
    for (int pid : pids) EXPECT_TRUE(angio::test::wait_gone(pid, 3.0)) << "service pid " << pid << " survived";
  }
  static bool step_event(const json& e, int step) {
    return e.value("event", "") == "step" && e.value("step", -1) >= step;
  }
  std::string dir_;
};

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(slurp(p));
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST_F(E2e, FakeRunWritesTheRunDirectory) {
  auto run = start(fake_args("ok"), "ok");
  ASSERT_EQ(run->wait(60), 0) << run->output();
  const fs::path d = run_dir("ok");
  EXPECT_FALSE(fs::exists(d.string() + ".partial"));
  for (const char* f : {"config.yaml", "trace.pb", "stats.csv", "stats.csv-metadata.json", "summary.json", "mesh.pvd",
                        "vessels.pvd", "growth.log", "mechanics.log"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_FALSE(fs::exists(d / "FAILED"));
  // stats.csv: steps 0, 1, 2 (published steps to 1 day), contraction = the fake's c t.
  const auto rows = read_csv(d / "stats.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0][0], "step");
  EXPECT_EQ(rows[0][9], "exx");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double t = std::stod(rows[i][1]);
    EXPECT_NEAR(std::stod(rows[i][9]), 0.01 * t, 1e-12);
    EXPECT_EQ(std::stoul(rows[i][2]), 4 + std::lround(10 * t) + 1 /* seed 7 is odd */);
  }
  EXPECT_DOUBLE_EQ(std::stod(rows[3][1]), 1.0);
  EXPECT_NEAR(std::stod(rows[2][1]), 0.0637 * std::exp(9.0957 / (1 + 2.6073)), 1e-9);
  const json s = json::parse(slurp(d / "summary.json"));
  EXPECT_EQ(s["status"], "completed");
  EXPECT_NEAR(s["probes"]["exx"].get<double>(), 0.01, 1e-12);
  EXPECT_EQ(s["steps"], 2);
  EXPECT_EQ(s["services"]["mechanics"]["name"], "fake-mechanics");
  EXPECT_EQ(s["alignment_histogram"]["fractions"], json::array({0.25, 0.75}));
  // Provenance and units: the record says which build made it, where and when, in which units.
  EXPECT_EQ(s["build"], angio::protocol::build_id());
  EXPECT_FALSE(s["host"].get<std::string>().empty());
  EXPECT_TRUE(std::regex_match(s["finished_utc"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")));
  for (const char* key : {"time", "length", "probes", "phi", "wall_time_s"})
    EXPECT_TRUE(s["units"].contains(key)) << key;
  // stats.csv's CSVW sidecar names every column of the header, in order, with a unit.
  const json meta = json::parse(slurp(d / "stats.csv-metadata.json"));
  EXPECT_EQ(meta["url"], "stats.csv");
  ASSERT_EQ(meta["tableSchema"]["columns"].size(), rows[0].size());
  for (std::size_t i = 0; i < rows[0].size(); ++i) {
    EXPECT_EQ(meta["tableSchema"]["columns"][i]["name"], rows[0][i]);
    EXPECT_FALSE(meta["tableSchema"]["columns"][i]["unit"].get<std::string>().empty()) << rows[0][i];
  }
  EXPECT_EQ(meta["tableSchema"]["columns"][1]["unit"], "d");
  // Frames 0, step 1 and the final one, with every field the fake sends.
  const std::string cmd = std::string("/usr/bin/python3 ") + ANGIO_CHECK_VTK + " " + d.string() +
                          " --frames 3 --require-mesh-arrays displacement,J,phi,rho,fibril_direction,"
                          "active_stress_magnitude > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  // The plot script turns the run directory into a PNG.
  const std::string plot = std::string("/usr/bin/python3 ") + ANGIO_TOOLS_DIR + "/plot_run.py " + d.string() +
                           " -o " + (d / "run.png").string() + " > /dev/null";
  EXPECT_EQ(std::system(plot.c_str()), 0);
  EXPECT_GT(fs::file_size(d / "run.png"), 1000u);
  // The resolved config is a valid config: angio-run accepts it back.
  auto again = start({(d / "config.yaml").string(), "--dry-run"}, "dry");
  EXPECT_EQ(again->wait(20), 0) << again->output();
  expect_no_orphans(*run);
}

TEST_F(E2e, CheckpointsStoreEachServiceState) {
  auto run = start(fake_args("ckpt", "", {"run.checkpoint_interval=1"}), "ckpt");
  ASSERT_EQ(run->wait(60), 0) << run->output();
  for (int step : {1, 2}) {
    const fs::path dir = fs::path(run_dir("ckpt")) / "checkpoints" / ("step_000" + std::to_string(step));
    for (const char* service : {"growth", "mechanics"}) {
      EXPECT_EQ(slurp(dir / (std::string(service) + ".state")), "step " + std::to_string(step));
      EXPECT_EQ(slurp(dir / (std::string(service) + ".format")), "fake/1\n");
    }
  }
}

TEST_F(E2e, SameSeedGivesIdenticalTracePayloads) {
  auto a = start(fake_args("a"), "a");
  ASSERT_EQ(a->wait(60), 0) << a->output();
  auto b = start(fake_args("b"), "b");
  ASSERT_EQ(b->wait(60), 0) << b->output();
  const auto pa = angio::test::trace_payloads(run_dir("a") + "/trace.pb");
  const auto pb = angio::test::trace_payloads(run_dir("b") + "/trace.pb");
  // Init + step 0 + 2 steps + final apply + shutdown, both services, request and reply.
  EXPECT_GE(pa.size(), 2u * (1 + 1 + 2 + 1 + 1) + 2u * (1 + 1 + 2 + 1));
  EXPECT_EQ(pa, pb);
  auto c = start(fake_args("c", "", {"run.seed=8"}), "c");
  ASSERT_EQ(c->wait(60), 0) << c->output();
  EXPECT_NE(angio::test::trace_payloads(run_dir("c") + "/trace.pb"), pa);
}

TEST_F(E2e, EachKindOfConfigErrorExitsWithStatus2AndCreatesNothing) {
  const std::string path = dir_ + "/bad.yaml";
  struct Case {
    std::string text, expected;
    bool fake_mechanics;
  };
  const Case cases[] = {
      {"growth:\n  brnach_rate: 0.1\n", ":2:3: growth.brnach_rate: unknown key; allowed: ", true},
      {"run:\n  seed: lots\n", ":2:9: run.seed: must be a non-negative integer (got 'lots')", true},
      {"mechanics:\n  active_stress: {decay: -1}\n", ":2:26: mechanics.active_stress.decay: must be > 0 (got -1)", true},
      {"mechanics:\n  launch: {command: [/no/such/mechanics]}\n",
       ":2:21: mechanics.launch.command: executable '/no/such/mechanics' not found", false},
  };
  int index = 0;
  for (const auto& c : cases) {
    std::ofstream(path) << c.text;
    std::vector<std::string> args{path, "--set", "run.output_dir=" + run_dir("never"), "--set",
                                  "growth.launch.command=" + fake_command("growth")};
    if (c.fake_mechanics) {
      args.push_back("--set");
      args.push_back("mechanics.launch.command=" + fake_command("mechanics"));
    }
    auto run = start(args, "bad" + std::to_string(index++));
    EXPECT_EQ(run->wait(20), 2) << c.text;
    const std::string out = run->output();
    // Exactly the one problem, first on its line, then the closing note.
    EXPECT_EQ(out.rfind(path + c.expected, 0), 0u) << "expected " << path + c.expected << "\ngot: " << out;
    EXPECT_NE(out.find("\nangio-run: 1 problem in the configuration; nothing was started\n"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(run_dir("never")));
    EXPECT_FALSE(fs::exists(run_dir("never") + ".partial"));
  }
  auto override_error = start({small_config(), "--set", "growth.branch_rate=abc"}, "set");
  EXPECT_EQ(override_error->wait(20), 2);
  EXPECT_NE(override_error->output().find("--set:growth.branch_rate: must be a number (got 'abc')"), std::string::npos)
      << override_error->output();
}

TEST_F(E2e, MechanicsCrashIsNamedWithStepAndCause) {
  auto run = start(fake_args("crash", ", \"--crash-at-step\", \"2\""), "crash");
  EXPECT_EQ(run->wait(60), 3) << run->output();
  const std::string out = run->output();
  EXPECT_NE(out.find("angio-run: mechanics service (pid " + std::to_string(pid_of(*run, "mechanics")) +
                     ") killed by signal 6 (SIGABRT)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("during step 2 (mechanics_solve)"), std::string::npos) << out;
  const fs::path d = run_dir("crash");
  EXPECT_TRUE(fs::exists(d / "FAILED"));
  EXPECT_EQ(json::parse(slurp(d / "summary.json"))["status"], "failed");
  // The trace is readable to the failure: the step-2 request is its last record.
  bool complete = false;
  const auto payloads = angio::test::trace_payloads((d / "trace.pb").string(), &complete);
  EXPECT_TRUE(complete);
  EXPECT_GE(payloads.size(), 10u);
  EXPECT_EQ(read_csv(d / "stats.csv").size(), 3u);  // header, step 0, step 1
  expect_no_orphans(*run);
}

TEST_F(E2e, SigkilledMechanicsIsDetected) {
  auto run = start(fake_args("kill", ", \"--sleep\", \"0.4\""), "kill");
  ASSERT_TRUE(run->wait_for_event([](const json& e) { return step_event(e, 0); }, 30)) << run->output();
  const int pid = pid_of(*run, "mechanics");
  ASSERT_GT(pid, 0);
  const auto killed = std::chrono::steady_clock::now();
  ::kill(pid, SIGKILL);
  EXPECT_EQ(run->wait(30), 3) << run->output();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(took, 3.0 + 2.0);  // silence timeout of small.yaml + shutdown of the other service
  EXPECT_NE(run->output().find("mechanics service (pid " + std::to_string(pid) + ") killed by signal 9 (SIGKILL)"),
            std::string::npos)
      << run->output();
  bool complete = false;
  angio::test::trace_payloads(run_dir("kill") + "/trace.pb", &complete);
  EXPECT_TRUE(complete);
  expect_no_orphans(*run);
}

TEST_F(E2e, StoppedMechanicsIsAHangDetectedWithinTheSilenceTimeout) {
  auto run = start(fake_args("stop", ", \"--stop-at-step\", \"1\"", {"mechanics.launch.silence_timeout=1.0"}),
                   "stop");
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(run->wait(30), 3) << run->output();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_LT(took, 10.0);
  const std::string out = run->output();
  EXPECT_NE(out.find("mechanics service (pid " + std::to_string(pid_of(*run, "mechanics")) +
                     ") stopped answering: no message for 1."),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("during step 1 (mechanics_solve)"), std::string::npos) << out;
  expect_no_orphans(*run);
}

TEST_F(E2e, ALongSolveWithHeartbeatsIsNotAHang) {
  auto run = start(fake_args("slow", ", \"--sleep\", \"1.2\"",
                             {"mechanics.launch.silence_timeout=0.8", "mechanics.launch.heartbeat_interval=0.2"}),
                   "slow");
  EXPECT_EQ(run->wait(60), 0) << run->output();
}

TEST_F(E2e, AServiceThatDiesAtStartIsNamedWithItsLog) {
  auto a = fake_args("nostart");
  a.back() = "mechanics.launch.command=[\"" + std::string(ANGIO_FAKE_SERVICE) + "\", \"--role\", \"neither\"]";
  auto run = start(a, "nostart");
  EXPECT_EQ(run->wait(30), 3) << run->output();
  const std::string out = run->output();
  EXPECT_NE(out.find("mechanics service (pid " + std::to_string(pid_of(*run, "mechanics")) +
                     ") failed while starting: exited with status 2"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("fake_service: --role growth|mechanics is required"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(fs::path(run_dir("nostart")) / "FAILED"));
  expect_no_orphans(*run);
}

TEST_F(E2e, ServiceErrorIsReported) {
  auto run = start(fake_args("error", ", \"--error-at-step\", \"1\""), "error");
  EXPECT_EQ(run->wait(60), 3) << run->output();
  EXPECT_NE(run->output().find("reported an error during step 1 (mechanics_solve): fake failure at step 1"),
            std::string::npos)
      << run->output();
  expect_no_orphans(*run);
}

// Issue 14, finding 2: a well-formed reply with one wrong value (NaN, inf, J < 0, φ > 1, a
// "converged" solve left far above its tolerance) fails the run, naming the value; nothing of it
// reaches stats.csv, and the folder says FAILED.
TEST_F(E2e, AReplyWithAWrongValueFailsTheRunNamingTheValue) {
  struct Case {
    std::string role, spoil, expected;
  };
  const Case cases[] = {
      {"mechanics", "jacobian_nan", "kinematics.jacobian[1] is nan"},
      {"mechanics", "active_stress_nan", "active_stress_magnitude[0] is nan"},
      {"mechanics", "element_jacobian_negative", "element_jacobian[0] is -0.5 (an element with J <= 0 is inverted)"},
      {"mechanics", "displacement_inf", "kinematics.displacement[4] is inf"},
      {"mechanics", "residual_above_tolerance",
       "report says converged, but its last relative residual 0.9996 exceeds the residual_tolerance 1e-08"},
      {"growth", "phi_inf", "phi[0] is inf"},
      {"growth", "phi_above_one", "phi[0] is 1.5 (a volume fraction is in [0, 1])"},
      {"growth", "total_length_inf", "statistics.total_length is inf"},
  };
  for (const auto& c : cases) {
    const std::string flag = ", \"--spoil\", \"" + c.spoil + "\"";
    const bool growth = c.role == "growth";
    auto run = start(fake_args(c.spoil, growth ? "" : flag, {}, growth ? flag : ""), c.spoil);
    EXPECT_EQ(run->wait(60), 3) << run->output();
    const std::string expected =
        c.role + " service (pid " + std::to_string(pid_of(*run, c.role)) + ") sent an invalid reply at step 1: " + c.expected;
    EXPECT_NE(run->output().find(expected), std::string::npos) << expected << "\n" << run->output();
    const fs::path d = run_dir(c.spoil);
    EXPECT_NE(slurp(d / "FAILED").find(c.expected), std::string::npos) << c.spoil;
    const json summary = json::parse(slurp(d / "summary.json"));
    EXPECT_EQ(summary["status"], "failed");
    EXPECT_FALSE(summary["counts"]["total_length_um"].is_null()) << c.spoil;  // the last sound value
    const std::string stats = slurp(d / "stats.csv");
    EXPECT_EQ(stats.find("nan"), std::string::npos) << stats;
    EXPECT_EQ(stats.find("inf"), std::string::npos) << stats;
    expect_no_orphans(*run);
  }
}

// The signal takes effect at the end of the step under way, which gets a checkpoint: exit 75.
TEST_F(E2e, SigintAndSigtermStopBothServicesCleanly) {
  for (int sig : {SIGINT, SIGTERM}) {
    const std::string name = "int" + std::to_string(sig);
    auto run = start(fake_args(name, ", \"--sleep\", \"0.5\""), name);
    ASSERT_TRUE(run->wait_for_event([](const json& e) { return step_event(e, 0); }, 30)) << run->output();
    run->signal(sig);
    EXPECT_EQ(run->wait(30), 75) << run->output();
    const fs::path d = run_dir(name);
    EXPECT_TRUE(fs::exists(d / "INTERRUPTED"));
    const json summary = json::parse(slurp(d / "summary.json"));
    EXPECT_EQ(summary["status"], "interrupted");
    const std::string reason = summary["reason"].get<std::string>();
    EXPECT_EQ(reason.rfind("stopped by signal " + std::to_string(sig) + " after step ", 0), 0u) << reason;
    const int step = std::stoi(reason.substr(reason.find("after step ") + 11));
    const fs::path checkpoint = d / "checkpoints" / ("step_000" + std::to_string(step));
    EXPECT_EQ(slurp(checkpoint / "growth.state"), "step " + std::to_string(step));  // the fake's state
    EXPECT_NE(slurp(checkpoint / "checkpoint.json").find("\"signal\""), std::string::npos);
    expect_no_orphans(*run);
    bool complete = false;
    angio::test::trace_payloads((d / "trace.pb").string(), &complete);
    EXPECT_TRUE(complete);
  }
}

TEST_F(E2e, KillingAngioRunItselfLeavesNoOrphans) {
  // A killed angio-run cannot remove its private socket folder: keep it inside our temp dir.
  const char* old_tmpdir = std::getenv("TMPDIR");
  const std::string saved = old_tmpdir ? old_tmpdir : "";
  ::setenv("TMPDIR", dir_.c_str(), 1);
  auto run = start(fake_args("orphan", ", \"--sleep\", \"0.5\""), "orphan");
  if (old_tmpdir) ::setenv("TMPDIR", saved.c_str(), 1);
  else ::unsetenv("TMPDIR");
  ASSERT_TRUE(run->wait_for_event([](const json& e) { return step_event(e, 0); }, 30)) << run->output();
  const auto pids = service_pids(*run);
  ASSERT_EQ(pids.size(), 2u);
  run->signal(SIGKILL);
  run->wait(10);
  for (int pid : pids) EXPECT_TRUE(angio::test::wait_gone(pid, 3.0)) << pid;
  EXPECT_TRUE(fs::exists(run_dir("orphan") + ".partial"));  // what a killed run leaves
  // Its trace has no end record: it reads as cut off, never as complete (issue 14, finding 6).
  const auto trace = angio::protocol::read_trace(run_dir("orphan") + ".partial/trace.pb");
  EXPECT_FALSE(trace.complete);
  EXPECT_NE(trace.problem.find("no end record"), std::string::npos) << trace.problem;
}

// Issue 14, finding 3: an error after the run directory exists ends as a failed run with its
// real cause in the folder and exit 3, never exit 2 ("configuration error") with RUN.partial left.
TEST_F(E2e, ABadTmpdirIsAFailedRunWithItsCause) {
  const char* old_tmpdir = std::getenv("TMPDIR");
  const std::string saved = old_tmpdir ? old_tmpdir : "";
  ::setenv("TMPDIR", (dir_ + "/no/such/folder").c_str(), 1);
  auto run = start(fake_args("tmpdir"), "tmpdir");
  if (old_tmpdir) ::setenv("TMPDIR", saved.c_str(), 1);
  else ::unsetenv("TMPDIR");
  EXPECT_EQ(run->wait(30), 3) << run->output();
  const fs::path d = run_dir("tmpdir");
  EXPECT_FALSE(fs::exists(d.string() + ".partial"));
  EXPECT_NE(slurp(d / "FAILED").find("no folder for the service sockets: $TMPDIR"), std::string::npos)
      << run->output();
  EXPECT_EQ(json::parse(slurp(d / "summary.json"))["status"], "failed");
}

// A $TMPDIR too long for an ipc socket path (sun_path: 107 bytes; cluster job folders often are):
// the sockets go to /tmp, the run completes, and stderr says why and how to choose.
TEST_F(E2e, ATmpdirTooLongForIpcFallsBackToTmpAndSaysSo) {
  const std::string long_tmp = dir_ + "/" + std::string(120, 't');
  fs::create_directories(long_tmp);
  const char* old_tmpdir = std::getenv("TMPDIR");
  const std::string saved = old_tmpdir ? old_tmpdir : "";
  ::setenv("TMPDIR", long_tmp.c_str(), 1);
  auto run = start(fake_args("longtmp"), "longtmp");
  if (old_tmpdir) ::setenv("TMPDIR", saved.c_str(), 1);
  else ::unsetenv("TMPDIR");
  EXPECT_EQ(run->wait(30), 0) << run->output();
  EXPECT_NE(run->output().find("is too long for an ipc socket path"), std::string::npos) << run->output();
  EXPECT_EQ(json::parse(slurp(fs::path(run_dir("longtmp")) / "summary.json"))["status"], "completed");
}

// A trace write that fails mid-run (here: beyond a file size limit, EFBIG, as a full disk gives
// ENOSPC) is the orchestrator's failure with the system's reason: exit 3, FAILED names it.
TEST_F(E2e, ATraceThatCannotBeWrittenFailsTheRunWithTheRealCause) {
  // SIGXFSZ ignored, so that a write beyond the limit fails instead of killing the process.
  const std::vector<std::string> limited{"/bin/bash", "-c", "trap '' XFSZ; ulimit -f " +
                                         std::to_string(kTraceLimitKiB) + "; exec \"$@\"", "limited"};
  AngioRun run(fake_args("fsize", "", {"run.end_time=6"}), dir_ + "/fsize.stderr", limited);
  EXPECT_EQ(run.wait(60), 3) << run.output();
  const std::string out = run.output();
  const std::string cause = "/trace.pb: cannot append: File too large";
  EXPECT_NE(out.find("cannot record the trace during step "), std::string::npos) << out;
  EXPECT_NE(out.find(cause), std::string::npos) << out;
  const fs::path d = run_dir("fsize");
  ASSERT_TRUE(fs::exists(d / "FAILED")) << out;
  EXPECT_NE(slurp(d / "FAILED").find(cause), std::string::npos);
  EXPECT_EQ(json::parse(slurp(d / "summary.json"))["status"], "failed");
  EXPECT_GE(fs::file_size(d / "trace.pb"), 1024u * (kTraceLimitKiB - 8));  // it failed at the limit
  expect_no_orphans(run);
}

#if defined(ANGIO_GROWTH_EXE)
// The real growth service with the fake mechanics: a deterministic network, frames that parse.
TEST_F(E2e, RealGrowthWithFakeMechanicsIsDeterministic) {
  auto args = [&](const std::string& name) {
    return std::vector<std::string>{small_config(), "--progress", "json", "--set", "run.output_dir=" + run_dir(name),
                                    "--set", "growth.launch.command=[\"" + std::string(ANGIO_GROWTH_EXE) + "\"]",
                                    "--set", "mechanics.launch.command=" + fake_command("mechanics")};
  };
  auto a = start(args("growth_a"), "growth_a");
  ASSERT_EQ(a->wait(60), 0) << a->output();
  auto b = start(args("growth_b"), "growth_b");
  ASSERT_EQ(b->wait(60), 0) << b->output();
  EXPECT_EQ(angio::test::trace_payloads(run_dir("growth_a") + "/trace.pb"),
            angio::test::trace_payloads(run_dir("growth_b") + "/trace.pb"));
  const std::string cmd = std::string("/usr/bin/python3 ") + ANGIO_CHECK_VTK + " " + run_dir("growth_a") +
                          " --frames 3 --require-mesh-arrays displacement,J,phi,rho > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  const json s = json::parse(slurp(fs::path(run_dir("growth_a")) / "summary.json"));
  EXPECT_EQ(s["counts"]["fragments"], 20);  // small.yaml's fragment_count reached the service
  expect_no_orphans(*a);
}
#endif

#if defined(ANGIO_GROWTH_EXE) && defined(ANGIO_MECHANICS_EXE)
// The real services, spawned from next to angio-run (the default launch).
TEST_F(E2e, RealServicesRunTheSmallConfig) {
  auto a = start({small_config(), "--progress", "json", "--set", "run.output_dir=" + run_dir("real_a")}, "real_a");
  ASSERT_EQ(a->wait(110), 0) << a->output();
  const fs::path d = run_dir("real_a");
  const std::string cmd = std::string("/usr/bin/python3 ") + ANGIO_CHECK_VTK + " " + d.string() +
                          " --frames 3 --require-mesh-arrays displacement,J,phi,rho > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  const json s = json::parse(slurp(d / "summary.json"));
  EXPECT_EQ(s["status"], "completed");
  auto b = start({small_config(), "--quiet", "--set", "run.output_dir=" + run_dir("real_b")}, "real_b");
  ASSERT_EQ(b->wait(110), 0) << b->output();
  EXPECT_EQ(angio::test::trace_payloads((d / "trace.pb").string()),
            angio::test::trace_payloads(run_dir("real_b") + "/trace.pb"));
  expect_no_orphans(*a);
}

TEST_F(E2e, RealMechanicsSigkillAndSigstopAreDetected) {
  for (int sig : {SIGKILL, SIGSTOP}) {
    const std::string name = sig == SIGKILL ? "real_kill" : "real_stop";
    // Many short steps, so that the run is surely still going when the signal arrives.
    auto run = start({small_config(), "--progress", "json", "--set", "run.output_dir=" + run_dir(name), "--set",
                      "run.time_steps=fixed", "--set", "run.dt=0.01", "--set", "run.end_time=6", "--set",
                      "mechanics.launch.silence_timeout=2.0", "--set",
                      // 0.01 d steps are too short for the physical scheme's loaded solves on
                      // this mesh (docs/mechanics.md, "Viscoelastic time schemes"); this test is
                      // about signals, so it keeps the published scheme's fixed Δt.
                      "mechanics.viscoelastic.time_scheme=published"},
                     name);
    ASSERT_TRUE(run->wait_for_event([](const json& e) { return step_event(e, 2); }, 60)) << run->output();
    const int pid = pid_of(*run, "mechanics");
    ASSERT_GT(pid, 0);
    ::kill(pid, sig);
    EXPECT_EQ(run->wait(30), 3) << run->output();
    EXPECT_NE(run->output().find("mechanics service (pid " + std::to_string(pid) + ") " +
                                 (sig == SIGKILL ? "killed by signal 9" : "stopped answering")),
              std::string::npos)
        << run->output();
    bool complete = false;
    angio::test::trace_payloads(run_dir(name) + "/trace.pb", &complete);
    EXPECT_TRUE(complete);
    expect_no_orphans(*run);
  }
}
#endif

}  // namespace
