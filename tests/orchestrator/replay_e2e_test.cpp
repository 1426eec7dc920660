// `angio-trace replay` of a recorded real run against fresh services: the same backend must give
// zero difference on every field, on both channels (issue 5, "replaceable mechanics").
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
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

TEST(ReplayE2e, RecordedRealRunReplaysWithZeroDifference) {
  const std::string dir = angio::test::make_temp_dir("angio-replay");
  const std::string run = dir + "/run";
  const Output r = run_command(std::string(ANGIO_RUN_EXE) + " " + ANGIO_CONFIG_DIR + "/small.yaml --quiet --set run.output_dir=" + run);
  ASSERT_EQ(r.status, 0) << r.text;
  for (const auto& [channel, exe] : {std::pair<std::string, std::string>{"mechanics", ANGIO_MECHANICS_EXE},
                                     {"growth", ANGIO_GROWTH_EXE}}) {
    const Output o = replay(run + "/trace.pb", channel, exe, dir);
    EXPECT_EQ(o.status, 0) << o.text;
    EXPECT_NE(o.text.find("replay matches (atol 0, rtol 0)"), std::string::npos) << o.text;
    EXPECT_EQ(o.text.find("FAILED"), std::string::npos) << o.text;
  }
  fs::remove_all(dir);
}
#else
TEST(ReplayE2e, RecordedRealRunReplaysWithZeroDifference) { GTEST_SKIP() << "the real services are not built"; }
#endif
