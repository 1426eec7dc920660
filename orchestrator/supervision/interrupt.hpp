#pragma once
// SIGINT/SIGTERM handling for angio-run. A signal handler can only set a flag; the session polls
// it (between requests and from the ServiceClient wait hook every ~50 ms) and then stops both
// services in order. The flag is the one process-wide state a signal handler forces on us.

namespace angio::orchestrator {

void install_interrupt_handlers();  // SIGINT and SIGTERM set the flag; a second one is fatal
bool interrupt_requested();
int interrupt_signal();             // which signal, 0 if none
void reset_interrupt();             // for tests

}  // namespace angio::orchestrator
