// Run control: stop flags and Ctrl-C handling.
//
//   installStopSignalHandlers();          // once, in main()
//   while (... && !stopRequested()) feed(frame);   // the source loop
//
// * installStopSignalHandlers(): SIGINT/SIGTERM set a process-wide atomic flag
//   (the handler does nothing else, so it is async-signal-safe). A second signal
//   does not kill the run while it saves what it computed (the reports would be
//   lost); a third gets the default action and kills a run that does not end.
// * stopRequested() / requestStop() / clearStopRequest(): that global flag
//   (requestStop() lets code other than a signal trigger the same path;
//   clearStopRequest() is for tests). stopSignal() is the signal that set it (0
//   if none or set by requestStop()).
// * StopToken: a cheap, copyable handle on a shared flag for one pipeline run
//   (copies share the flag). Pipeline modules poll it between items and set it
//   when their processor fails, so one failure stops every module. A token made
//   with StopToken::followingSignals() also reports the global flag.
#pragma once

#include <atomic>
#include <memory>

namespace dymslam {

void installStopSignalHandlers();
bool stopRequested();
void requestStop();
void clearStopRequest();
int stopSignal();

class StopToken {
 public:
  StopToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  // A token that is also "stopped" while the global (signal) flag is set.
  static StopToken followingSignals() {
    StopToken t;
    t.follow_signals_ = true;
    return t;
  }

  void requestStop() const { flag_->store(true, std::memory_order_release); }
  bool stopRequested() const {
    return flag_->load(std::memory_order_acquire) || (follow_signals_ && dymslam::stopRequested());
  }
  // True if this handle and `other` share a flag.
  bool sameFlag(const StopToken& other) const { return flag_ == other.flag_; }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
  bool follow_signals_ = false;
};

}  // namespace dymslam
