// SpscQueue<T>: a bounded single-producer / single-consumer queue between two
// pipeline threads, built on moodycamel's readerwriterqueue package.
//
//   auto q = std::make_shared<SpscQueue<Frame>>(4, QueuePolicy::kBlock, "frames");
//   producer:  q->push(std::move(frame));   // false once closed (item dropped)
//              q->close();                  // end of stream
//   consumer:  while (auto f = q->pop()) use(*f);   // nullopt = closed and drained
//              q->tryPop() / q->popFor(10ms) / q->tryPopLatest()  // never / bounded wait
//
// Exactly one thread may push and exactly one thread may pop (they may be the
// same thread in sequential mode). close(), closed(), dropped(), sizeApprox()
// and capacity() may be called from any thread.
//
// Policies (chosen per edge):
//  * kBlock: a BlockingReaderWriterCircularBuffer of `capacity` slots. push()
//    waits while the queue is full; nothing is ever dropped (offline runs).
//  * kKeepNewest: a one-slot mailbox (capacity() == 1 whatever was asked). The
//    producer never waits; a new item replaces an unconsumed older one, which is
//    destroyed and counted in dropped() (live runs, feedback edges).
//
// close() is sticky and wakes both sides: a producer blocked in push() returns
// false, a consumer gets the remaining items and then nullopt. Blocked calls
// notice close() within kWakeSlice. Items pushed concurrently with a close()
// from a third thread may or may not be delivered; a close() issued by the
// producer after its last push (the normal end of stream) loses nothing.
#pragma once

#include <readerwriterqueue/atomicops.h>
#include <readerwriterqueue/readerwritercircularbuffer.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "dymslam/core/result.h"

namespace dymslam {

enum class QueuePolicy { kBlock, kKeepNewest };

// "block" / "keep_newest" (the spelling used in config files).
const char* toString(QueuePolicy policy);
Result<QueuePolicy> parseQueuePolicy(const std::string& text);

template <class T>
class SpscQueue {
 public:
  // How often a blocked push/pop re-checks closed(); bounds the close latency.
  static constexpr std::chrono::milliseconds kWakeSlice{5};

  explicit SpscQueue(std::size_t capacity, QueuePolicy policy = QueuePolicy::kBlock,
                     std::string name = "")
      : policy_(policy),
        capacity_(policy == QueuePolicy::kKeepNewest ? 1 : std::max<std::size_t>(capacity, 1)),
        name_(std::move(name)) {
    if (policy_ == QueuePolicy::kBlock) ring_ = std::make_unique<Ring>(capacity_);
  }
  ~SpscQueue() { delete mailbox_.exchange(nullptr, std::memory_order_acquire); }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer. kBlock: waits while full. kKeepNewest: never waits. Returns false
  // (and drops the item) once the queue is closed.
  bool push(T&& item) {
    if (closed()) return false;
    if (policy_ == QueuePolicy::kKeepNewest) {
      mailboxPut(std::move(item));
      return true;
    }
    Box box(std::move(item));
    while (!ring_->wait_enqueue_timed(std::move(box), kWakeSlice)) {
      if (closed()) return false;
    }
    pushed_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  bool push(const T& item) { return push(T(item)); }

  // Producer, never waits. False if closed or (kBlock) full; on false `item` is
  // left untouched so the caller may retry (used by sequential mode).
  bool tryPush(T&& item) {
    if (closed()) return false;
    if (policy_ == QueuePolicy::kKeepNewest) {
      mailboxPut(std::move(item));
      return true;
    }
    Box box(std::move(item));
    if (ring_->try_enqueue(std::move(box))) {  // leaves `box` intact on failure
      pushed_.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    item = std::move(*box);
    return false;
  }

  // Consumer. Blocks until an item arrives (-> item) or the queue is closed and
  // drained (-> nullopt).
  std::optional<T> pop() {
    for (;;) {
      // Read `closed` first: if it was already set, every push before close() is
      // visible, so an empty attempt afterwards really means drained.
      const bool was_closed = closed();
      Box out;
      if (take(out, was_closed ? 0 : kWakeSliceUs)) return out;
      if (was_closed) return std::nullopt;
    }
  }

  // Consumer, never waits: an item if one is available now.
  std::optional<T> tryPop() {
    Box out;
    if (take(out, 0)) return out;
    return std::nullopt;
  }

  // Consumer, never waits: drains what is available now and returns the newest
  // item (the others are discarded and counted in dropped()). For feedback
  // edges polled by the upstream processor.
  std::optional<T> tryPopLatest() {
    std::optional<T> latest = tryPop();
    if (!latest) return latest;
    while (auto next = tryPop()) {
      latest = std::move(next);
      dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    return latest;
  }

  // Consumer: like pop() but gives up after `timeout` (-> nullopt; use
  // finished() to tell end of stream from a timeout).
  template <class Rep, class Period>
  std::optional<T> popFor(std::chrono::duration<Rep, Period> timeout) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    for (;;) {
      const bool was_closed = closed();
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now());
      const std::int64_t wait_us =
          was_closed ? 0 : std::max<std::int64_t>(0, std::min<std::int64_t>(left.count(), kWakeSliceUs));
      Box out;
      if (take(out, wait_us)) return out;
      if (was_closed || wait_us == 0) return std::nullopt;
    }
  }

  // Ends the stream (idempotent, any thread).
  void close() {
    closed_.store(true, std::memory_order_release);
    // Wake a consumer sleeping on the mailbox at once (the ring's waiters poll).
    if (policy_ == QueuePolicy::kKeepNewest) mailbox_ready_.signal();
  }
  bool closed() const { return closed_.load(std::memory_order_acquire); }
  // Closed and nothing left to pop. Exact for the consumer thread once the
  // producer has closed; a hint from other threads.
  bool finished() const { return closed() && sizeApprox() == 0; }

  // Items discarded unseen: replaced in the kKeepNewest mailbox, or skipped by
  // tryPopLatest().
  std::size_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  // Items accepted by push/tryPush so far (including those later dropped).
  std::size_t pushed() const { return pushed_.load(std::memory_order_relaxed); }
  std::size_t sizeApprox() const {
    if (policy_ == QueuePolicy::kKeepNewest)
      return mailbox_.load(std::memory_order_acquire) != nullptr ? 1 : 0;
    return ring_->size_approx();
  }
  std::size_t capacity() const { return capacity_; }
  QueuePolicy policy() const { return policy_; }
  const std::string& name() const { return name_; }

 private:
  // Stored as optional<T> so that T need not be default-constructible.
  using Box = std::optional<T>;
  using Ring = moodycamel::BlockingReaderWriterCircularBuffer<Box>;
  static constexpr std::int64_t kWakeSliceUs =
      std::chrono::duration_cast<std::chrono::microseconds>(kWakeSlice).count();

  // Keep-newest mailbox. The slot is one atomic pointer: the producer publishes
  // a heap node with exchange() and deletes whatever it displaced (an item the
  // consumer never took: a drop); the consumer takes the node with
  // exchange(nullptr). Each node therefore has exactly one owner at any time,
  // whoever won the exchange, so one producer plus one consumer (even plus
  // concurrent close()) cannot double-free or lose ownership. acq_rel on both
  // exchanges orders the payload writes before the consumer's reads.
  // Wake-ups: the producer signals the semaphore only when it filled an empty
  // slot. A signal may be stale (the consumer already took the item with a
  // non-blocking take), which merely costs the consumer one extra loop; it can
  // never be missing, because a producer that finds the slot empty after the
  // consumer's exchange(nullptr) signals it.
  void mailboxPut(T&& item) {
    Box* fresh = new Box(std::move(item));
    Box* old = mailbox_.exchange(fresh, std::memory_order_acq_rel);
    pushed_.fetch_add(1, std::memory_order_relaxed);
    if (old != nullptr) {
      delete old;
      dropped_.fetch_add(1, std::memory_order_relaxed);
    } else {
      mailbox_ready_.signal();
    }
  }

  // Takes one item, waiting at most wait_us (0 = don't wait). Consumer only.
  bool take(Box& out, std::int64_t wait_us) {
    if (policy_ == QueuePolicy::kBlock)
      return wait_us > 0 ? ring_->wait_dequeue_timed(out, wait_us) : ring_->try_dequeue(out);
    if (takeMailbox(out)) return true;
    if (wait_us <= 0) return false;
    mailbox_ready_.wait(wait_us);
    return takeMailbox(out);
  }
  bool takeMailbox(Box& out) {
    Box* node = mailbox_.exchange(nullptr, std::memory_order_acq_rel);
    if (node == nullptr) return false;
    out = std::move(*node);
    delete node;
    return true;
  }

  const QueuePolicy policy_;
  const std::size_t capacity_;
  const std::string name_;
  std::unique_ptr<Ring> ring_;  // kBlock
  std::atomic<Box*> mailbox_{nullptr};  // kKeepNewest
  moodycamel::spsc_sema::LightweightSemaphore mailbox_ready_;
  std::atomic<bool> closed_{false};
  std::atomic<std::size_t> dropped_{0};
  std::atomic<std::size_t> pushed_{0};
};

}  // namespace dymslam
