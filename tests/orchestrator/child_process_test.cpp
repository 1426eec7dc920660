// Supervision of one child: exit codes, signals, SIGTERM-ignoring and stopped children, exec
// failures, log capture, and the death signal that prevents orphans.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "e2e_support.hpp"
#include "orchestrator/supervision/child_process.hpp"

namespace fs = std::filesystem;
using namespace angio::orchestrator;

namespace {

std::string log_file(const char* name) {
  return (fs::temp_directory_path() / (std::string("angio-child-") + name + "-" +
                                       std::to_string(::getpid()) + ".log"))
      .string();
}

using angio::test::process_gone;

TEST(ChildProcess, ReportsExitStatusAndCapturesOutput) {
  const auto log = log_file("exit");
  fs::remove(log);
  ChildProcess child({"/bin/sh", "-c", "echo to-stdout; echo to-stderr >&2; exit 3"}, log);
  auto status = child.wait_for(10);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->signaled);
  EXPECT_EQ(status->code, 3);
  EXPECT_EQ(status->describe(), "exited with status 3");
  EXPECT_EQ(child.log_tail(5), "to-stdout\nto-stderr");
  fs::remove(log);
}

// A default reaches the child only where this process's environment does not set the name; the
// rest of the environment passes unchanged.
TEST(ChildProcess, DefaultEnvironmentFillsOnlyWhatThisProcessLeavesUnset) {
  const auto log = log_file("env");
  fs::remove(log);
  ::setenv("ANGIO_TEST_SET", "mine", 1);
  ::unsetenv("ANGIO_TEST_UNSET");
  ChildProcess child({"/bin/sh", "-c", "echo \"$ANGIO_TEST_SET $ANGIO_TEST_UNSET ${HOME:+home}\""}, log,
                     {"ANGIO_TEST_SET=default", "ANGIO_TEST_UNSET=filled"});
  auto status = child.wait_for(10);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->code, 0);
  EXPECT_EQ(child.log_tail(1), std::string("mine filled") + (std::getenv("HOME") ? " home" : ""));
  ::unsetenv("ANGIO_TEST_SET");
  fs::remove(log);
}

TEST(ChildProcess, ReportsDeathBySignal) {
  const auto log = log_file("signal");
  ChildProcess child({"/bin/sleep", "30"}, log);
  EXPECT_TRUE(child.running());
  child.signal(SIGKILL);
  auto status = child.wait_for(10);
  ASSERT_TRUE(status);
  EXPECT_TRUE(status->signaled);
  EXPECT_EQ(status->describe(), "killed by signal 9 (SIGKILL)");
  fs::remove(log);
}

TEST(ChildProcess, TerminateEscalatesToSigkillForAChildThatIgnoresSigterm) {
  const auto log = log_file("ignore");
  ChildProcess child({"/bin/sh", "-c", "trap '' TERM; echo ready; while :; do sleep 0.05; done"}, log);
  // Wait until the trap is installed, or SIGTERM would kill it before it could ignore it.
  for (int i = 0; i < 200 && child.log_tail(1) != "ready"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const auto start = std::chrono::steady_clock::now();
  const ExitStatus s = child.terminate(0.3);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(s.signaled);
  EXPECT_EQ(s.code, SIGKILL);
  EXPECT_GE(took, 0.3);
  EXPECT_FALSE(child.running());
  fs::remove(log);
}

TEST(ChildProcess, TerminateStopsAStoppedChild) {
  const auto log = log_file("stopped");
  ChildProcess child({"/bin/sleep", "30"}, log);
  child.signal(SIGSTOP);
  const ExitStatus s = child.terminate(2.0);
  EXPECT_TRUE(s.signaled);
  EXPECT_EQ(s.code, SIGTERM);  // SIGCONT let it act on SIGTERM; no need for SIGKILL
  fs::remove(log);
}

TEST(ChildProcess, ExecFailureIsReportedBySpawn) {
  const auto log = log_file("exec");
  try {
    ChildProcess child({"/nonexistent/program"}, log);
    FAIL() << "spawn succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot execute /nonexistent/program"), std::string::npos);
  }
  fs::remove(log);
}

TEST(ChildProcess, RunsInItsOwnProcessGroup) {
  const auto log = log_file("group");
  ChildProcess child({"/bin/sleep", "30"}, log);
  EXPECT_EQ(::getpgid(child.pid()), child.pid());
  EXPECT_NE(::getpgid(child.pid()), ::getpgrp());
  child.terminate(1.0);
  fs::remove(log);
}

// An intermediate process spawns a grandchild and is then SIGKILLed: the grandchild must die too
// (PR_SET_PDEATHSIG), which is what keeps services from outliving a killed angio-run.
TEST(ChildProcess, ChildDiesWithItsParent) {
  const auto log = log_file("orphan");
  const auto pid_file = log + ".pid";
  fs::remove(pid_file);
  const pid_t middle = ::fork();
  ASSERT_GE(middle, 0);
  if (middle == 0) {
    try {
      ChildProcess grandchild({"/bin/sleep", "30"}, log);
      std::ofstream(pid_file) << grandchild.pid() << "\n";
      ::pause();
    } catch (...) {
    }
    ::_exit(1);
  }
  pid_t grandchild = 0;
  for (int i = 0; i < 500 && grandchild == 0; ++i) {
    std::ifstream in(pid_file);
    if (!(in >> grandchild)) grandchild = 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(grandchild, 0);
  EXPECT_FALSE(process_gone(grandchild));
  ::kill(middle, SIGKILL);
  ::waitpid(middle, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 300 && !gone; ++i) {
    gone = process_gone(grandchild);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone) << "grandchild " << grandchild << " outlived its parent";
  fs::remove(pid_file);
  fs::remove(log);
}

}  // namespace
