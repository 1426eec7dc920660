#include "orchestrator/supervision/interrupt.hpp"

#include <signal.h>
#include <unistd.h>

#include <csignal>

namespace angio::orchestrator {
namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_deferred = 0;

extern "C" void on_interrupt(int sig) {
  if (g_signal != 0) {
    // A second Ctrl-C: the user wants out now. The children die with us (PR_SET_PDEATHSIG).
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  g_signal = sig;
  if (g_deferred) {
    static const char note[] =
        "angio-run: stopping after the current step, with a checkpoint (signal again to stop at once)\n";
    ssize_t ignored = ::write(STDERR_FILENO, note, sizeof note - 1);  // async-signal-safe
    (void)ignored;
  }
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: let blocking waits return early
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool interrupt_requested() { return g_signal != 0; }
bool interrupt_due() { return g_signal != 0 && !g_deferred; }
int interrupt_signal() { return g_signal; }
void reset_interrupt() { g_signal = 0; }

InterruptsDeferred::InterruptsDeferred() { g_deferred = 1; }
InterruptsDeferred::~InterruptsDeferred() { g_deferred = 0; }

}  // namespace angio::orchestrator
