#include "dymslam/capture/zed_modes.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "capture_test_util.h"

namespace dymslam {
namespace {

using capture_test::contains;

TEST(ZedModes, FrameSizesAndRates) {
  EXPECT_EQ(zedFrameSize(ZedResolution::kVGA), cv::Size(1344, 376));
  EXPECT_EQ(zedFrameSize(ZedResolution::kHD720), cv::Size(2560, 720));
  EXPECT_EQ(zedFrameSize(ZedResolution::kHD1080), cv::Size(3840, 1080));
  EXPECT_EQ(zedFrameSize(ZedResolution::kHD2K), cv::Size(4416, 1242));
  EXPECT_EQ(zedFrameRates(ZedResolution::kVGA), (std::vector<int>{15, 30, 60, 100}));
  EXPECT_TRUE(checkZedMode(ZedResolution::kHD720, 60).ok());
  Status bad = checkZedMode(ZedResolution::kHD1080, 60);
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(contains(bad.message(), "15 30")) << bad.message();
  EXPECT_EQ(zedResolutionForFrame(4416, 1242), ZedResolution::kHD2K);
  EXPECT_FALSE(zedResolutionForFrame(672, 376).has_value());
  EXPECT_EQ(fourccToString(kFourccYUYV), "YUYV");
}

TEST(ZedModes, YuyvRoundTripAndSplit) {
  cv::Mat left(40, 64, CV_8UC3), right(40, 64, CV_8UC3);
  // Smooth colour ramps (4:2:2 chroma loses only little on them).
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 64; ++x) {
      left.at<cv::Vec3b>(y, x) = cv::Vec3b(40 + 2 * x, 60 + 3 * y, 120);
      right.at<cv::Vec3b>(y, x) = cv::Vec3b(200 - 2 * x, 90, 50 + 2 * y);
    }
  cv::Mat yuyv;
  ASSERT_TRUE(bgrToYuyvSideBySide(left, right, yuyv).ok());
  EXPECT_EQ(yuyv.size(), cv::Size(128, 40));
  // Through a strided view, as from a driver buffer with padding.
  cv::Mat padded(40, 136, CV_8UC2, cv::Scalar(0, 0));
  yuyv.copyTo(padded(cv::Rect(0, 0, 128, 40)));
  cv::Mat l2, r2;
  ASSERT_TRUE(yuyvSideBySideToBgr(padded(cv::Rect(0, 0, 128, 40)), l2, r2).ok());
  ASSERT_EQ(l2.size(), left.size());
  cv::Mat dl, dr;
  cv::absdiff(l2, left, dl);
  cv::absdiff(r2, right, dr);
  double maxl = 0, maxr = 0;
  cv::minMaxLoc(dl.reshape(1), nullptr, &maxl);
  cv::minMaxLoc(dr.reshape(1), nullptr, &maxr);
  EXPECT_LE(maxl, 6.0);
  EXPECT_LE(maxr, 6.0);
  // Left and right are not swapped.
  EXPECT_GT(cv::norm(l2, right, cv::NORM_L1), 10 * cv::norm(l2, left, cv::NORM_L1));

  cv::Mat odd(10, 130, CV_8UC2);
  EXPECT_FALSE(yuyvSideBySideToBgr(odd, l2, r2).ok());
}

TEST(ZedModes, RectifierFromEachCalibrationKind) {
  capture_test::TempDir dir;
  // KITTI calib.txt (rectified: identity rectifier).
  auto kitti = loadCaptureRectifier(capture_test::corridorShort() + "/calib.txt", ZedResolution::kVGA);
  ASSERT_TRUE(kitti.ok()) << kitti.message();
  EXPECT_TRUE(kitti->identity());
  EXPECT_EQ(kitti->inputSize(), cv::Size(672, 376));
  EXPECT_NEAR(kitti->rig().baseline, 0.12, 1e-9);
  // Settings YAML.
  auto yaml = loadCaptureRectifier(std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/dev_sequences.yaml",
                                   ZedResolution::kVGA);
  ASSERT_TRUE(yaml.ok()) << yaml.message();
  EXPECT_NEAR(yaml->rig().fx, 350.0, 1e-9);
  // ...at a size it is not for.
  auto wrong = loadCaptureRectifier(std::string(DYMSLAM_SOURCE_DIR) + "/third_party_configs/dev_sequences.yaml",
                                    ZedResolution::kHD720);
  ASSERT_FALSE(wrong.ok());
  EXPECT_TRUE(contains(wrong.message(), "672x376")) << wrong.message();
  EXPECT_TRUE(contains(wrong.message(), "1280x720")) << wrong.message();
  // ZED factory .conf (unrectified, distorted: a real rectification).
  const std::string conf = dir / "SN1234.conf";
  {
    std::ofstream f(conf);
    f << "[LEFT_CAM_HD]\nfx=700\nfy=700\ncx=640\ncy=360\nk1=-0.17\nk2=0.025\np1=0\np2=0\nk3=0\n"
         "[RIGHT_CAM_HD]\nfx=701\nfy=701\ncx=638\ncy=362\nk1=-0.17\nk2=0.025\np1=0\np2=0\nk3=0\n"
         "[STEREO]\nBaseline=120\nTY=0.2\nTZ=-0.3\nCV_HD=0.002\nRX_HD=0.001\nRZ_HD=-0.001\n";
  }
  auto zed = loadCaptureRectifier(conf, ZedResolution::kHD720);
  ASSERT_TRUE(zed.ok()) << zed.message();
  EXPECT_FALSE(zed->identity());
  EXPECT_EQ(zed->inputSize(), cv::Size(1280, 720));
  EXPECT_NEAR(zed->rig().baseline, 0.12, 0.002);
  auto missing_section = loadCaptureRectifier(conf, ZedResolution::kVGA);
  EXPECT_FALSE(missing_section.ok());
  auto unknown = loadCaptureRectifier(dir / "camera.ini", ZedResolution::kVGA);
  ASSERT_FALSE(unknown.ok());
  EXPECT_TRUE(contains(unknown.message(), "camera.ini")) << unknown.message();
}

}  // namespace
}  // namespace dymslam
