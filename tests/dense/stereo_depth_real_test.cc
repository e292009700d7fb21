// Dense stereo (StereoDepth, the settings the pipeline runs with) on a real pair with ground-truth
// disparity: KITTI 2015 frame 000046 (disp_occ_0, uint16 / 256, 0 = unknown). The bounds are
// those of the design's class of matcher, not the last run: KITTI's D1 measure (off by more than
// 3 px) at most 10 % of the pixels it gives a depth, about where SGM-class matchers stand on that
// benchmark, and a depth for at least half of the pixels with truth (the static map and the
// object models are built from it). Measured: density 0.95, 98.9 % within 3 px, 81.8 % within
// 1 px. Needs ../shared/data.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "common/shared_data.h"
#include "dymslam/dense/stereo_depth.h"

namespace dymslam {
namespace {

namespace fs = std::filesystem;

StereoRig rigFor(const cv::Mat& left, double fx, double baseline) {
  StereoRig rig;
  rig.fx = rig.fy = fx;
  rig.cx = (left.cols - 1) / 2.0;
  rig.cy = (left.rows - 1) / 2.0;
  rig.width = left.cols;
  rig.height = left.rows;
  rig.baseline = baseline;
  return rig;
}

// Disparity truth (px, 0 = none) as the depth disparityAccuracy takes (bf / d).
cv::Mat depthFromDisparity(const cv::Mat& d, double bf) {
  cv::Mat z(d.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const float v = d.at<float>(y, x);
      if (v > 0 && std::isfinite(v)) z.at<float>(y, x) = static_cast<float>(bf / v);
    }
  return z;
}

void report(const char* name, const DisparityAccuracy& a) {
  std::printf("%s: %ld px with truth in range, density %.3f, within 1 px %.3f, within 3 px %.3f\n", name, a.gt_pixels,
              a.density(), a.share1(), a.share3());
}

TEST(StereoDepthReal, Kitti2015PairAgainstItsGroundTruth) {
  const std::string dir = std::string(DYMSLAM_SHARED_DATA) + "/real/kitti2015_000046";
  DYMSLAM_SKIP_WITHOUT_DATA(!fs::exists(dir + "/disp_occ_0/000046_10.png"), "no " << dir);
  const cv::Mat left = cv::imread(dir + "/image_2/000046_10.png", cv::IMREAD_COLOR);
  const cv::Mat right = cv::imread(dir + "/image_3/000046_10.png", cv::IMREAD_COLOR);
  const cv::Mat gt16 = cv::imread(dir + "/disp_occ_0/000046_10.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left.empty() || right.empty() || gt16.empty());
  ASSERT_EQ(gt16.type(), CV_16UC1);
  cv::Mat gt;
  gt16.convertTo(gt, CV_32F, 1.0 / 256);
  const StereoRig rig = rigFor(left, 721.5, 0.54);  // the KITTI colour cameras
  DenseParams params;
  params.max_depth = 80;
  StereoDepth sd(rig, params);
  const Result<DenseDepth> d = sd.compute(left, right);
  ASSERT_TRUE(d.ok()) << d.message();
  const DisparityAccuracy a = disparityAccuracy(d->disparity, depthFromDisparity(gt, rig.bf()), rig.bf(),
                                                params.num_disparities);
  report("KITTI 2015 000046", a);
  ASSERT_GT(a.gt_pixels, 20000);
  EXPECT_GE(a.density(), 0.5);
  EXPECT_GE(a.share3(), 0.9);
}

}  // namespace
}  // namespace dymslam
