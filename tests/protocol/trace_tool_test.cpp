// angio-trace on synthetic traces: recorded through a real client/service pair, then
// summarised, shown, rendered as JSON, compared and replayed.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "orchestrator/trace_tool/replay.hpp"
#include "orchestrator/trace_tool/trace_inspect.hpp"
#include "test_service.hpp"

using namespace angio;
using namespace angio::protocol;
using angio::protocol::testing::EchoService;

namespace {

struct CommandResult {
  int status;
  std::string out;
};

CommandResult run(const std::string& args) {
  const std::string cmd = std::string(ANGIO_TRACE_EXE) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe.get())) out.append(buf.data(), n);
  const int status = pclose(pipe.release());
  return {WEXITSTATUS(status), out};
}

std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("angio-tt-" + name + "-" + std::to_string(::getpid()) + ".pb")).string();
}

// Records a three-step exchange with the echo service into `path`.
void record(const std::string& path, const std::string& endpoint, double phi_scale = 1.0) {
  v1::TraceHeader h;
  h.set_protocol_version(kProtocolVersion);
  h.set_run_id("run-tt");
  h.set_seed(9);
  h.set_config_yaml("seed: 9\n");
  TraceWriter writer(path, h);
  zmq::context_t ctx;
  ServiceClient client(ctx, {endpoint, "mechanics", 5, 60, {}}, "run-tt");
  client.set_observer([&](const WireEvent& w) {
    writer.write(w.channel, w.direction, *w.envelope, w.wire_bytes, w.sent_unix, w.received_unix);
  });
  v1::Envelope init;
  init.mutable_init()->set_seed(9);
  client.call(init, 0, 0);
  for (std::uint32_t s = 1; s <= 3; ++s) {
    v1::Envelope solve;
    for (int i = 0; i < 20; ++i) solve.mutable_mechanics_solve()->add_phi(phi_scale * 0.01 * i * s);
    client.call(solve, s, 0);
  }
  writer.finish("recorded");
}

}  // namespace

TEST(AngioTrace, JsonParsesAndSummaryCounts) {
  EchoService service;
  const auto path = temp("a");
  record(path, service.endpoint());
  const CommandResult j = run("json " + path);
  ASSERT_EQ(j.status, 0) << j.out;
  const auto doc = nlohmann::json::parse(j.out);  // throws, failing the test, if not JSON
  EXPECT_EQ(doc["header"]["seed"], "9");  // uint64 is a string in proto JSON
  ASSERT_EQ(doc["records"].size(), 8u);
  EXPECT_EQ(doc["records"][2]["kind"], "mechanics_solve");
  EXPECT_EQ(doc["records"][2]["envelope"]["mechanics_solve"]["phi"].size(), 20u);
  EXPECT_TRUE(doc["complete"].get<bool>());

  const CommandResult s = run("summary " + path);
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_NE(s.out.find("records: 8 (complete)"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("mechanics/mechanics_solve"), std::string::npos) << s.out;

  const CommandResult sh = run("show " + path + " --step 2 --kind mechanics_solve --max-values 3");
  ASSERT_EQ(sh.status, 0) << sh.out;
  EXPECT_NE(sh.out.find("step: 2"), std::string::npos) << sh.out;
  EXPECT_NE(sh.out.find("phi: 0.04"), std::string::npos) << sh.out;
  EXPECT_EQ(run("show " + path + " --step 7").status, 1);
  std::filesystem::remove(path);
}

TEST(AngioTrace, CutOffTraceIsStillSummarised) {
  EchoService service;
  const auto path = temp("cut");
  record(path, service.endpoint());
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);  // inside the end record
  const CommandResult s = run("summary " + path);
  EXPECT_EQ(s.status, 4) << s.out;  // printed, but not a success
  EXPECT_NE(s.out.find("INCOMPLETE"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("read 8 whole records"), std::string::npos) << s.out;
  const CommandResult j = run("json " + path + " --no-bulk");
  EXPECT_EQ(j.status, 4) << j.out;
  const std::string body = j.out.substr(j.out.find('{'));  // after the stderr warning line
  const auto doc = nlohmann::json::parse(body);
  EXPECT_FALSE(doc["complete"].get<bool>());
  EXPECT_EQ(doc["records"].size(), 8u);
  std::filesystem::remove(path);
}

TEST(AngioTrace, DiffFindsTheFirstDifferenceBeyondTolerance) {
  EchoService service;
  const auto a = temp("da"), b = temp("db"), c = temp("dc");
  record(a, service.endpoint());
  record(b, service.endpoint());
  record(c, service.endpoint(), 1.0 + 1e-9);
  EXPECT_EQ(run("diff " + a + " " + b).out.substr(0, 18), "identical payloads");
  const CommandResult d = run("diff " + a + " " + c);
  EXPECT_EQ(d.status, 1) << d.out;
  EXPECT_NE(d.out.find("mechanics_solve.phi"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("step 1"), std::string::npos) << d.out;
  const CommandResult t = run("diff " + a + " " + c + " --rtol 1e-8");
  EXPECT_EQ(t.status, 0) << t.out;
  EXPECT_NE(t.out.find("within tolerance"), std::string::npos) << t.out;
  for (const auto& p : {a, b, c}) std::filesystem::remove(p);
}

TEST(AngioTrace, ReplayAgainstTheSameServiceHasZeroDifference) {
  EchoService recorder;
  const auto path = temp("rp");
  record(path, recorder.endpoint());
  EchoService fresh;
  const CommandResult r = run("replay " + path + " --endpoint " + fresh.endpoint());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("replayed 4 requests"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("replay matches"), std::string::npos) << r.out;
  std::filesystem::remove(path);
}

// Issue 14, finding 6: angio-trace's exit codes are its own (no CLI11 105/106), a damaged trace is
// reported with its byte offset and exit 4, and replay tells "differs" (1) from "the service did
// not answer" (3).
TEST(AngioTrace, ExitCodesTellUsageDamageAndAnUnreachableServiceApart) {
  EXPECT_EQ(run("summary /no/such/trace.pb").status, 2);
  EXPECT_EQ(run("summary").status, 2);
  EXPECT_EQ(run("frobnicate x").status, 2);
  EXPECT_EQ(run("--help").status, 0);

  EchoService service;
  const auto path = temp("dmg");
  record(path, service.endpoint());
  const Trace whole = read_trace(path);
  ASSERT_TRUE(whole.complete) << whole.problem;
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const std::streamoff at = std::streamoff(whole.record_ends[3]) + 12;  // inside record 5
    f.seekg(at);
    char c = 0;
    f.get(c);
    f.seekp(at);
    f.put(char(c ^ 0x04));
  }
  const std::string where = "record 5 at byte " + std::to_string(whole.record_ends[3]) + " is damaged";
  for (const char* command : {"summary ", "json --no-bulk ", "show --max-values 1 "}) {
    const CommandResult r = run(command + path);
    EXPECT_EQ(r.status, 4) << command << r.out;
    EXPECT_NE(r.out.find(where), std::string::npos) << command << r.out;
  }
  const CommandResult d = run("diff " + path + " " + path);
  EXPECT_EQ(d.status, 4) << d.out;

  const std::string nobody = "ipc://" + temp("nobody") + ".sock";
  const CommandResult r = run("replay " + temp("rp-unreachable-src") + " --endpoint " + nobody);
  EXPECT_EQ(r.status, 2) << r.out;  // no such trace
  const auto good = temp("rp-good");
  record(good, service.endpoint());
  const CommandResult u = run("replay " + good + " --endpoint " + nobody + " --silence-timeout 0.5");
  EXPECT_EQ(u.status, 3) << u.out;
  EXPECT_NE(u.out.find("FAILED: request 1 (init, step 0)"), std::string::npos) << u.out;
  for (const auto& p : {path, good}) std::filesystem::remove(p);
}

// replay --set: a dotted path into the config by reflection, whole values only.
TEST(ReplaySettings, PathsValuesAndRefusals) {
  angiocosim::v1::MechanicsConfig c;
  angio::trace_tool::set_config_field(c, "fibres.quadrature_points=80");
  angio::trace_tool::set_config_field(c, "solver.residual_tolerance=1e-10");
  angio::trace_tool::set_config_field(c, "backend=small_strain");
  angio::trace_tool::set_config_field(c, "backend_properties.threads=1");
  angio::trace_tool::set_config_field(c, "backend_properties.threads=2");  // replaced, not added twice
  EXPECT_EQ(c.fibres().quadrature_points(), 80u);
  EXPECT_EQ(c.solver().residual_tolerance(), 1e-10);
  EXPECT_EQ(c.backend(), "small_strain");
  ASSERT_EQ(c.backend_properties_size(), 1);
  EXPECT_EQ(c.backend_properties(0).value(), "2");
  auto refusal = [&](const std::string& s) {
    try {
      angio::trace_tool::set_config_field(c, s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("fibres.points=80").find("FibreDistribution has no field 'points'"), std::string::npos);
  EXPECT_NE(refusal("solver.residual_tolerance=1e-8x").find("'1e-8x' is not a double"), std::string::npos);
  EXPECT_NE(refusal("fibres.quadrature_points=-1").find("'-1' is not a uint32"), std::string::npos);
  EXPECT_NE(refusal("fibres=3").find("cannot be set"), std::string::npos);
  EXPECT_NE(refusal("backend.x=1").find("'backend' is no section"), std::string::npos);
  EXPECT_NE(refusal("fibres.quadrature_points").find("expected path=value"), std::string::npos);
}
