#pragma once
// One supervised child process (a spawned service).
//
// spawn() forks and execs `argv` in a process group of its own (so a Ctrl-C at the terminal
// reaches only angio-run, which then stops the services in order), with stdout and stderr
// appended to `log_path`, and PR_SET_PDEATHSIG = SIGKILL so the child dies with angio-run even
// if angio-run itself is SIGKILLed: no orphan survives. An exec failure is reported by spawn()
// itself (std::runtime_error naming the program and errno), not as a mysterious early exit.
//
// poll() is cheap (waitpid WNOHANG) and is what the ServiceClient wait hook calls every ~50 ms.
// terminate() sends SIGTERM (plus SIGCONT, so a stopped child can act on it), waits `grace`
// seconds, then SIGKILLs the whole group and reaps. The destructor terminates a live child.
#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace angio::orchestrator {

struct ExitStatus {
  bool signaled = false;
  int code = 0;  // exit status, or the signal number when signaled
  std::string describe() const;  // "exited with status 1", "killed by signal 9 (SIGKILL)"
};

class ChildProcess {
 public:
  // default_env: NAME=value entries the child gets where this process's environment has no NAME
  // (the user's setting wins).
  ChildProcess(std::vector<std::string> argv, const std::string& log_path,
               const std::vector<std::string>& default_env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  const std::vector<std::string>& argv() const { return argv_; }
  const std::string& log_path() const { return log_path_; }

  // The exit status once the child has ended (reaped on the first call that sees it).
  std::optional<ExitStatus> poll();
  bool running() { return !poll().has_value(); }
  // Waits up to `seconds` for the child to exit by itself.
  std::optional<ExitStatus> wait_for(double seconds);
  // Stops the child (see above) and returns how it ended.
  ExitStatus terminate(double grace_seconds = 2.0);
  // Sends a signal to the child's process group (tests, and forwarding).
  void signal(int sig) const;

  // The last `max_lines` lines of the log (for failure messages).
  std::string log_tail(std::size_t max_lines = 5) const;

 private:
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
};

}  // namespace angio::orchestrator
