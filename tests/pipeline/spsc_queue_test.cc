#include "dymslam/pipeline/spsc_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

namespace dymslam {
namespace {

using namespace std::chrono_literals;

TEST(SpscQueue, FifoSingleThread) {
  SpscQueue<int> q(3);
  EXPECT_EQ(q.capacity(), 3u);
  EXPECT_TRUE(q.tryPush(1));
  EXPECT_TRUE(q.tryPush(2));
  EXPECT_TRUE(q.push(3));
  int extra = 4;
  EXPECT_FALSE(q.tryPush(std::move(extra)));  // full
  EXPECT_EQ(extra, 4);                        // left intact for a retry
  EXPECT_EQ(q.sizeApprox(), 3u);
  EXPECT_EQ(*q.pop(), 1);
  EXPECT_EQ(*q.tryPop(), 2);
  EXPECT_EQ(*q.popFor(10ms), 3);
  EXPECT_FALSE(q.tryPop());
  EXPECT_FALSE(q.popFor(1ms));
  EXPECT_FALSE(q.finished());
  q.close();
  EXPECT_TRUE(q.finished());
  EXPECT_FALSE(q.pop());
  EXPECT_FALSE(q.push(5));
}

TEST(SpscQueue, MoveOnlyNonDefaultConstructibleItems) {
  struct Item {
    explicit Item(int v) : p(std::make_unique<int>(v)) {}
    std::unique_ptr<int> p;
  };
  for (QueuePolicy policy : {QueuePolicy::kBlock, QueuePolicy::kKeepNewest}) {
    SpscQueue<Item> q(2, policy);
    EXPECT_TRUE(q.push(Item(7)));
    auto got = q.pop();
    ASSERT_TRUE(got);
    EXPECT_EQ(*got->p, 7);
  }
}

TEST(SpscQueue, CloseDrainsRemainingItemsThenEnds) {
  SpscQueue<int> q(4);
  q.push(1);
  q.push(2);
  q.close();
  EXPECT_FALSE(q.finished());
  EXPECT_EQ(*q.pop(), 1);
  EXPECT_EQ(*q.pop(), 2);
  EXPECT_FALSE(q.pop());
  EXPECT_FALSE(q.pop());  // sticky
}

TEST(SpscQueue, CloseWhileEmpty) {
  for (QueuePolicy policy : {QueuePolicy::kBlock, QueuePolicy::kKeepNewest}) {
    SpscQueue<int> q(2, policy);
    q.close();
    EXPECT_FALSE(q.pop());
    EXPECT_FALSE(q.tryPop());
    EXPECT_FALSE(q.popFor(50ms));
    EXPECT_TRUE(q.finished());
  }
}

TEST(SpscQueue, CloseWakesConsumerBlockedInPop) {
  for (QueuePolicy policy : {QueuePolicy::kBlock, QueuePolicy::kKeepNewest}) {
    SpscQueue<int> q(2, policy);
    std::atomic<bool> returned{false};
    std::optional<int> got = 42;
    std::thread consumer([&] {
      got = q.pop();
      returned = true;
    });
    std::this_thread::sleep_for(30ms);
    EXPECT_FALSE(returned.load());
    const auto t0 = std::chrono::steady_clock::now();
    q.close();
    consumer.join();
    EXPECT_TRUE(returned.load());
    EXPECT_FALSE(got);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
  }
}

TEST(SpscQueue, CloseWakesProducerBlockedOnFullQueue) {
  SpscQueue<int> q(2);
  q.push(1);
  q.push(2);
  std::atomic<int> result{-1};
  std::thread producer([&] { result = q.push(3) ? 1 : 0; });
  std::this_thread::sleep_for(30ms);
  EXPECT_EQ(result.load(), -1);  // still blocked: the queue is full
  q.close();
  producer.join();
  EXPECT_EQ(result.load(), 0);
  // The consumer still drains what was accepted before the close.
  EXPECT_EQ(*q.pop(), 1);
  EXPECT_EQ(*q.pop(), 2);
  EXPECT_FALSE(q.pop());
}

TEST(SpscQueue, BackPressureBlocksProducerAndLosesNothing) {
  auto q = std::make_shared<SpscQueue<int>>(2, QueuePolicy::kBlock);
  constexpr int kN = 40;
  std::atomic<int> produced{0};
  std::size_t max_seen_size = 0;
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i) {
      EXPECT_TRUE(q->push(int(i)));
      produced = i + 1;
    }
    q->close();
  });
  std::vector<int> got;
  std::this_thread::sleep_for(20ms);
  // The consumer has not started: the producer must be stuck at capacity.
  EXPECT_EQ(produced.load(), 2);
  while (auto v = q->pop()) {
    got.push_back(*v);
    max_seen_size = std::max(max_seen_size, q->sizeApprox());
    // A slow consumer: the producer can only be a bounded distance ahead.
    EXPECT_LE(produced.load() - static_cast<int>(got.size()), 3);
    std::this_thread::sleep_for(200us);
  }
  producer.join();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kN));
  for (int i = 0; i < kN; ++i) EXPECT_EQ(got[i], i);
  EXPECT_LE(max_seen_size, 2u);
  EXPECT_EQ(q->dropped(), 0u);
}

TEST(SpscQueue, KeepNewestDropsOldItemsForSlowConsumer) {
  SpscQueue<int> q(8, QueuePolicy::kKeepNewest);
  EXPECT_EQ(q.capacity(), 1u);
  constexpr int kN = 2000;
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i) {
      EXPECT_TRUE(q.push(int(i)));  // never blocks
      if (i % 10 == 0) std::this_thread::sleep_for(100us);
    }
    q.close();
  });
  std::vector<int> got;
  while (auto v = q.pop()) {
    got.push_back(*v);
    std::this_thread::sleep_for(1ms);  // much slower than the producer
  }
  producer.join();
  ASSERT_GT(got.size(), 2u);
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_LT(got[i - 1], got[i]);
  EXPECT_EQ(got.back(), kN - 1);  // the newest item survives
  EXPECT_GT(q.dropped(), 0u);
  EXPECT_EQ(q.dropped() + got.size(), static_cast<std::size_t>(kN));  // every item seen or counted
  EXPECT_EQ(q.pushed(), static_cast<std::size_t>(kN));
}

TEST(SpscQueue, KeepNewestSingleThreadReplaces) {
  SpscQueue<int> q(1, QueuePolicy::kKeepNewest);
  q.push(1);
  q.push(2);
  q.push(3);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.sizeApprox(), 1u);
  EXPECT_EQ(*q.tryPop(), 3);
  EXPECT_FALSE(q.tryPop());
  q.push(4);
  EXPECT_EQ(*q.popFor(1ms), 4);
}

TEST(SpscQueue, ThreadedStressKeepsOrder) {
  // Small capacities hand over items through the semaphores often: fewer items.
  for (auto [capacity, kN] : {std::pair<std::size_t, std::uint64_t>{1, 20000}, {7, 50000}, {256, 300000}}) {
    SpscQueue<std::uint64_t> q(capacity);
    const auto t0 = std::chrono::steady_clock::now();
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < kN; ++i) q.push(std::uint64_t(i));
      q.close();
    });
    std::uint64_t expected = 0;
    bool in_order = true;
    while (auto v = q.pop()) {
      in_order = in_order && *v == expected;
      ++expected;
    }
    producer.join();
    EXPECT_TRUE(in_order) << "capacity " << capacity;
    EXPECT_EQ(expected, kN) << "capacity " << capacity;
    std::printf("capacity %zu: %llu items in %.0f ms\n", capacity, static_cast<unsigned long long>(kN),
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
}

TEST(SpscQueue, TryPopLatestSkipsToNewest) {
  SpscQueue<int> q(8);
  EXPECT_FALSE(q.tryPopLatest());
  for (int i = 1; i <= 5; ++i) q.push(int(i));
  EXPECT_EQ(*q.tryPopLatest(), 5);
  EXPECT_EQ(q.dropped(), 4u);
  EXPECT_FALSE(q.tryPop());
}

TEST(SpscQueue, ParsePolicy) {
  EXPECT_EQ(*parseQueuePolicy("block"), QueuePolicy::kBlock);
  EXPECT_EQ(*parseQueuePolicy(toString(QueuePolicy::kKeepNewest)), QueuePolicy::kKeepNewest);
  auto bad = parseQueuePolicy("newest");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("newest"), std::string::npos);
}

}  // namespace
}  // namespace dymslam
