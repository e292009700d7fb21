#include "dymslam/pipeline/run_control.h"

#include <csignal>
#include <cstring>

namespace dymslam {
namespace {

// Only lock-free atomics may be touched from a signal handler.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free, "stop flag must be lock-free");
static_assert(std::atomic<int>::is_always_lock_free, "signal number must be lock-free");

extern "C" void onStopSignal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_release);
}

}  // namespace

void installStopSignalHandlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: the second signal gets the default action (terminate).
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stopRequested() { return g_stop.load(std::memory_order_acquire); }
void requestStop() { g_stop.store(true, std::memory_order_release); }
void clearStopRequest() {
  g_signal.store(0, std::memory_order_relaxed);
  g_stop.store(false, std::memory_order_release);
}
int stopSignal() { return g_signal.load(std::memory_order_relaxed); }

}  // namespace dymslam
