// Direct alignment helpers (tracking/direct_alignment.h): the local disparity of a region, and
// the photometric cost of a motion.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "dymslam/tracking/direct_alignment.h"

namespace dymslam {
namespace {

// A textured background 4 px apart in the two images, a textured box (x 120-199, y 40-99)
// 9 px apart in front of it.
struct Pair {
  cv::Mat left, right;
  Pair() {
    cv::Mat bg(160, 320, CV_8U), box(160, 320, CV_8U);
    cv::RNG rng(5);
    rng.fill(bg, cv::RNG::UNIFORM, 0, 255);
    rng.fill(box, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(bg, bg, cv::Size(5, 5), 1.0);
    cv::GaussianBlur(box, box, cv::Size(5, 5), 1.0);
    left = bg.clone();
    box(cv::Rect(120, 40, 80, 60)).copyTo(left(cv::Rect(120, 40, 80, 60)));
    right = cv::Mat(160, 320, CV_8U);
    for (int y = 0; y < 160; ++y)
      for (int x = 0; x < 320; ++x) {
        // right(x) = left(x + d): the right pixel x sees what the left one sees at x + d
        const bool on_box = y >= 40 && y < 100 && x + 9 >= 120 && x + 9 < 200;
        right.at<std::uint8_t>(y, x) = on_box ? box.at<std::uint8_t>(y, x + 9) : bg.at<std::uint8_t>(y, std::min(319, x + 4));
      }
  }
};

TEST(RegionDisparity, FindsTheBoxAndTheBackgroundInTheRegionOnly) {
  const Pair p;
  const cv::Rect region(110, 30, 100, 80);
  const cv::Mat d = regionDisparity(p.left, p.right, region, 1.0, 15.0, 5);
  ASSERT_EQ(d.size(), region.size());
  ASSERT_EQ(d.type(), CV_32F);
  int box = 0, box_ok = 0, bg = 0, bg_ok = 0;
  for (int y = 0; y < region.height; ++y)
    for (int x = 0; x < region.width; ++x) {
      const int u = x + region.x, v = y + region.y;
      const float dv = d.at<float>(y, x);
      const bool inside = u >= 125 && u < 195 && v >= 45 && v < 95, outside = u < 115 || u >= 205 || v < 35 || v >= 105;
      if (inside) {
        ++box;
        box_ok += std::abs(dv - 9.0f) <= 0.5f;
      } else if (outside && dv > 0) {
        ++bg;
        bg_ok += std::abs(dv - 4.0f) <= 0.5f;
      }
    }
  EXPECT_GT(box_ok, 0.9 * box);
  EXPECT_GT(bg, 100);
  EXPECT_GT(bg_ok, 0.9 * bg);
}

TEST(RegionDisparity, ValuesStayInTheRange) {
  // (a background 4 px apart searched from 6 px on finds wrong matches, but none out of range)
  const Pair p;
  const cv::Mat d = regionDisparity(p.left, p.right, cv::Rect(110, 30, 100, 80), 6.0, 15.0, 5);
  int box_ok = 0, out_of_range = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const float dv = d.at<float>(y, x);
      out_of_range += dv != 0 && (dv < 6.0f || dv > 15.0f);
      box_ok += x + 110 >= 125 && x + 110 < 195 && y + 30 >= 45 && y + 30 < 95 && std::abs(dv - 9.0f) <= 0.5f;
    }
  EXPECT_EQ(out_of_range, 0);
  EXPECT_GT(box_ok, 0.9 * 70 * 50);
}

TEST(RegionDisparity, ARangeBeyondTheImageGivesNoDisparityAndNoThrow) {
  // a range from a bad depth (1 mm: 42000 px), a range past the region's left end, and one
  // that is not finite: no matches, and the matcher's buffers are not sized from them
  const Pair p;
  const cv::Rect region(110, 30, 100, 80);
  for (const auto& [lo, hi] : {std::pair<double, double>{1.0, 42000.0}, {400.0, 420.0}, {std::nan(""), 15.0}, {2.0, 1e300}}) {
    cv::Mat d;
    ASSERT_NO_THROW(d = regionDisparity(p.left, p.right, region, lo, hi, 5)) << lo << " " << hi;
    ASSERT_EQ(d.size(), region.size());
    if (lo >= 400 || std::isnan(lo)) {
      EXPECT_EQ(cv::countNonZero(d), 0) << lo;
    }
  }
  // a region partly outside the image: cut to it
  EXPECT_EQ(regionDisparity(p.left, p.right, cv::Rect(p.left.cols - 20, 30, 100, 80), 1.0, 15.0, 5).cols, 20);
}

// A fronto-parallel textured plane at 2 m shifted by a known camera-frame translation between
// the frames: the cost is lowest at the true motion, higher at the start or at another motion,
// and 0 with nothing landed.
TEST(PhotometricCost, IsLowestAtTheTrueMotion) {
  StereoRig rig;
  rig.fx = rig.fy = 300;
  rig.cx = 159.5;
  rig.cy = 79.5;
  rig.width = 320;
  rig.height = 160;
  rig.baseline = 0.12;
  cv::Mat tex(160, 320, CV_8U);
  cv::RNG rng(9);
  rng.fill(tex, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(tex, tex, cv::Size(7, 7), 1.5);
  cv::Mat cur, prev;
  tex.convertTo(cur, CV_32F);
  // prev(u) = cur(u - 6): the plane moved 6 px (4 cm at 2 m) to the right since prev
  prev = cv::Mat(cur.size(), CV_32F, cv::Scalar(0));
  cur(cv::Rect(0, 0, 314, 160)).copyTo(prev(cv::Rect(6, 0, 314, 160)));
  const cv::Mat depth(cur.size(), CV_32F, cv::Scalar(2.0f));
  cv::Mat mask(cur.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(40, 30, 240, 100)).setTo(255);
  SE3 truth = SE3::Identity();
  truth.translation() = Eigen::Vector3d(0.04, 0, 0);  // current camera frame -> previous, with the plane
  SE3 other = SE3::Identity();
  other.translation() = Eigen::Vector3d(-0.02, 0, 0);
  int n_truth = 0, n_id = 0, n_other = 0;
  const double c_truth = photometricCost(cur, depth, prev, rig, mask, truth, 2, &n_truth);
  const double c_id = photometricCost(cur, depth, prev, rig, mask, SE3::Identity(), 2, &n_id);
  const double c_other = photometricCost(cur, depth, prev, rig, mask, other, 2, &n_other);
  EXPECT_EQ(n_truth, 120 * 50);
  EXPECT_LT(c_truth, 0.5);
  EXPECT_GT(c_id, 5.0);
  EXPECT_GT(c_other, 5.0);
  // refineMotionPhotometric from 1.5 px off goes to it; from the identity (6 px, beyond its
  // max_shift_px) it keeps the start
  SE3 near = SE3::Identity();
  near.translation() = Eigen::Vector3d(0.03, 0, 0);
  const SE3 refined = refineMotionPhotometric(cur, depth, prev, rig, mask, near);
  EXPECT_NEAR(refined.translation().x(), 0.04, 0.002);
  int n = 0;
  EXPECT_LT(photometricCost(cur, depth, prev, rig, mask, refined, 2, &n), photometricCost(cur, depth, prev, rig, mask, near, 2, &n));
  EXPECT_TRUE(refineMotionPhotometric(cur, depth, prev, rig, mask, SE3::Identity()).isApprox(SE3::Identity()));
  // nothing lands (everything behind the camera), wrong types: 0 and none landed
  SE3 behind = SE3::Identity();
  behind.translation() = Eigen::Vector3d(0, 0, -5);
  EXPECT_EQ(photometricCost(cur, depth, prev, rig, mask, behind, 2, &n), 0.0);
  EXPECT_EQ(n, 0);
  EXPECT_EQ(photometricCost(tex, depth, prev, rig, mask, truth, 2, &n), 0.0);
  EXPECT_EQ(n, 0);
}

}  // namespace
}  // namespace dymslam
