#include "dymslam/pipeline/pipeline_module.h"

#include <exception>
#include <sstream>
#include <system_error>

#include "dymslam/core/logging.h"

namespace dymslam {
namespace {

bool isFinal(ModuleState s) {
  return s == ModuleState::kFinished || s == ModuleState::kStopped || s == ModuleState::kFailed;
}

}  // namespace

const char* toString(ModuleState state) {
  switch (state) {
    case ModuleState::kIdle: return "idle";
    case ModuleState::kRunning: return "running";
    case ModuleState::kFinished: return "finished";
    case ModuleState::kStopped: return "stopped";
    case ModuleState::kFailed: return "failed";
  }
  return "?";
}

ModuleBase::ModuleBase(std::string name, Profiler* profiler)
    : name_(std::move(name)), profiler_(profiler) {}

ModuleBase::~ModuleBase() {
  // Derived classes call shutdown() in their destructors; this is a last guard
  // so that a std::thread is never destroyed while joinable.
  if (thread_.joinable()) {
    stop_wanted_.store(true, std::memory_order_release);
    thread_.join();
  }
}

bool ModuleBase::ended() const { return isFinal(state()); }

Status ModuleBase::status() const {
  std::lock_guard<std::mutex> lock(status_mutex_);
  return status_;
}

bool ModuleBase::stopWanted() const {
  return stop_wanted_.load(std::memory_order_acquire) || token_.stopRequested();
}

Status ModuleBase::start() {
  if (state() != ModuleState::kIdle || thread_.joinable())
    return Error{"pipeline module '" + name_ + "' cannot start: it is " + toString(state())};
  Status wiring = checkWiring();
  if (!wiring.ok()) return wiring;
  state_.store(ModuleState::kRunning, std::memory_order_release);
  try {
    thread_ = std::thread(&ModuleBase::threadMain, this);
  } catch (const std::system_error& e) {
    fail(std::string("cannot start thread: ") + e.what());
    return status();
  }
  return Status::Ok();
}

void ModuleBase::join() {
  if (thread_.joinable()) thread_.join();
}

void ModuleBase::stop() {
  stop_wanted_.store(true, std::memory_order_release);
  // Closing both sides wakes the thread wherever it waits (pop or push).
  closeInput();
  closeOutputs();
  join();
  if (!ended()) end(ModuleState::kStopped, "stop()");
}

void ModuleBase::shutdown() { stop(); }

void ModuleBase::threadMain() {
  for (;;) {
    if (stopWanted()) {
      end(ModuleState::kStopped, "stop requested");
      return;
    }
    if (guardedStep(true) == SpinResult::kFinished) return;
  }
}

SpinResult ModuleBase::spinOnce() {
  if (ended()) return SpinResult::kFinished;
  if (thread_.joinable()) {
    LOG_ERROR << "pipeline module '" << name_ << "': spinOnce() called while it runs in its own thread";
    return SpinResult::kIdle;
  }
  if (stopWanted()) return end(ModuleState::kStopped, "stop requested");
  if (state() == ModuleState::kIdle) {
    Status wiring = checkWiring();
    if (!wiring.ok()) {
      fail(wiring.message());
      return SpinResult::kFinished;
    }
    state_.store(ModuleState::kRunning, std::memory_order_release);
  }
  return guardedStep(false);
}

SpinResult ModuleBase::guardedStep(bool blocking) {
  try {
    return step(blocking);
  } catch (const std::exception& e) {
    fail(e.what());
  } catch (...) {
    fail("unknown exception");
  }
  return SpinResult::kFinished;
}

SpinResult ModuleBase::end(ModuleState s, const std::string& why) {
  closeOutputs();  // end of stream downstream
  closeInput();    // an upstream producer blocked on us sees push() == false
  if (s == ModuleState::kFinished && stop_wanted_.load(std::memory_order_acquire)) s = ModuleState::kStopped;
  ModuleState cur = state();
  while (!isFinal(cur) && !state_.compare_exchange_weak(cur, s, std::memory_order_acq_rel)) {
  }
  LOG_DEBUG << "pipeline module '" << name_ << "' " << toString(state()) << " (" << why << ") after "
            << processedCount() << " items";
  return SpinResult::kFinished;
}

void ModuleBase::fail(const std::string& what) {
  std::string message = "pipeline module '" + name_ + "' failed: " + what;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    status_ = Error{message};
  }
  LOG_ERROR << message;
  token_.requestStop();  // every module sharing the token stops
  ModuleState cur = state();
  while (!isFinal(cur) &&
         !state_.compare_exchange_weak(cur, ModuleState::kFailed, std::memory_order_acq_rel)) {
  }
  closeOutputs();
  closeInput();
}

Status startAll(const ModuleList& modules) {
  for (std::size_t i = 0; i < modules.size(); ++i) {
    Status st = modules[i]->start();
    if (!st.ok()) {
      stopAll(ModuleList(modules.begin(), modules.begin() + static_cast<std::ptrdiff_t>(i)));
      return st;
    }
  }
  return Status::Ok();
}

Status joinAll(const ModuleList& modules) {
  for (ModuleBase* m : modules) m->join();
  return firstFailure(modules);
}

void stopAll(const ModuleList& modules) {
  for (ModuleBase* m : modules) m->stop();
}

Status firstFailure(const ModuleList& modules) {
  for (const ModuleBase* m : modules) {
    Status st = m->status();
    if (!st.ok()) return st;
  }
  return Status::Ok();
}

bool spinUntilIdle(const ModuleList& modules) {
  bool any = false;
  for (;;) {
    bool round = false;
    for (ModuleBase* m : modules)
      if (m->spinOnce() == SpinResult::kProcessed) round = true;
    if (!round) return any;
    any = true;
  }
}

Status runSequential(const ModuleList& modules) {
  for (;;) {
    bool progress = false;
    bool all_ended = true;
    for (ModuleBase* m : modules) {
      const bool was_ended = m->ended();
      const SpinResult r = m->spinOnce();
      if (r == SpinResult::kProcessed || m->ended() != was_ended) progress = true;
      if (!m->ended()) all_ended = false;
    }
    Status failure = firstFailure(modules);
    if (!failure.ok()) {
      stopAll(modules);
      return failure;
    }
    if (all_ended) return Status::Ok();
    if (!progress) {
      std::ostringstream msg;
      msg << "sequential pipeline stalled: no module can make progress (";
      const char* sep = "";
      for (const ModuleBase* m : modules) {
        if (m->ended()) continue;
        msg << sep << m->name();
        sep = ", ";
      }
      msg << " wait on input that never comes or on a full queue; is an input queue left open?)";
      stopAll(modules);
      return Error{msg.str()};
    }
  }
}

}  // namespace dymslam
