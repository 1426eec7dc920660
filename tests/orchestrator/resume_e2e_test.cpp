// angio-run --resume end to end with the real services on configs/small.yaml cut into 8 steps:
// a run killed (SIGKILL of angio-run or of a service) or stopped (SIGTERM) at a step chosen from
// a seed, then resumed, must
// leave the folder an uninterrupted run of the same config leaves: the same trace payloads record
// for record (the part before the checkpoint is the interrupted run's own, the rest the resumed
// one's), the same stats.csv apart from its timing columns, byte-identical frames and series.
//
// The step is drawn from ANGIO_RESUME_SEED (default below) and printed; rerun a failure with
//   ANGIO_RESUME_SEED=<seed> build/bin/orchestrator_e2e_tests --gtest_filter='Resume*'
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "e2e_support.hpp"
#include "protocol/trace.hpp"

#if defined(ANGIO_GROWTH_EXE) && defined(ANGIO_MECHANICS_EXE)

namespace fs = std::filesystem;
using angio::test::AngioRun;
using nlohmann::json;

namespace {

constexpr std::uint32_t kSteps = 8;  // end_time 1 day in fixed steps of 0.125 d

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::uint64_t seed() {
  const char* given = std::getenv("ANGIO_RESUME_SEED");
  return given ? std::strtoull(given, nullptr, 10) : 20261216;
}

// The step after whose report angio-run is stopped: 1 .. N-1, so that a checkpoint exists and
// steps are left to run.
std::uint32_t stop_step(std::uint64_t seed, int variant) {
  std::mt19937_64 rng(seed + variant);
  return std::uniform_int_distribution<std::uint32_t>(1, kSteps - 1)(rng);
}

// stats.csv without its five timing columns (the last ones).
std::vector<std::string> stats_without_timing(const fs::path& p) {
  std::vector<std::string> rows;
  std::istringstream lines(slurp(p));
  std::string line;
  while (std::getline(lines, line)) {
    std::string::size_type cut = line.size();
    for (int i = 0; i < 5; ++i) cut = line.rfind(',', cut - 1);
    rows.push_back(line.substr(0, cut));
  }
  return rows;
}

// Every file under frames/ and the two series, by name.
std::map<std::string, std::string> frame_files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "frames")) files[e.path().filename().string()] = slurp(e.path());
  for (const char* series : {"mesh.pvd", "vessels.pvd"}) files[series] = slurp(dir / series);
  return files;
}

// The summary without what depends on the clock or the machine.
json summary_without_timing(const fs::path& dir) {
  json s = json::parse(slurp(dir / "summary.json"));
  s.erase("wall_time_s");
  s.erase("finished_utc");  // when, not what
  s.erase("services");  // endpoints live in a per-run socket folder
  return s;
}

std::vector<std::string> checkpoint_folders(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir / "checkpoints")) return names;
  for (const auto& e : fs::directory_iterator(dir / "checkpoints")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// checkpoint.json with trace_bytes counted from the end of the trace's header.
json checkpoint_record(const std::string& run, const std::string& name) {
  json record = json::parse(slurp(fs::path(run) / "checkpoints" / name / "checkpoint.json"));
  const auto header_end = angio::protocol::read_trace(run + "/trace.pb").header_end;
  record["trace_bytes"] = record["trace_bytes"].get<std::uint64_t>() - header_end;
  return record;
}

class Resume : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = angio::test::make_temp_dir("angio-resume"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
    else std::cerr << "kept " << dir_ << " for inspection\n";
  }
  std::string run_dir(const std::string& name) const { return dir_ + "/" + name; }

  std::vector<std::string> args(const std::string& name, std::uint32_t checkpoint_interval) const {
    return {std::string(ANGIO_CONFIG_DIR) + "/small.yaml", "--progress", "json",
            "--set", "run.output_dir=" + run_dir(name),
            "--set", "run.time_steps=fixed", "--set", "run.dt=0.125",
            "--set", "run.checkpoint_interval=" + std::to_string(checkpoint_interval)};
  }
  std::unique_ptr<AngioRun> start(const std::vector<std::string>& a, const std::string& log) const {
    return std::make_unique<AngioRun>(a, dir_ + "/" + log + ".stderr");
  }
  int run(const std::vector<std::string>& a, const std::string& log, std::string* output = nullptr) const {
    auto r = start(a, log);
    const int code = r->wait(120);
    if (output) *output = r->output();
    return code;
  }
  // Starts the run and sends `sig` once it has reported step `step`; returns its exit status.
  int stop_at(const std::string& name, std::uint32_t interval, std::uint32_t step, int sig) const {
    auto r = start(args(name, interval), name);
    const auto reported = r->wait_for_event(
        [&](const json& e) { return e.value("event", "") == "step" && e.value("step", -1) >= int(step); }, 60);
    EXPECT_TRUE(reported) << r->output();
    r->signal(sig);
    return r->wait(60);
  }
  int resume(const std::string& dir, std::string* output = nullptr) const {
    return run({"--resume", dir, "--progress", "json"}, fs::path(dir).filename().string() + ".resume", output);
  }

  // The resumed folder against the uninterrupted one.
  void expect_same_run(const std::string& resumed, const std::string& reference) const {
    bool complete = false;
    const auto a = angio::test::trace_payloads(resumed + "/trace.pb", &complete);
    EXPECT_TRUE(complete);
    const auto b = angio::test::trace_payloads(reference + "/trace.pb");
    ASSERT_EQ(a.size(), b.size()) << "records in the resumed and the uninterrupted trace";
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "trace record " << i + 1 << " differs";
    EXPECT_EQ(stats_without_timing(fs::path(resumed) / "stats.csv"),
              stats_without_timing(fs::path(reference) / "stats.csv"));
    EXPECT_EQ(frame_files(resumed), frame_files(reference));
    EXPECT_EQ(summary_without_timing(resumed), summary_without_timing(reference));
    EXPECT_EQ(checkpoint_folders(resumed), checkpoint_folders(reference));
    for (const auto& name : checkpoint_folders(reference)) {
      for (const char* file : {"growth.state", "growth.format", "mechanics.state", "mechanics.format"})
        EXPECT_EQ(slurp(fs::path(resumed) / "checkpoints" / name / file),
                  slurp(fs::path(reference) / "checkpoints" / name / file))
            << name << "/" << file;
      // The same cut, counted from the first record (the headers name different folders).
      EXPECT_EQ(checkpoint_record(resumed, name), checkpoint_record(reference, name)) << name;
    }
    EXPECT_TRUE(fs::exists(fs::path(resumed) / "resumes" / "resume_1.pb"));  // it was resumed
    EXPECT_FALSE(fs::exists(resumed + ".partial"));
  }

  std::string dir_;
};

TEST_F(Resume, KilledRunResumedEqualsTheUninterruptedRun) {
  const std::uint32_t step = stop_step(seed(), 0);
  std::cout << "[ resume ] SIGKILL after step " << step << ", of the mechanics service after step "
            << 1 + (step - 1) % (kSteps / 2) << " (ANGIO_RESUME_SEED=" << seed() << ")\n";
  ASSERT_EQ(run(args("reference", 1), "reference"), 0);
  EXPECT_EQ(stop_at("killed", 1, step, SIGKILL), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(run_dir("killed") + ".partial"));
  std::string out;
  ASSERT_EQ(resume(run_dir("killed") + ".partial", &out), 0) << out;
  expect_same_run(run_dir("killed"), run_dir("reference"));
  // Resuming it again does nothing.
  EXPECT_EQ(resume(run_dir("killed"), &out), 0);
  EXPECT_NE(out.find("already complete"), std::string::npos) << out;

  // The mechanics service killed instead: a failed run (exit 3), resumed the same way. It is
  // killed in the first half of the run, so that the remaining steps outlast the kill (after
  // step 7 of 8 the run used to finish first).
  const std::uint32_t service_step = 1 + (step - 1) % (kSteps / 2);  // as printed above
  auto r = start(args("service_killed", 1), "service_killed");
  const auto reported = r->wait_for_event(
      [&](const json& e) { return e.value("event", "") == "step" && e.value("step", -1) >= int(service_step); }, 60);
  ASSERT_TRUE(reported) << r->output();
  int mechanics = -1;
  for (const auto& e : r->events())
    if (e.value("event", "") == "started" && e.value("service", "") == "mechanics") mechanics = e["pid"].get<int>();
  ASSERT_GT(mechanics, 0);
  ::kill(mechanics, SIGKILL);
  const int status = r->wait(60);
  if (status == 0) GTEST_SKIP() << "the run completed before the kill reached the service";
  EXPECT_EQ(status, 3) << r->output();
  EXPECT_TRUE(fs::exists(fs::path(run_dir("service_killed")) / "FAILED"));
  ASSERT_EQ(resume(run_dir("service_killed"), &out), 0) << out;
  expect_same_run(run_dir("service_killed"), run_dir("reference"));
}

TEST_F(Resume, SigtermWritesACheckpointAndTheResumedRunEqualsTheUninterruptedRun) {
  const std::uint32_t step = stop_step(seed(), 1);
  std::cout << "[ resume ] SIGTERM after step " << step << " (ANGIO_RESUME_SEED=" << seed() << ")\n";
  ASSERT_EQ(run(args("reference", 0), "reference"), 0);
  EXPECT_EQ(stop_at("stopped", 0, step, SIGTERM), 75);
  const fs::path stopped = run_dir("stopped");
  ASSERT_TRUE(fs::exists(stopped / "INTERRUPTED"));
  const json summary = json::parse(slurp(stopped / "summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_NE(summary["reason"].get<std::string>().find("resume with: angio-run --resume"), std::string::npos);
  const auto folders = checkpoint_folders(stopped);
  ASSERT_EQ(folders.size(), 1u);  // interval 0: only the one the signal asked for
  const json record = json::parse(slurp(stopped / "checkpoints" / folders[0] / "checkpoint.json"));
  EXPECT_EQ(record["taken"], "signal");
  EXPECT_GE(record["step"].get<std::uint32_t>(), step);
  std::string out;
  ASSERT_EQ(resume(stopped.string(), &out), 0) << out;
  expect_same_run(stopped.string(), run_dir("reference"));  // the signal checkpoint is gone too
}

TEST_F(Resume, RefusesAChangedConfigAnotherBuildAndCorruptCheckpoints) {
  ASSERT_EQ(stop_at("run", 2, 3, SIGTERM), 75);
  const fs::path dir = run_dir("run");
  std::string out;

  // config.yaml edited after the start.
  const std::string config = slurp(dir / "config.yaml");
  std::string edited = config;
  const auto seed_at = edited.find("seed: 7");
  ASSERT_NE(seed_at, std::string::npos) << config;
  edited.replace(seed_at, 7, "seed: 8");
  std::ofstream(dir / "config.yaml") << edited;
  EXPECT_EQ(resume(dir.string(), &out), 2);
  EXPECT_NE(out.find("was changed after the run started"), std::string::npos) << out;
  std::ofstream(dir / "config.yaml") << config;

  // Another build: the trace header names the build that wrote the run.
  const std::string trace_bytes = slurp(dir / "trace.pb");
  {
    auto trace = angio::protocol::read_trace((dir / "trace.pb").string());
    trace.header.set_build_id("0.0.0+other-Release");
    angio::protocol::TraceWriter writer((dir / "trace.pb").string(), trace.header);
    for (const auto& r : trace.records) writer.write(r);
  }
  EXPECT_EQ(resume(dir.string(), &out), 5);
  EXPECT_NE(out.find("written by build 0.0.0+other-Release"), std::string::npos) << out;
  std::ofstream(dir / "trace.pb", std::ios::binary) << trace_bytes;

  // Every checkpoint corrupt: one byte of each growth state flipped.
  for (const auto& name : checkpoint_folders(dir)) {
    const fs::path state = dir / "checkpoints" / name / "growth.state";
    std::string bytes = slurp(state);
    bytes[bytes.size() / 2] ^= 0x01;
    std::ofstream(state, std::ios::binary) << bytes;
  }
  EXPECT_EQ(resume(dir.string(), &out), 4);
  EXPECT_NE(out.find("no valid checkpoint"), std::string::npos) << out;
  EXPECT_NE(out.find("checksum mismatch"), std::string::npos) << out;
  // Nothing was changed by the refusals: still the interrupted run.
  EXPECT_TRUE(fs::exists(dir / "INTERRUPTED"));
  EXPECT_EQ(slurp(dir / "trace.pb"), trace_bytes);
}

}  // namespace

#endif
