// CaptureThread over the real V4l2Camera and the fake UVC ZED.
#include "dymslam/capture/capture_thread.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture_test_util.h"
#include "dymslam/capture/zed_modes.h"

namespace dymslam {
namespace {

using capture_test::contains;
using capture_test::FakeCameraEnv;

struct Rig {
  std::unique_ptr<V4l2Camera> camera;
  StereoRectifier rectifier;
};

Rig openVga(int fps) {
  CameraConfig c;
  c.device = capture_test::kFakeDevice;
  c.width = 1344;
  c.height = 376;
  c.fps = fps;
  auto cam = V4l2Camera::open(c);
  EXPECT_TRUE(cam.ok()) << cam.message();
  auto rect = loadCaptureRectifier(capture_test::corridorShort() + "/calib.txt", ZedResolution::kVGA);
  EXPECT_TRUE(rect.ok()) << rect.message();
  return {cam.ok() ? std::move(cam.value()) : nullptr, rect.value()};
}

TEST(CaptureThread, DeliversRectifiedFramesInOrder) {
  FakeCameraEnv env({{"FAKE_V4L2_SEQUENCE", capture_test::corridorShort()}});
  Rig rig = openVga(30);
  ASSERT_TRUE(rig.camera);
  auto q = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest, "capture");
  CaptureOptions opt;
  opt.max_frames = 8;
  CaptureThread cap(std::move(rig.camera), rig.rectifier, q, opt);
  ASSERT_TRUE(cap.start().ok());
  std::vector<StereoFrame> got;
  while (auto f = q->pop()) got.push_back(std::move(*f));
  ASSERT_TRUE(cap.join().ok()) << cap.endReason();
  EXPECT_EQ(cap.endReason(), "frame limit");
  const CaptureStats s = cap.stats();
  EXPECT_EQ(s.delivered + s.sequence_gaps, 8u);
  EXPECT_EQ(s.pushed, s.delivered);
  EXPECT_EQ(got.size() + s.dropped, s.pushed);
  ASSERT_GE(got.size(), 6u);  // a fast consumer loses (almost) nothing
  for (size_t i = 1; i < got.size(); ++i) {
    EXPECT_GT(got[i].index, got[i - 1].index);
    EXPECT_NEAR(got[i].timestamp - got[i - 1].timestamp, (got[i].index - got[i - 1].index) / 30.0, 1e-3);
  }
  // index = the served sequence frame: the images match it.
  const StereoFrame& f = got.back();
  EXPECT_EQ(f.left.size(), cv::Size(672, 376));
  EXPECT_EQ(f.left.type(), CV_8UC3);
  cv::Mat src = cv::imread(capture_test::corridorShort() + "/image_3/" + cv::format("%06llu.jpg", (unsigned long long)f.index));
  ASSERT_FALSE(src.empty());
  cv::Mat diff;
  cv::absdiff(src, f.right, diff);
  EXPECT_LT(cv::mean(diff)[1], 3.0);
}

TEST(CaptureThread, SlowConsumerDropsAreCounted) {
  FakeCameraEnv env({{"FAKE_V4L2_LOOP", "1"}});  // synthetic frames
  Rig rig = openVga(100);
  ASSERT_TRUE(rig.camera);
  auto q = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest, "capture");
  CaptureOptions opt;
  opt.max_frames = 30;
  CaptureThread cap(std::move(rig.camera), rig.rectifier, q, opt);
  ASSERT_TRUE(cap.start().ok());
  size_t consumed = 0;
  std::uint64_t last = 0;
  while (auto f = q->pop()) {
    if (consumed > 0) {
      EXPECT_GT(f->index, last);
    }
    last = f->index;
    ++consumed;
    std::this_thread::sleep_for(std::chrono::milliseconds(60));  // 6 frame periods per frame
  }
  ASSERT_TRUE(cap.join().ok()) << cap.endReason();
  const CaptureStats s = cap.stats();
  EXPECT_GE(s.delivered, 25u);     // the capture thread keeps up with the driver...
  EXPECT_EQ(s.pushed, s.delivered);
  EXPECT_GE(s.dropped, 15u);       // ...and the queue keeps only the newest frame
  EXPECT_EQ(consumed + s.dropped, s.pushed);
  EXPECT_LE(consumed, 12u);
}

TEST(CaptureThread, UnplugEndsWithTheCameraError) {
  FakeCameraEnv env({{"FAKE_V4L2_UNPLUG_AFTER", "4"}});
  Rig rig = openVga(100);
  ASSERT_TRUE(rig.camera);
  auto q = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest, "capture");
  CaptureThread cap(std::move(rig.camera), rig.rectifier, q);
  ASSERT_TRUE(cap.start().ok());
  size_t n = 0;
  while (q->pop()) ++n;  // the queue closes when the camera is gone
  Status st = cap.join();
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(contains(st.message(), "disconnected after 4 frames")) << st.message();
  EXPECT_EQ(cap.stats().delivered, 4u);
  EXPECT_LE(n, 4u);
  EXPECT_GE(n, 1u);
}

TEST(CaptureThread, StalledCameraIsAnError) {
  FakeCameraEnv env({{"FAKE_V4L2_MAX_FRAMES", "2"}});
  Rig rig = openVga(100);
  ASSERT_TRUE(rig.camera);
  auto q = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest, "capture");
  CaptureOptions opt;
  opt.poll_timeout_ms = 50;
  opt.stall_timeout_s = 0.3;
  CaptureThread cap(std::move(rig.camera), rig.rectifier, q, opt);
  ASSERT_TRUE(cap.start().ok());
  while (q->pop()) {
  }
  Status st = cap.join();
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(contains(st.message(), "stalled")) << st.message();
  EXPECT_EQ(cap.stats().delivered, 2u);
}

TEST(CaptureThread, StallsShorterThanTheTimeoutAreRiddenOut) {
  // the sensor pauses 150 ms every 5 frames; the stall timeout is 0.6 s: every frame comes
  FakeCameraEnv env({{"FAKE_V4L2_MAX_FRAMES", "15"}, {"FAKE_V4L2_STALL_EVERY", "5"}, {"FAKE_V4L2_STALL_MS", "150"}});
  Rig rig = openVga(100);
  ASSERT_TRUE(rig.camera);
  auto q = std::make_shared<SpscQueue<StereoFrame>>(4, QueuePolicy::kBlock, "capture");
  CaptureOptions opt;
  opt.max_frames = 15;
  opt.poll_timeout_ms = 50;
  opt.stall_timeout_s = 0.6;
  CaptureThread cap(std::move(rig.camera), rig.rectifier, q, opt);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(cap.start().ok());
  std::vector<double> ts;
  while (auto f = q->pop()) ts.push_back(f->timestamp);
  ASSERT_TRUE(cap.join().ok()) << cap.endReason();
  EXPECT_EQ(cap.endReason(), "frame limit");
  EXPECT_EQ(cap.stats().delivered, 15u);
  // the pauses are in the stream: 3 x 150 ms on top of 15 frames at 100 fps
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  ASSERT_EQ(ts.size(), 15u);
  EXPECT_GT(ts[4] - ts[3], 0.14);  // (frame 4, the fifth, comes late)
}

TEST(CaptureThread, StopEndsCleanlyAndCalibrationSizeIsChecked) {
  FakeCameraEnv env({{"FAKE_V4L2_LOOP", "1"}});
  {
    Rig rig = openVga(30);
    ASSERT_TRUE(rig.camera);
    auto q = std::make_shared<SpscQueue<StereoFrame>>(1, QueuePolicy::kKeepNewest);
    CaptureThread cap(std::move(rig.camera), rig.rectifier, q);
    ASSERT_TRUE(cap.start().ok());
    ASSERT_TRUE(q->pop().has_value());
    cap.stop();
    EXPECT_TRUE(cap.join().ok());
    EXPECT_EQ(cap.endReason(), "stopped");
  }
  CameraConfig c;
  c.device = capture_test::kFakeDevice;
  c.width = 2560;
  c.height = 720;
  auto cam = V4l2Camera::open(c);
  ASSERT_TRUE(cam.ok()) << cam.message();
  auto rect = loadCaptureRectifier(capture_test::corridorShort() + "/calib.txt", ZedResolution::kVGA);
  ASSERT_TRUE(rect.ok());
  CaptureThread cap(std::move(cam.value()), rect.value(), std::make_shared<SpscQueue<StereoFrame>>(1));
  Status st = cap.start();
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(contains(st.message(), "1280x720")) << st.message();
}

}  // namespace
}  // namespace dymslam
