#include "dymslam/pipeline/run_control.h"

#include <csignal>
#include <cstring>

namespace dymslam {
namespace {

// Only lock-free atomics may be touched from a signal handler.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_count{0};  // stop signals received
static_assert(std::atomic<bool>::is_always_lock_free, "stop flag must be lock-free");
static_assert(std::atomic<int>::is_always_lock_free, "signal number must be lock-free");

extern "C" void onStopSignal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_release);
  if (g_count.fetch_add(1, std::memory_order_relaxed) + 1 >= 3) {
    // the third: the default action (sigaction and raise are async-signal-safe)
    struct sigaction dfl;
    std::memset(&dfl, 0, sizeof(dfl));
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, nullptr);
    raise(sig);
  }
}

}  // namespace

void installStopSignalHandlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  // (not SA_RESETHAND: a second signal must not kill the saving; the handler counts)
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stopRequested() { return g_stop.load(std::memory_order_acquire); }
void requestStop() { g_stop.store(true, std::memory_order_release); }
void clearStopRequest() {
  g_signal.store(0, std::memory_order_relaxed);
  g_count.store(0, std::memory_order_relaxed);
  g_stop.store(false, std::memory_order_release);
}
int stopSignal() { return g_signal.load(std::memory_order_relaxed); }

}  // namespace dymslam
