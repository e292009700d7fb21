// PipelineModule<In, Out>: one pipeline stage (Kimera-VIO style). It wraps a
// thread-free processor and moves data between SpscQueues.
//
//   auto frames = std::make_shared<SpscQueue<Frame>>(4);
//   auto tracked = std::make_shared<SpscQueue<Tracked>>(4);
//   PipelineModule<Frame, Tracked> tracking(
//       "tracking", [&](Frame&& f) { return tracker.process(std::move(f)); }, frames, &profiler);
//   tracking.addOutput(tracked);                        // fan-out: add several
//   seg.addOutput(feedback, [](const SegOut& s) { return std::optional<Labels>(s.labels); });
//   tracking.setStopToken(token);                        // one token for the whole run
//   startAll({&tracking, &seg});
//   for (auto& f : frames_to_feed) {                     // the source: the caller's thread
//     if (token.stopRequested() || !frames->push(std::move(f))) break;
//   }
//   frames->close();                                     // end of stream
//   Status st = joinAll({&tracking, &seg});              // first failure, if any
//
// Per input item the processor returns an output (pushed to every output edge,
// copied for all but the last one, so Out must be copyable when there are
// several edges: use shared_ptr for heavy data) or nullopt (nothing pushed).
// A converting edge maps Out to another queue's type (nullopt = skip); use it
// for the segmentation -> tracking label feedback. The upstream processor polls
// that queue with tryPop()/tryPopLatest() inside process(); make a feedback
// queue kKeepNewest so the cycle can never block.
//
// Threaded mode: start() runs a std::thread (never detached) that pops the
// input, processes and pushes until
//  * the input is closed and drained  -> state kFinished (outputs are closed,
//    so end of stream propagates downstream),
//  * every output edge is closed       -> kStopped (the input is closed too, so
//    upstream producers unblock and see push() == false),
//  * stop() or the StopToken          -> kStopped,
//  * the processor throws              -> kFailed: status() holds
//    "pipeline module '<name>' failed: <what()>", the StopToken is set, input
//    and outputs are closed. Never std::terminate.
// In every case the module closes its input and its outputs when it ends.
// join() waits for the end; stop() ends it now; the destructor calls stop().
//
// Sequential mode: spinOnce() does one step in the caller's thread and never
// blocks: an output that is full is kept and retried on the next call
// (kBlocked). runSequential() spins a set of modules in order until all are
// finished, for deterministic single-thread runs with the same modules.
//
// Lifecycle calls (start/join/stop/spinOnce/add*) come from one controlling
// thread; state(), status() and counters may be read from any thread.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "dymslam/core/profiler.h"
#include "dymslam/core/result.h"
#include "dymslam/pipeline/run_control.h"
#include "dymslam/pipeline/spsc_queue.h"

namespace dymslam {

enum class ModuleState { kIdle, kRunning, kFinished, kStopped, kFailed };
const char* toString(ModuleState state);

enum class SpinResult {
  kProcessed,  // consumed one input item
  kIdle,       // no input available yet
  kBlocked,    // an output is full; nothing new was consumed
  kFinished,   // the module has ended (see state()/status())
};

// The non-template part: lifecycle, thread, failure handling.
class ModuleBase {
 public:
  explicit ModuleBase(std::string name, Profiler* profiler = nullptr);
  virtual ~ModuleBase();
  ModuleBase(const ModuleBase&) = delete;
  ModuleBase& operator=(const ModuleBase&) = delete;

  const std::string& name() const { return name_; }
  // Shared abort flag for the run: polled between items, set on failure.
  // Set before start().
  void setStopToken(StopToken token) { token_ = std::move(token); }
  const StopToken& stopToken() const { return token_; }

  // Threaded mode.
  Status start();  // error if already started/finished or not wired
  void join();     // waits for the thread to end (no-op if none)
  void stop();     // ends the module now (closes its queues) and joins
  bool threaded() const { return thread_.joinable(); }

  // Sequential mode: one non-blocking step in the caller's thread.
  SpinResult spinOnce();

  ModuleState state() const { return state_.load(std::memory_order_acquire); }
  bool ended() const;
  Status status() const;
  std::size_t processedCount() const { return processed_.load(std::memory_order_relaxed); }

 protected:
  // One step. blocking=true (own thread): wait a slice for input, blocking
  // pushes. blocking=false: never waits. May throw (the processor's errors).
  virtual SpinResult step(bool blocking) = 0;
  virtual Status checkWiring() const = 0;
  virtual void closeInput() = 0;
  virtual void closeOutputs() = 0;

  // For derived steps.
  bool stopWanted() const;
  void countProcessed() { processed_.fetch_add(1, std::memory_order_relaxed); }
  Profiler* profiler() const { return profiler_; }
  // Ends the module in `state` (kFinished/kStopped); closes input and outputs.
  SpinResult end(ModuleState state, const std::string& why);
  // Derived destructors must call this first: stops the thread while the
  // derived members it uses are still alive.
  void shutdown();

 private:
  void threadMain();
  SpinResult guardedStep(bool blocking);
  void fail(const std::string& what);

  const std::string name_;
  Profiler* const profiler_;
  StopToken token_;
  std::thread thread_;
  std::atomic<ModuleState> state_{ModuleState::kIdle};
  std::atomic<bool> stop_wanted_{false};
  std::atomic<std::size_t> processed_{0};
  mutable std::mutex status_mutex_;
  Status status_;
};

template <class T>
struct NonDeduced {
  using type = T;
};

template <class In, class Out>
class PipelineModule : public ModuleBase {
 public:
  using InQueue = SpscQueue<In>;
  using Processor = std::function<std::optional<Out>(In&&)>;

  PipelineModule(std::string name, Processor processor, std::shared_ptr<InQueue> input,
                 Profiler* profiler = nullptr)
      : ModuleBase(std::move(name), profiler),
        processor_(std::move(processor)),
        input_(std::move(input)) {}
  ~PipelineModule() override { shutdown(); }

  // Fan-out edges; add before start()/the first spinOnce().
  void addOutput(std::shared_ptr<SpscQueue<Out>> queue) {
    edges_.push_back(std::make_unique<DirectEdge>(std::move(queue)));
    pending_.emplace_back();
  }
  // A converting edge: U is deduced from the queue alone, so a lambda works.
  template <class U>
  void addOutput(std::shared_ptr<SpscQueue<U>> queue,
                 typename NonDeduced<std::function<std::optional<U>(const Out&)>>::type convert) {
    edges_.push_back(std::make_unique<ConvertEdge<U>>(std::move(queue), std::move(convert)));
    pending_.emplace_back();
  }

  const std::shared_ptr<InQueue>& input() const { return input_; }
  std::size_t outputCount() const { return edges_.size(); }

 protected:
  enum class PushResult { kPushed, kFull, kClosed };
  struct Edge {
    virtual ~Edge() = default;
    virtual bool push(Out&& v) = 0;           // blocking; false = closed
    virtual PushResult tryPush(Out& v) = 0;   // moves from v only when pushed
    virtual void close() = 0;
    virtual bool closed() const = 0;
  };
  struct DirectEdge : Edge {
    explicit DirectEdge(std::shared_ptr<SpscQueue<Out>> q) : q(std::move(q)) {}
    bool push(Out&& v) override { return q->push(std::move(v)); }
    PushResult tryPush(Out& v) override {
      if (q->tryPush(std::move(v))) return PushResult::kPushed;
      return q->closed() ? PushResult::kClosed : PushResult::kFull;
    }
    void close() override { q->close(); }
    bool closed() const override { return q->closed(); }
    std::shared_ptr<SpscQueue<Out>> q;
  };
  template <class U>
  struct ConvertEdge : Edge {
    ConvertEdge(std::shared_ptr<SpscQueue<U>> q, std::function<std::optional<U>(const Out&)> f)
        : q(std::move(q)), convert(std::move(f)) {}
    bool push(Out&& v) override {
      std::optional<U> u = convert(v);
      return !u || q->push(std::move(*u));
    }
    PushResult tryPush(Out& v) override {
      if (q->closed()) return PushResult::kClosed;
      std::optional<U> u = convert(v);
      if (!u || q->tryPush(std::move(*u))) return PushResult::kPushed;
      return q->closed() ? PushResult::kClosed : PushResult::kFull;
    }
    void close() override { q->close(); }
    bool closed() const override { return q->closed(); }
    std::shared_ptr<SpscQueue<U>> q;
    std::function<std::optional<U>(const Out&)> convert;
  };

  Status checkWiring() const override {
    if (!input_) return Error{"pipeline module '" + name() + "' has no input queue"};
    if (!processor_) return Error{"pipeline module '" + name() + "' has no processor"};
    if constexpr (!std::is_copy_constructible_v<Out>) {
      if (edges_.size() > 1)
        return Error{"pipeline module '" + name() +
                     "': fan-out to several outputs needs a copyable output type"};
    }
    return Status::Ok();
  }
  void closeInput() override {
    if (input_) input_->close();
  }
  void closeOutputs() override {
    for (auto& e : edges_) e->close();
  }

  SpinResult step(bool blocking) override {
    if (!blocking && !flushPending()) return SpinResult::kBlocked;
    std::optional<In> item = blocking ? input_->popFor(SpscQueue<In>::kWakeSlice) : input_->tryPop();
    if (!item) {
      if (input_->finished()) return end(ModuleState::kFinished, "end of input");
      return SpinResult::kIdle;
    }
    std::optional<Out> out;
    {
      ScopedTimer timer(profiler(), name());
      out = processor_(std::move(*item));
    }
    countProcessed();
    if (out && !edges_.empty()) distribute(std::move(*out), blocking);
    if (!edges_.empty() && allOutputsClosed()) return end(ModuleState::kStopped, "all outputs closed");
    return SpinResult::kProcessed;
  }

 private:
  // Pushes one result to every open edge: copies for all but the last one.
  void distribute(Out&& out, bool blocking) {
    const std::size_t n = edges_.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (edges_[i]->closed()) continue;
      const bool last = (i + 1 == n);
      if constexpr (std::is_copy_constructible_v<Out>) {
        if (!last) {
          send(i, Out(out), blocking);
          continue;
        }
      }
      send(i, std::move(out), blocking);  // non-copyable Out: one edge only (checkWiring)
    }
    if (!blocking) flushPending();
  }
  void send(std::size_t i, Out&& v, bool blocking) {
    if (blocking) {
      edges_[i]->push(std::move(v));  // false = closed: noticed by allOutputsClosed()
    } else {
      pending_[i].emplace(std::move(v));
    }
  }
  // Sequential mode: retries held outputs; true when none is left.
  bool flushPending() {
    bool all = true;
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      if (!pending_[i]) continue;
      if (edges_[i]->tryPush(*pending_[i]) == PushResult::kFull) {
        all = false;
      } else {
        pending_[i].reset();
      }
    }
    return all;
  }
  bool allOutputsClosed() const {
    for (const auto& e : edges_)
      if (!e->closed()) return false;
    return true;
  }

  Processor processor_;
  std::shared_ptr<InQueue> input_;
  std::vector<std::unique_ptr<Edge>> edges_;
  std::vector<std::optional<Out>> pending_;  // sequential mode, one per edge
};

// Helpers over a set of modules (a pipeline).
using ModuleList = std::vector<ModuleBase*>;
// Starts every module; on an error stops those already started.
Status startAll(const ModuleList& modules);
// Joins every module; returns the first failure (in list order), else Ok.
Status joinAll(const ModuleList& modules);
void stopAll(const ModuleList& modules);
// The first failure among the modules, else Ok.
Status firstFailure(const ModuleList& modules);
// One sequential round: spinOnce() on each module in order, repeated until a
// round consumes nothing. Returns true if anything was processed.
bool spinUntilIdle(const ModuleList& modules);
// Sequential run to the end: spins in order until every module has ended.
// The caller must have closed the first queue(s) (or be feeding them from a
// processor). Fails if a round makes no progress while modules are still
// running (a deadlock: e.g. an unclosed input), or on a module failure.
Status runSequential(const ModuleList& modules);

}  // namespace dymslam
