// The real V4l2Camera against the fake UVC ZED (libfake_v4l2.so, preloaded).
#include "dymslam/capture/v4l2_camera.h"

#include <gtest/gtest.h>
#include <time.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture_test_util.h"
#include "dymslam/capture/zed_modes.h"

namespace dymslam {
namespace {

using capture_test::contains;
using capture_test::FakeCameraEnv;

double monoNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

CameraConfig vga(int fps = 30) {
  CameraConfig c;
  c.device = capture_test::kFakeDevice;
  c.width = 1344;
  c.height = 376;
  c.fps = fps;
  return c;
}

TEST(V4l2Camera, FakeIsPreloaded) { ASSERT_TRUE(fakeCameraPreloaded()) << "LD_PRELOAD of the fake camera failed"; }

TEST(V4l2Camera, StreamsFramesWithKernelTimestampsAndSequence) {
  FakeCameraEnv env({{"FAKE_V4L2_SEQUENCE", capture_test::corridorShort()}});
  auto cam = V4l2Camera::open(vga(60));
  ASSERT_TRUE(cam.ok()) << cam.message();
  EXPECT_EQ((*cam)->width(), 1344);
  EXPECT_EQ((*cam)->height(), 376);
  EXPECT_DOUBLE_EQ((*cam)->fps(), 60.0);
  EXPECT_GE((*cam)->bufferCount(), 2u);
  ASSERT_TRUE((*cam)->start().ok());
  std::vector<std::uint32_t> seq;
  std::vector<double> ts;
  cv::Mat first_left;
  const double t_start = monoNow();
  for (int i = 0; i < 200 && seq.size() < 6; ++i) {
    auto got = (*cam)->grab(
        [&](const RawFrame& f) {
          seq.push_back(f.sequence);
          ts.push_back(f.timestamp);
          EXPECT_TRUE(f.monotonic);
          EXPECT_EQ(f.stride, 1344u * 2);
          if (first_left.empty()) {
            cv::Mat yuyv(f.height, f.width, CV_8UC2, const_cast<std::uint8_t*>(f.data), f.stride);
            cv::Mat r;
            ASSERT_TRUE(yuyvSideBySideToBgr(yuyv, first_left, r).ok());
          }
        },
        500);
    ASSERT_TRUE(got.ok()) << got.message();
  }
  ASSERT_EQ(seq.size(), 6u);
  for (size_t i = 1; i < seq.size(); ++i) {
    EXPECT_EQ(seq[i], seq[i - 1] + 1);
    EXPECT_NEAR(ts[i] - ts[i - 1], 1.0 / 60, 1e-3);
  }
  // Kernel-like: CLOCK_MONOTONIC, in the past, recent.
  EXPECT_GT(ts[0], t_start - 0.01);
  EXPECT_LT(ts.back(), monoNow());
  // The served frame is the sequence frame `sequence` (YUYV round trip: a few grey levels).
  cv::Mat src = cv::imread(capture_test::corridorShort() + "/image_2/" + cv::format("%06u.jpg", seq[0]));
  ASSERT_FALSE(src.empty());
  cv::Mat diff;
  cv::absdiff(src, first_left, diff);
  EXPECT_LT(cv::mean(diff)[1], 3.0);
  const CameraCounters& c = (*cam)->counters();
  EXPECT_EQ(c.delivered, 6u);
  EXPECT_EQ(c.sequence_gaps, 0u);
  (*cam)->stop();
}

TEST(V4l2Camera, NegotiatesEachZedMode) {
  FakeCameraEnv env;
  for (ZedResolution r : {ZedResolution::kHD720, ZedResolution::kHD1080, ZedResolution::kHD2K}) {
    CameraConfig c = vga();
    c.width = zedFrameSize(r).width;
    c.height = zedFrameSize(r).height;
    c.fps = zedFrameRates(r).back();
    auto cam = V4l2Camera::open(c);
    ASSERT_TRUE(cam.ok()) << cam.message();
    EXPECT_EQ((*cam)->width(), c.width);
    EXPECT_EQ((*cam)->height(), c.height);
    EXPECT_DOUBLE_EQ((*cam)->fps(), c.fps);
  }
  // A rate the mode lacks: the driver picks the nearest one (warned, not fatal).
  auto odd = V4l2Camera::open(vga(45));
  ASSERT_TRUE(odd.ok()) << odd.message();
  EXPECT_TRUE((*odd)->fps() == 30 || (*odd)->fps() == 60) << (*odd)->fps();
}

TEST(V4l2Camera, RefusedFormatIsAClearError) {
  FakeCameraEnv env({{"FAKE_V4L2_FORMATS", "1344x376"}});
  CameraConfig c = vga();
  c.width = 2560;
  c.height = 720;
  auto cam = V4l2Camera::open(c);
  ASSERT_FALSE(cam.ok());
  EXPECT_TRUE(contains(cam.message(), "refused 2560x720 YUYV")) << cam.message();
  EXPECT_TRUE(contains(cam.message(), "chose 1344x376")) << cam.message();
  EXPECT_TRUE(contains(cam.message(), capture_test::kFakeDevice)) << cam.message();
}

TEST(V4l2Camera, MissingDeviceIsAClearError) {
  FakeCameraEnv env;
  CameraConfig c = vga();
  c.device = "/dev/video_does_not_exist";
  auto cam = V4l2Camera::open(c);
  ASSERT_FALSE(cam.ok());
  EXPECT_TRUE(contains(cam.message(), "no such device")) << cam.message();
  c.device = "/dev/null";
  auto not_v4l2 = V4l2Camera::open(c);
  ASSERT_FALSE(not_v4l2.ok());
  EXPECT_TRUE(contains(not_v4l2.message(), "not a V4L2 device")) << not_v4l2.message();
}

TEST(V4l2Camera, UnplugMidStreamEndsWithDisconnected) {
  FakeCameraEnv env({{"FAKE_V4L2_UNPLUG_AFTER", "3"}});
  auto cam = V4l2Camera::open(vga(100));
  ASSERT_TRUE(cam.ok()) << cam.message();
  ASSERT_TRUE((*cam)->start().ok());
  int frames = 0;
  Result<bool> got = true;
  for (int i = 0; i < 100; ++i) {
    got = (*cam)->grab([&](const RawFrame&) { ++frames; }, 300);
    if (!got.ok()) break;
  }
  EXPECT_EQ(frames, 3);
  ASSERT_FALSE(got.ok());
  EXPECT_TRUE((*cam)->disconnected());
  EXPECT_TRUE(contains(got.message(), "disconnected")) << got.message();
  EXPECT_TRUE(contains(got.message(), "ENODEV") || contains(got.message(), "POLLHUP")) << got.message();
  EXPECT_FALSE((*cam)->grab([](const RawFrame&) {}, 10).ok());  // stays an error
}

TEST(V4l2Camera, ErrorBuffersAreRequeuedAndTimeoutsReported) {
  FakeCameraEnv env({{"FAKE_V4L2_EIO_EVERY", "2"}, {"FAKE_V4L2_MAX_FRAMES", "6"}});
  auto cam = V4l2Camera::open(vga(100));
  ASSERT_TRUE(cam.ok()) << cam.message();
  ASSERT_TRUE((*cam)->start().ok());
  std::vector<std::uint32_t> seq;
  // (until the source has stalled after its 6 frames: on a loaded machine a grab can time out
  // before the frames are all served)
  for (int i = 0; i < 100 && (seq.size() < 3 || (*cam)->counters().timeouts == 0); ++i) {
    auto got = (*cam)->grab([&](const RawFrame& f) { seq.push_back(f.sequence); }, 100);
    ASSERT_TRUE(got.ok()) << got.message();
  }
  EXPECT_EQ(seq, (std::vector<std::uint32_t>{0, 2, 4}));  // frames 1, 3, 5 came back with an error
  EXPECT_EQ((*cam)->counters().error_frames, 3u);
  EXPECT_GT((*cam)->counters().timeouts, 0u);  // the source stalls after 6 frames
}

TEST(V4l2Camera, ListsDevicesAndFormats) {
  FakeCameraEnv env({{"FAKE_V4L2_FORMATS", "1344x376,2560x720"}});
  DeviceInfo info = probeDevice(capture_test::kFakeDevice);
  ASSERT_TRUE(info.error.empty()) << info.error;
  EXPECT_TRUE(info.capture);
  EXPECT_TRUE(info.streaming);
  ASSERT_EQ(info.formats.size(), 1u);
  EXPECT_EQ(info.formats[0].fourcc, kFourccYUYV);
  ASSERT_EQ(info.formats[0].sizes.size(), 2u);
  EXPECT_EQ(info.formats[0].sizes[1].width, 2560);
  EXPECT_EQ(info.formats[0].sizes[0].fps, (std::vector<double>{15, 30, 60, 100}));
  const std::string text = formatDeviceInfo(info);
  EXPECT_TRUE(contains(text, "1344x376 @ 15 30 60 100 fps")) << text;
  EXPECT_TRUE(contains(text, "[ZED hd720]")) << text;
  EXPECT_FALSE(probeDevice("/dev/video_does_not_exist").error.empty());
  // A directory with no video nodes lists nothing.
  capture_test::TempDir empty;
  EXPECT_TRUE(listDevices(empty.path()).empty());
}

}  // namespace
}  // namespace dymslam
