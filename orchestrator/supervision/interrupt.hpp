#pragma once
// SIGINT/SIGTERM handling for angio-run. A signal handler can only set a flag; the session polls
// it (between requests and from the ServiceClient wait hook every ~50 ms) and then stops both
// services in order. The flag is the one process-wide state a signal handler forces on us.
//
// While the coupling runs, the session defers the stop to the end of the step under way
// (InterruptsDeferred): then both services' states belong to that step, so it can be
// checkpointed and resumed. A second signal is fatal at once, deferred or not.

namespace angio::orchestrator {

void install_interrupt_handlers();  // SIGINT and SIGTERM set the flag; a second one is fatal
bool interrupt_requested();         // a signal came (deferred or not)
bool interrupt_due();               // a signal came and is not deferred: stop waiting now
int interrupt_signal();             // which signal, 0 if none
void reset_interrupt();             // for tests

// For its lifetime a signal does not make interrupt_due(); the holder checks
// interrupt_requested() at its own safe points.
class InterruptsDeferred {
 public:
  InterruptsDeferred();
  ~InterruptsDeferred();
  InterruptsDeferred(const InterruptsDeferred&) = delete;
  InterruptsDeferred& operator=(const InterruptsDeferred&) = delete;
};

}  // namespace angio::orchestrator
