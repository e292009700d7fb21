#include "dymslam/pipeline/pipeline_module.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dymslam/core/logging.h"

namespace dymslam {
namespace {

using namespace std::chrono_literals;
using U64 = std::uint64_t;
template <class T>
using Q = std::shared_ptr<SpscQueue<T>>;
template <class T>
Q<T> makeQ(std::size_t cap, QueuePolicy p = QueuePolicy::kBlock) {
  return std::make_shared<SpscQueue<T>>(cap, p);
}

// A deterministic hash used as a "stage computation" with a known answer.
U64 mix(U64 x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

std::vector<U64> drain(SpscQueue<U64>& q) {
  std::vector<U64> out;
  while (auto v = q.pop()) out.push_back(*v);
  return out;
}

class QuietLogs : public ::testing::Test {
 protected:
  void SetUp() override {
    saved_ = logLevel();
    setLogLevel(LogLevel::kQuiet);  // failure tests log errors on purpose
  }
  void TearDown() override { setLogLevel(saved_); }
  LogLevel saved_{};
};

using PipelineModuleTest = QuietLogs;

TEST_F(PipelineModuleTest, ThreadedChainOfThreeKeepsOrderAndLosesNothing) {
  constexpr U64 kN = 100000;
  auto q0 = makeQ<U64>(256), q1 = makeQ<U64>(256), q2 = makeQ<U64>(256), q3 = makeQ<U64>(256);
  Profiler profiler;
  PipelineModule<U64, U64> a("a", [](U64&& x) { return std::optional<U64>(x * 3); }, q0, &profiler);
  PipelineModule<U64, U64> b("b", [](U64&& x) { return std::optional<U64>(x + 1); }, q1);
  PipelineModule<U64, U64> c("c", [](U64&& x) { return std::optional<U64>(x * 2); }, q2);
  a.addOutput(q1);
  b.addOutput(q2);
  c.addOutput(q3);
  ASSERT_TRUE(startAll({&a, &b, &c}).ok());
  std::thread source([&] {
    for (U64 i = 0; i < kN; ++i) q0->push(U64(i));
    q0->close();
  });
  const std::vector<U64> out = drain(*q3);
  source.join();
  ASSERT_TRUE(joinAll({&a, &b, &c}).ok());
  ASSERT_EQ(out.size(), kN);
  bool ok = true;
  for (U64 i = 0; i < kN; ++i) ok = ok && out[i] == (3 * i + 1) * 2;
  EXPECT_TRUE(ok);
  for (ModuleBase* m : ModuleList{&a, &b, &c}) {
    EXPECT_EQ(m->state(), ModuleState::kFinished) << m->name();
    EXPECT_EQ(m->processedCount(), kN) << m->name();
  }
  EXPECT_EQ(profiler.stats("a").count, kN);  // timed under the module's name
  EXPECT_EQ(profiler.stats("b").count, 0u);  // b was given no profiler
}

// tracking -> segmentation -> {BA, dense} plus a seg -> tracking feedback edge.
struct Diamond {
  Q<U64> frames = makeQ<U64>(4), tracked = makeQ<U64>(4), to_ba = makeQ<U64>(4), to_dense = makeQ<U64>(4);
  Q<U64> ba_out = makeQ<U64>(1 << 12), dense_out = makeQ<U64>(1 << 12);
  Q<int> feedback = makeQ<int>(1, QueuePolicy::kKeepNewest);
  int labels_seen = 0;
  PipelineModule<U64, U64> tracking{"tracking",
                                    [this](U64&& f) {
                                      if (auto labels = feedback->tryPop()) labels_seen += *labels >= 0;
                                      return std::optional<U64>(mix(f));
                                    },
                                    frames};
  PipelineModule<U64, U64> seg{"segmentation", [](U64&& x) { return std::optional<U64>(x ^ 0x5a5a); },
                               tracked};
  // BA only takes every 4th result ("keyframes"); dense takes all.
  PipelineModule<U64, U64> ba{"ba",
                              [](U64&& x) { return x % 4 == 0 ? std::optional<U64>(x) : std::nullopt; },
                              to_ba};
  PipelineModule<U64, U64> dense{"dense", [](U64&& x) { return std::optional<U64>(x + 7); }, to_dense};
  Diamond() {
    tracking.addOutput(tracked);
    seg.addOutput(to_ba);
    seg.addOutput(to_dense);
    seg.addOutput(feedback, [](const U64& x) { return std::optional<int>(int(x & 0xff)); });
    ba.addOutput(ba_out);
    dense.addOutput(dense_out);
  }
  ModuleList modules() { return {&tracking, &seg, &ba, &dense}; }
};

std::vector<U64> expectedDense(U64 n) {
  std::vector<U64> v;
  for (U64 i = 0; i < n; ++i) v.push_back((mix(i) ^ 0x5a5a) + 7);
  return v;
}
std::vector<U64> expectedBa(U64 n) {
  std::vector<U64> v;
  for (U64 i = 0; i < n; ++i)
    if (((mix(i) ^ 0x5a5a) % 4) == 0) v.push_back(mix(i) ^ 0x5a5a);
  return v;
}

TEST_F(PipelineModuleTest, EndOfStreamPropagatesThroughFanOut) {
  constexpr U64 kN = 3000;
  Diamond d;
  ASSERT_TRUE(startAll(d.modules()).ok());
  // Results are consumed only at the end: the sinks' queues are large enough.
  for (U64 i = 0; i < kN; ++i) ASSERT_TRUE(d.frames->push(U64(i)));
  d.frames->close();
  ASSERT_TRUE(joinAll(d.modules()).ok());  // returns only if every branch saw end of stream
  for (ModuleBase* m : d.modules()) EXPECT_EQ(m->state(), ModuleState::kFinished) << m->name();
  EXPECT_TRUE(d.feedback->closed());
  EXPECT_TRUE(d.ba_out->closed());
  EXPECT_TRUE(d.dense_out->closed());
  EXPECT_EQ(drain(*d.dense_out), expectedDense(kN));
  EXPECT_EQ(drain(*d.ba_out), expectedBa(kN));
  EXPECT_GT(d.labels_seen, 0);
}

TEST_F(PipelineModuleTest, SequentialRunsAreIdenticalAndMatchThreaded) {
  constexpr U64 kN = 2000;
  auto sequential = [&] {
    Diamond d;
    for (U64 i = 0; i < kN; ++i) {
      EXPECT_TRUE(d.frames->push(U64(i)));
      spinUntilIdle(d.modules());
    }
    d.frames->close();
    EXPECT_TRUE(runSequential(d.modules()).ok());
    // In one thread the feedback of frame i reaches tracking before frame i+1.
    EXPECT_EQ(d.labels_seen, static_cast<int>(kN - 1));
    return std::make_pair(drain(*d.dense_out), drain(*d.ba_out));
  };
  const auto run1 = sequential();
  const auto run2 = sequential();
  EXPECT_EQ(run1, run2);
  EXPECT_EQ(run1.first, expectedDense(kN));
  EXPECT_EQ(run1.second, expectedBa(kN));

  Diamond t;
  ASSERT_TRUE(startAll(t.modules()).ok());
  for (U64 i = 0; i < kN; ++i) t.frames->push(U64(i));
  t.frames->close();
  ASSERT_TRUE(joinAll(t.modules()).ok());
  EXPECT_EQ(drain(*t.dense_out), run1.first);
  EXPECT_EQ(drain(*t.ba_out), run1.second);
}

TEST_F(PipelineModuleTest, SequentialModeHoldsOutputWhenFull) {
  auto in = makeQ<U64>(8), out = makeQ<U64>(1);
  PipelineModule<U64, U64> m("m", [](U64&& x) { return std::optional<U64>(x); }, in);
  m.addOutput(out);
  in->push(1);
  in->push(2);
  EXPECT_EQ(m.spinOnce(), SpinResult::kProcessed);  // 1 -> out
  EXPECT_EQ(m.spinOnce(), SpinResult::kProcessed);  // 2 held: out is full
  EXPECT_EQ(m.spinOnce(), SpinResult::kBlocked);
  EXPECT_EQ(*out->tryPop(), 1u);
  in->close();
  EXPECT_EQ(m.spinOnce(), SpinResult::kFinished);  // flushes 2, then sees end of input
  EXPECT_EQ(*out->tryPop(), 2u);
  EXPECT_FALSE(out->tryPop());
  EXPECT_TRUE(out->closed());
  EXPECT_EQ(m.state(), ModuleState::kFinished);
}

TEST_F(PipelineModuleTest, RunSequentialReportsAStall) {
  auto in = makeQ<U64>(8), out = makeQ<U64>(8);
  PipelineModule<U64, U64> m("never_fed", [](U64&& x) { return std::optional<U64>(x); }, in);
  m.addOutput(out);
  Status st = runSequential({&m});  // input never closed
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("never_fed"), std::string::npos) << st.message();
}

TEST_F(PipelineModuleTest, ProcessorExceptionEndsPipelineCleanly) {
  for (bool threaded : {true, false}) {
    auto q0 = makeQ<U64>(2), q1 = makeQ<U64>(2), q2 = makeQ<U64>(2);
    StopToken token;
    PipelineModule<U64, U64> a("a", [](U64&& x) { return std::optional<U64>(x); }, q0);
    PipelineModule<U64, U64> bad("bad", [](U64&& x) -> std::optional<U64> {
      if (x == 5) throw std::runtime_error("bad frame 5");
      return x;
    }, q1);
    PipelineModule<U64, U64> sink("sink", [](U64&& x) { return std::optional<U64>(x); }, q2);
    a.addOutput(q1);
    bad.addOutput(q2);
    ModuleList all{&a, &bad, &sink};
    for (ModuleBase* m : all) m->setStopToken(token);
    Status st;
    if (threaded) {
      ASSERT_TRUE(startAll(all).ok());
      // The source keeps pushing; it must be released (push() == false) once the run ends.
      U64 i = 0;
      while (q0->push(U64(i)) && i < 1000000) ++i;
      EXPECT_LT(i, 1000000u);
      st = joinAll(all);
    } else {
      for (U64 i = 0; i < 100 && q0->push(U64(i)); ++i) spinUntilIdle(all);
      st = runSequential(all);
    }
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("'bad'"), std::string::npos) << st.message();
    EXPECT_NE(st.message().find("bad frame 5"), std::string::npos) << st.message();
    EXPECT_EQ(bad.state(), ModuleState::kFailed);
    EXPECT_TRUE(token.stopRequested());
    EXPECT_TRUE(a.ended());
    EXPECT_TRUE(sink.ended());
    EXPECT_TRUE(a.status().ok());
    EXPECT_TRUE(q0->closed());
    std::size_t got = 0;
    while (q2->tryPop()) ++got;
    EXPECT_LE(got, 5u);
  }
}

TEST_F(PipelineModuleTest, ExceptionWithoutTokenStillEndsBothDirections) {
  auto q0 = makeQ<U64>(2), q1 = makeQ<U64>(2), q2 = makeQ<U64>(64);
  PipelineModule<U64, U64> a("a", [](U64&& x) { return std::optional<U64>(x); }, q0);
  PipelineModule<U64, U64> bad("bad", [](U64&&) -> std::optional<U64> { throw 42; }, q1);
  a.addOutput(q1);
  bad.addOutput(q2);
  ASSERT_TRUE(startAll({&a, &bad}).ok());
  while (q0->push(1)) {
  }
  Status st = joinAll({&a, &bad});
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("unknown exception"), std::string::npos);
  EXPECT_EQ(a.state(), ModuleState::kStopped);  // its only output was closed
  EXPECT_TRUE(q2->closed());
}

TEST_F(PipelineModuleTest, DestroyRunningModules) {
  auto q0 = makeQ<U64>(2), q1 = makeQ<U64>(2);
  const auto t0 = std::chrono::steady_clock::now();
  {
    // a is blocked pushing into a full q1 (nobody consumes it); b waits on an empty input.
    auto q2 = makeQ<U64>(2);
    PipelineModule<U64, U64> a("a", [](U64&& x) { return std::optional<U64>(x); }, q0);
    PipelineModule<U64, U64> b("b", [](U64&& x) { return std::optional<U64>(x); }, q2);
    a.addOutput(q1);
    b.addOutput(makeQ<U64>(2));
    ASSERT_TRUE(a.start().ok());
    ASSERT_TRUE(b.start().ok());
    for (U64 i = 0; i < 5; ++i) q0->tryPush(U64(i));
    std::this_thread::sleep_for(20ms);
    EXPECT_EQ(a.state(), ModuleState::kRunning);
  }  // destructors stop and join
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_TRUE(q0->closed());
  EXPECT_TRUE(q1->closed());
}

TEST_F(PipelineModuleTest, StopAndStopToken) {
  auto q0 = makeQ<U64>(2), q1 = makeQ<U64>(2);
  StopToken token;
  PipelineModule<U64, U64> a("a", [](U64&& x) { return std::optional<U64>(x); }, q0);
  a.addOutput(q1);
  a.setStopToken(token);
  ASSERT_TRUE(a.start().ok());
  EXPECT_FALSE(a.start().ok());  // only once
  token.requestStop();
  a.join();
  EXPECT_EQ(a.state(), ModuleState::kStopped);
  EXPECT_TRUE(q1->closed());
  EXPECT_TRUE(a.status().ok());

  auto q2 = makeQ<U64>(2);
  PipelineModule<U64, U64> b("b", [](U64&& x) { return std::optional<U64>(x); }, q2);
  ASSERT_TRUE(b.start().ok());
  b.stop();
  EXPECT_EQ(b.state(), ModuleState::kStopped);
  b.stop();  // idempotent
}

TEST_F(PipelineModuleTest, WiringErrors) {
  PipelineModule<U64, U64> no_input("lonely", [](U64&& x) { return std::optional<U64>(x); }, nullptr);
  Status st = no_input.start();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("lonely"), std::string::npos);

  using Ptr = std::unique_ptr<int>;
  auto in = makeQ<Ptr>(2);
  PipelineModule<Ptr, Ptr> move_only("move_only", [](Ptr&& p) { return std::optional<Ptr>(std::move(p)); }, in);
  move_only.addOutput(makeQ<Ptr>(2));
  move_only.addOutput(makeQ<Ptr>(2));
  EXPECT_FALSE(move_only.start().ok());  // fan-out of a non-copyable type
}

TEST_F(PipelineModuleTest, MoveOnlyItemsThroughOneEdge) {
  using Ptr = std::unique_ptr<int>;
  auto in = makeQ<Ptr>(4), out = makeQ<Ptr>(8);
  PipelineModule<Ptr, Ptr> m("m", [](Ptr&& p) { *p += 1; return std::optional<Ptr>(std::move(p)); }, in);
  m.addOutput(out);
  for (int i = 0; i < 3; ++i) in->push(std::make_unique<int>(i));
  in->close();
  ASSERT_TRUE(runSequential({&m}).ok());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(**out->pop(), i + 1);
}

}  // namespace
}  // namespace dymslam
