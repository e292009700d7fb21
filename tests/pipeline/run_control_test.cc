#include "dymslam/pipeline/run_control.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <sstream>
#include <string>
#include <thread>

#include "dymslam/pipeline/progress_line.h"

namespace dymslam {
namespace {

using namespace std::chrono_literals;

TEST(RunControl, SignalSetsGlobalStopFlag) {
  clearStopRequest();
  installStopSignalHandlers();
  EXPECT_FALSE(stopRequested());
  StopToken linked = StopToken::followingSignals();
  StopToken plain;
  EXPECT_FALSE(linked.stopRequested());
  std::raise(SIGINT);  // handled: the process keeps running
  EXPECT_TRUE(stopRequested());
  EXPECT_EQ(stopSignal(), SIGINT);
  EXPECT_TRUE(linked.stopRequested());
  EXPECT_FALSE(plain.stopRequested());
  clearStopRequest();
  EXPECT_FALSE(stopRequested());
  EXPECT_FALSE(linked.stopRequested());

  installStopSignalHandlers();  // SA_RESETHAND: re-arm for the next signal
  std::raise(SIGTERM);
  EXPECT_TRUE(stopRequested());
  EXPECT_EQ(stopSignal(), SIGTERM);
  clearStopRequest();
  installStopSignalHandlers();
}

TEST(RunControl, StopTokenCopiesShareTheFlag) {
  StopToken a;
  StopToken b = a;
  StopToken other;
  EXPECT_TRUE(a.sameFlag(b));
  EXPECT_FALSE(a.sameFlag(other));
  std::thread t([b] { b.requestStop(); });
  t.join();
  EXPECT_TRUE(a.stopRequested());
  EXPECT_FALSE(other.stopRequested());
  EXPECT_FALSE(stopRequested());  // the global flag is separate
}

TEST(ProgressLine, LineModePrintsEveryNFrames) {
  std::ostringstream out;
  ProgressOptions opt;
  opt.mode = ProgressOptions::Mode::kLines;
  opt.every_frames = 10;
  opt.every_seconds = 1e9;
  {
    ProgressLine p("track", 100, opt, &out);
    for (std::size_t i = 1; i <= 100; ++i) p.update(i, "kf " + std::to_string(i / 10));
    EXPECT_EQ(p.linesPrinted(), 9u);  // frames 11, 21, ..., 91 (the first update only starts the clock)
    p.finish();
    EXPECT_EQ(p.linesPrinted(), 10u);
    p.finish();  // idempotent
    EXPECT_EQ(p.linesPrinted(), 10u);
  }
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 10);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_NE(text.find("[track] frame 11/100 (11%)"), std::string::npos) << text;
  EXPECT_NE(text.find("frame 100/100 (100%)"), std::string::npos) << text;
  EXPECT_NE(text.find("| kf 10"), std::string::npos) << text;
  EXPECT_NE(text.find(" fps"), std::string::npos) << text;
}

TEST(ProgressLine, LineModePrintsAfterInterval) {
  std::ostringstream out;
  ProgressOptions opt;
  opt.mode = ProgressOptions::Mode::kLines;
  opt.every_frames = 1000000;
  opt.every_seconds = 0.02;
  ProgressLine p("x", 0, opt, &out);
  p.update(1);
  EXPECT_FALSE(p.due(2));
  std::this_thread::sleep_for(30ms);
  EXPECT_TRUE(p.due(2));
  p.update(2);
  EXPECT_EQ(p.linesPrinted(), 1u);
  EXPECT_NE(out.str().find("[x] frame 2 |"), std::string::npos) << out.str();  // total unknown
}

TEST(ProgressLine, TtyModeRedrawsOneLine) {
  std::ostringstream out;
  ProgressOptions opt;
  opt.mode = ProgressOptions::Mode::kTty;
  opt.tty_refresh_s = 1e9;  // only the first update and finish() draw
  ProgressLine p("dense", 50, opt, &out);
  for (std::size_t i = 1; i <= 50; ++i) p.update(i, i < 10 ? "a much longer extra text" : "x");
  p.finish();
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 2);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_EQ(text.back(), '\n');
}

TEST(ProgressLine, FormatsRateAndEta) {
  ProgressOptions opt;
  opt.mode = ProgressOptions::Mode::kSilent;
  ProgressLine p("t", 300, opt, nullptr);
  p.update(0);  // silent: no clock start, so format() uses its own arguments only
  const auto t0 = ProgressLine::Clock::now();
  // Nothing printed in silent mode.
  EXPECT_EQ(p.linesPrinted(), 0u);
  const std::string s = p.format(0, "", t0);
  EXPECT_NE(s.find("frame 0/300 (0%)"), std::string::npos) << s;
}

TEST(ProgressLine, EtaFromMeanRate) {
  std::ostringstream out;
  ProgressOptions opt;
  opt.mode = ProgressOptions::Mode::kLines;
  opt.every_frames = 1000000;
  opt.every_seconds = 1e9;
  ProgressLine p("t", 1000, opt, &out);
  p.update(0);
  // 100 frames in 10 s => 10 fps, 900 left => ETA 1:30.
  const std::string s = p.format(100, "", ProgressLine::Clock::now() + std::chrono::seconds(10));
  EXPECT_NE(s.find("10.0 fps"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA 1:30"), std::string::npos) << s;
}

}  // namespace
}  // namespace dymslam
