#include "dymslam/core/profiler.h"

#include <gtest/gtest.h>

#include <thread>

namespace dymslam {

TEST(ProfilerTest, StatsWorkedByHand) {
  // 1..20: mean 10.5, median (10+11)/2, p95 nearest rank ceil(19) = 19, max 20.
  std::vector<double> s;
  for (int i = 20; i >= 1; --i) s.push_back(i);
  const StageStats st = computeStats(s);
  EXPECT_EQ(st.count, 20u);
  EXPECT_DOUBLE_EQ(st.mean_ms, 10.5);
  EXPECT_DOUBLE_EQ(st.median_ms, 10.5);
  EXPECT_DOUBLE_EQ(st.p95_ms, 19.0);
  EXPECT_DOUBLE_EQ(st.max_ms, 20.0);
  EXPECT_DOUBLE_EQ(st.total_ms, 210.0);
}

TEST(ProfilerTest, OddCountMedianAndEmpty) {
  EXPECT_DOUBLE_EQ(computeStats({3, 1, 2}).median_ms, 2.0);
  EXPECT_EQ(computeStats({}).count, 0u);
}

TEST(ProfilerTest, KeepsFirstSeenOrderAndIsThreadSafe) {
  Profiler p;
  p.record("b", 1);
  p.record("a", 2);
  std::thread t1([&] { for (int i = 0; i < 1000; ++i) p.record("a", 1); });
  std::thread t2([&] { for (int i = 0; i < 1000; ++i) p.record("b", 1); });
  t1.join();
  t2.join();
  const auto rows = p.all();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].first, "b");
  EXPECT_EQ(rows[0].second.count, 1001u);
  EXPECT_EQ(rows[1].second.count, 1001u);
  EXPECT_NE(p.table().find("median"), std::string::npos);
}

TEST(ProfilerTest, ScopedTimerRecordsOnce) {
  Profiler p;
  { ScopedTimer t(&p, "x"); }
  { ScopedTimer t(nullptr, "y"); }
  EXPECT_EQ(p.stats("x").count, 1u);
  EXPECT_EQ(p.stats("y").count, 0u);
}

}  // namespace dymslam
