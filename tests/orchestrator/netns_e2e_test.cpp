// Remote services: both services run in one network namespace ("the service host"), angio-run in
// another ("the orchestrator host"), joined only by a veth pair with the private test addresses
// 10.231.0.1/30 (orchestrator) and 10.231.0.2/30 (services), made here and removed after. The
// services also get a private, empty /tmp (a mount namespace), so a run that passes cannot rely
// on a shared filesystem: the run directory lives in the orchestrator's /tmp, the services only see
// their endpoints. Skipped, with the reason, where namespaces cannot be created.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "e2e_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int sh(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class NetnsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces (ip netns add)";
    if (sh("command -v ip") != 0) GTEST_SKIP() << "the ip tool (iproute2) is not installed";
#ifdef ANGIO_GROWTH_EXE
    // The services get an empty private /tmp: a build under /tmp would vanish from their view.
    if (std::string(ANGIO_GROWTH_EXE).rfind("/tmp/", 0) == 0)
      GTEST_SKIP() << "the build is under /tmp, which the services' private /tmp hides";
#endif
    const std::string id = std::to_string(::getpid() % 100000);
    svc_ = "angio-svc-" + id;
    orch_ = "angio-orch-" + id;
    veth_svc_ = "avs" + id;
    veth_orch_ = "avo" + id;
    if (sh("ip netns add " + svc_) != 0) GTEST_SKIP() << "cannot create a network namespace: `ip netns add` failed here";
    created_ = true;
    if (sh("ip netns add " + orch_) != 0 ||
        sh("ip link add " + veth_orch_ + " type veth peer name " + veth_svc_) != 0 ||
        sh("ip link set " + veth_svc_ + " netns " + svc_) != 0 ||
        sh("ip link set " + veth_orch_ + " netns " + orch_) != 0 ||
        sh("ip -n " + svc_ + " addr add 10.231.0.2/30 dev " + veth_svc_) != 0 ||
        sh("ip -n " + orch_ + " addr add 10.231.0.1/30 dev " + veth_orch_) != 0 ||
        sh("ip -n " + svc_ + " link set " + veth_svc_ + " up") != 0 ||
        sh("ip -n " + orch_ + " link set " + veth_orch_ + " up") != 0 ||
        sh("ip -n " + svc_ + " link set lo up") != 0 || sh("ip -n " + orch_ + " link set lo up") != 0)
      GTEST_SKIP() << "cannot wire a veth pair between two network namespaces here";
    dir_ = angio::test::make_temp_dir("angio-netns");
  }
  void TearDown() override {
    services_.clear();  // terminates any service still running
    if (created_) {
      sh("ip netns del " + svc_);
      sh("ip netns del " + orch_);  // deleting the namespaces removes the veth pair too
    }
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }

  // A service in the service namespace, in a private mount namespace with an empty /tmp.
  angio::orchestrator::ChildProcess& start_service(const std::vector<std::string>& program,
                                                   const std::string& endpoint, const std::string& name) {
    std::string command = "mount -t tmpfs tmpfs /tmp && cd /tmp && exec";
    for (const auto& p : program) command += " '" + p + "'";
    command += " --bind " + endpoint + " --allow-remote";
    services_.push_back(std::make_unique<angio::orchestrator::ChildProcess>(
        std::vector<std::string>{"/usr/sbin/ip", "netns", "exec", svc_, "/usr/bin/unshare", "--mount",
                                 "--propagation", "private", "/bin/sh", "-c", command},
        dir_ + "/" + name + ".log"));
    return *services_.back();
  }

  std::string svc_, orch_, veth_svc_, veth_orch_, dir_;
  bool created_ = false;
  std::vector<std::unique_ptr<angio::orchestrator::ChildProcess>> services_;
};

TEST_F(NetnsTest, OrchestratorDrivesServicesOnAnotherHost) {
  // The real services where this build has them, the fake one otherwise.
#if defined(ANGIO_GROWTH_EXE)
  const std::vector<std::string> growth{ANGIO_GROWTH_EXE};
#else
  const std::vector<std::string> growth{ANGIO_FAKE_SERVICE, "--role", "growth"};
#endif
#if defined(ANGIO_MECHANICS_EXE)
  const std::vector<std::string> mechanics{ANGIO_MECHANICS_EXE};
#else
  const std::vector<std::string> mechanics{ANGIO_FAKE_SERVICE, "--role", "mechanics"};
#endif
  // Bound on all interfaces of the service namespace, as a user would on a remote host.
  auto& g = start_service(growth, "tcp://0.0.0.0:5601", "growth");
  auto& m = start_service(mechanics, "tcp://0.0.0.0:5602", "mechanics");
  const std::string run_dir = dir_ + "/run";
  angio::test::AngioRun run(
      {std::string(ANGIO_CONFIG_DIR) + "/small.yaml", "--progress", "json", "--set",
       "run.output_dir=" + run_dir, "--set", "growth.launch.endpoint=tcp://10.231.0.2:5601", "--set",
       "mechanics.launch.endpoint=tcp://10.231.0.2:5602", "--set", "growth.launch.silence_timeout=20", "--set",
       "mechanics.launch.silence_timeout=20"},
      dir_ + "/angio-run.log", {"/usr/sbin/ip", "netns", "exec", orch_});
  ASSERT_EQ(run.wait(110), 0) << run.output() << "\ngrowth log:\n" << g.log_tail(20) << "\nmechanics log:\n"
                              << m.log_tail(20);
  std::ifstream in(run_dir + "/summary.json");
  const json summary = json::parse(in);
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["services"]["growth"]["endpoint"], "tcp://10.231.0.2:5601");
  EXPECT_EQ(summary["services"]["mechanics"]["endpoint"], "tcp://10.231.0.2:5602");
  // Shutdown crossed the link too: both remote services end by themselves, cleanly.
  for (auto* service : {&g, &m}) {
    auto status = service->wait_for(10);
    ASSERT_TRUE(status) << service->argv().back();
    EXPECT_EQ(status->describe(), "exited with status 0") << service->log_tail(10);
  }
  // Nothing reached the services' filesystem view: their /tmp was private and empty.
  EXPECT_TRUE(fs::exists(run_dir + "/trace.pb"));
}

}  // namespace
