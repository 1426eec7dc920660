// `angio-trace replay` of a recorded real run against fresh services: the same backend must give
// zero difference on every field, on both channels (issue 5, "replaceable mechanics").
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "e2e_support.hpp"

namespace fs = std::filesystem;

#if defined(ANGIO_GROWTH_EXE) && defined(ANGIO_MECHANICS_EXE)
namespace {

struct Output {
  int status;
  std::string text;
};

Output run_command(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((cmd + " 2>&1").c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe.get())) out.append(buf.data(), n);
  return {WEXITSTATUS(pclose(pipe.release())), out};
}

// Replays `channel` of the trace against a fresh `exe` on a private ipc endpoint.
Output replay(const std::string& trace, const std::string& channel, const std::string& exe, const std::string& dir) {
  const std::string endpoint = "ipc://" + dir + "/" + channel + "-replay.sock";
  angio::orchestrator::ChildProcess service({exe, "--bind", endpoint}, dir + "/" + channel + "-replay.log");
  return run_command(std::string(ANGIO_TRACE_EXE) + " replay " + trace + " --channel " + channel + " --endpoint " +
                     endpoint + " --silence-timeout 20");
}

}  // namespace

// The slim trace keeps each GrowthStep's kinematics as a reference to the previous step's
// mechanics replies (one of them, or with two solves per step their fold): the growth replay
// rebuilds them from the trace, so it too matches with zero difference.
TEST(ReplayE2e, RecordedRealRunReplaysWithZeroDifference) {
  const std::string dir = angio::test::make_temp_dir("angio-replay");
  for (const std::string solves : {"1", "2"}) {
    const std::string run = dir + "/run" + solves;
    const Output r = run_command(std::string(ANGIO_RUN_EXE) + " " + ANGIO_CONFIG_DIR +
                                 "/small.yaml --quiet --set coupling.solves_per_step=" + solves + " --set run.output_dir=" + run);
    ASSERT_EQ(r.status, 0) << r.text;
    const Output json = run_command(std::string(ANGIO_TRACE_EXE) + " json " + run + "/trace.pb");
    EXPECT_TRUE(json.text.find("kinematicsReference") != std::string::npos ||
                json.text.find("kinematics_reference") != std::string::npos)
        << "the slim trace keeps the growth requests' kinematics by reference";
    for (const auto& [channel, exe] : {std::pair<std::string, std::string>{"mechanics", ANGIO_MECHANICS_EXE},
                                       {"growth", ANGIO_GROWTH_EXE}}) {
      const Output o = replay(run + "/trace.pb", channel, exe, dir);
      EXPECT_EQ(o.status, 0) << solves << " solves per step, " << channel << ": " << o.text;
      EXPECT_NE(o.text.find("replay matches (atol 0, rtol 0)"), std::string::npos) << o.text;
      EXPECT_EQ(o.text.find("FAILED"), std::string::npos) << o.text;
    }
  }
  fs::remove_all(dir);
}

// replay --set changes the Init's settings (the same loads under another setting: its error, path
// by path), --record writes the live replies as a trace, --json prints the comparison: replayed
// again under the same setting against that recording, the difference is zero.
TEST(ReplayE2e, AnotherSettingReplayedAgainstItsOwnRecordingIsExact) {
  const std::string dir = angio::test::make_temp_dir("angio-replay-set");
  const std::string run = dir + "/run";
  ASSERT_EQ(run_command(std::string(ANGIO_RUN_EXE) + " " + ANGIO_CONFIG_DIR + "/small.yaml --quiet --set run.output_dir=" + run).status, 0);
  auto replay_with = [&](const std::string& trace, const std::string& extra) {
    const std::string endpoint = "ipc://" + dir + "/m.sock";
    angio::orchestrator::ChildProcess service({ANGIO_MECHANICS_EXE, "--bind", endpoint}, dir + "/m.log");
    return run_command(std::string(ANGIO_TRACE_EXE) + " replay " + trace + " --endpoint " + endpoint +
                       " --silence-timeout 20 --json " + extra);
  };
  const Output coarse = replay_with(run + "/trace.pb", "--set fibres.quadrature_points=80 --record " + dir + "/coarse.pb");
  EXPECT_EQ(coarse.status, 1) << coarse.text;  // another fibre rule: other displacements
  const auto field = coarse.text.find("\"mechanics_reply.kinematics.displacement\"");
  ASSERT_NE(field, std::string::npos) << coarse.text;
  EXPECT_NE(coarse.text.find("\"compute_seconds\":"), std::string::npos) << coarse.text;
  const Output again = replay_with(dir + "/coarse.pb", "--set fibres.quadrature_points=80");
  EXPECT_EQ(again.status, 0) << again.text;  // within atol 0, rtol 0: every value equal
  const Output bad = replay_with(run + "/trace.pb", "--set fibres.points=80");
  EXPECT_EQ(bad.status, 2) << bad.text;
  EXPECT_NE(bad.text.find("FibreDistribution has no field 'points'"), std::string::npos) << bad.text;
  fs::remove_all(dir);
}

namespace {
std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file of run/frames (and the two .pvd) against its rebuilt twin, byte for byte.
void expect_same_frames(const std::string& run, const std::string& rebuilt) {
  std::size_t compared = 0;
  for (const auto& entry : fs::directory_iterator(run + "/frames")) {
    const fs::path twin = fs::path(rebuilt) / "frames" / entry.path().filename();
    ASSERT_TRUE(fs::exists(twin)) << twin;
    EXPECT_TRUE(file_bytes(entry.path()) == file_bytes(twin)) << entry.path() << " differs from its rebuilt twin";
    ++compared;
  }
  EXPECT_GE(compared, 4u);
  for (const char* pvd : {"mesh.pvd", "vessels.pvd"})
    EXPECT_TRUE(file_bytes(run + "/" + pvd) == file_bytes(rebuilt + "/" + pvd)) << pvd;
}
}  // namespace

// A slim trace (the default) keeps each frame's network as a reference to its .vtp: the frames
// rebuilt from the trace and those files equal the written ones, as do the frames rebuilt from a
// full trace alone; a frame file that no longer holds the recorded network is refused.
TEST(ReplayE2e, FramesRebuiltFromSlimAndFullTracesEqualTheWrittenOnes) {
  const std::string dir = angio::test::make_temp_dir("angio-frames");
  std::map<std::string, std::uintmax_t> trace_size;
  for (const std::string mode : {"slim", "full"}) {
    const std::string run = dir + "/" + mode;
    const Output r = run_command(std::string(ANGIO_RUN_EXE) + " " + ANGIO_CONFIG_DIR +
                                 "/small.yaml --quiet --set run.trace=" + mode + " --set run.output_dir=" + run);
    ASSERT_EQ(r.status, 0) << r.text;
    trace_size[mode] = fs::file_size(run + "/trace.pb");
    // A full trace stands alone: no run directory given.
    const std::string run_dir = mode == "full" ? " --run-dir " + dir + "/nowhere" : "";
    const Output f = run_command(std::string(ANGIO_TRACE_EXE) + " frames " + run + "/trace.pb --out " + run +
                                 "-rebuilt" + run_dir);
    ASSERT_EQ(f.status, 0) << f.text;
    expect_same_frames(run, run + "-rebuilt");
  }
  EXPECT_LT(trace_size["slim"], trace_size["full"]);
  // Both runs wrote the same frames (the trace mode changes the trace only).
  expect_same_frames(dir + "/slim", dir + "/full");

  // One character of a referenced frame's compressed points changed: the rebuild names the file
  // (the block fails zlib's check, or decodes to a network that fails the trace's digest).
  const fs::path frame = dir + "/slim/frames/vessels_0001.vtp";
  std::string text = file_bytes(frame);
  const auto at = text.find("Name=\"Points\"");
  ASSERT_NE(at, std::string::npos);
  const auto data = text.find("</DataArray>", at) - 20;  // inside the compressed blocks
  text[data] = text[data] == 'A' ? 'B' : 'A';
  std::ofstream(frame, std::ios::binary) << text;
  const Output bad = run_command(std::string(ANGIO_TRACE_EXE) + " frames " + dir + "/slim/trace.pb --out " + dir +
                                 "/bad");
  EXPECT_EQ(bad.status, 2) << bad.text;
  EXPECT_NE(bad.text.find("vessels_0001.vtp"), std::string::npos) << bad.text;
  EXPECT_TRUE(bad.text.find("its network differs") != std::string::npos ||
              bad.text.find("does not decompress") != std::string::npos) << bad.text;
  fs::remove_all(dir);
}

// stats.csv without its timing columns (from growth_compute_s on): what the model computed.
std::string model_columns(const std::string& path) {
  std::istringstream in(file_bytes(path));
  std::string line, out;
  while (std::getline(in, line)) {
    std::size_t at = 0;
    for (int field = 0; field < 13 && at != std::string::npos; ++field) at = line.find(',', at + 1);
    out += line.substr(0, at) + "\n";
  }
  EXPECT_NE(out.find("newton_iterations\n"), std::string::npos) << "stats.csv columns moved: " << out.substr(0, 200);
  return out;
}

// run.trace: off writes no trace.pb and changes nothing else: the same stats, summary figures
// and frames as the slim run of the same config, and the run is "completed".
TEST(ReplayE2e, TraceOffWritesNoTraceAndTheSameRun) {
  const std::string dir = angio::test::make_temp_dir("angio-trace-off");
  for (const std::string mode : {"slim", "off"}) {
    const Output r = run_command(std::string(ANGIO_RUN_EXE) + " " + ANGIO_CONFIG_DIR + "/small.yaml --quiet --set run.trace=" +
                                 mode + " --set run.output_dir=" + dir + "/" + mode);
    ASSERT_EQ(r.status, 0) << r.text;
  }
  EXPECT_TRUE(fs::exists(dir + "/slim/trace.pb"));
  EXPECT_FALSE(fs::exists(dir + "/off/trace.pb"));
  EXPECT_EQ(model_columns(dir + "/off/stats.csv"), model_columns(dir + "/slim/stats.csv"));
  expect_same_frames(dir + "/slim", dir + "/off");
  const std::string summary = file_bytes(dir + "/off/summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  fs::remove_all(dir);
}

#else
TEST(ReplayE2e, RecordedRealRunReplaysWithZeroDifference) { GTEST_SKIP() << "the real services are not built"; }
#endif
