// Ctrl-C for long runs: the first SIGINT (or SIGTERM, which mpirun passes Ctrl-C on as and service
// managers send) sets a flag that the run polls at its next safe point, so it can stop and write
// what it has; the handler then resets itself, so a second signal ends the process at once.
#pragma once

#include <atomic>
#include <initializer_list>

namespace icv {

// The flag set by the handlers of install_stop_handler (false until a signal arrives).
std::atomic<bool>& stop_requested();

// Installs the handler for each of `signals` (SIGINT, SIGTERM). Safe to call more than once.
void install_stop_handler(std::initializer_list<int> signals);

}  // namespace icv
