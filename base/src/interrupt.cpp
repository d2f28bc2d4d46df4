#include "icv/base/interrupt.hpp"

#include <csignal>

namespace icv {

namespace {

std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void on_stop_signal(int) { g_stop_requested.store(true); }

}  // namespace

std::atomic<bool>& stop_requested() { return g_stop_requested; }

void install_stop_handler(std::initializer_list<int> signals) {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // a second signal has its default effect: it ends the process
  for (const int signal : signals) sigaction(signal, &action, nullptr);
}

}  // namespace icv
