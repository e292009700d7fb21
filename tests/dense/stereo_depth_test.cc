#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "dymslam/dense/stereo_depth.h"

namespace dymslam {
namespace {

cv::Mat texture(int w, int h, int seed) {
  cv::Mat t(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.2);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

// Shifts `src` left by d px (sub-pixel): out(x) = src(x + d).
cv::Mat shifted(const cv::Mat& src, double d) {
  cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, d, 0, 1, 0);
  cv::Mat out;
  cv::warpAffine(src, out, M, src.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  return out;
}

struct Pair {
  cv::Mat left, right, gt_disp;  // gt_disp CV_32F
  cv::Rect square;
};

// Background at disparity d_bg, a textured square at d_fg in front of it.
Pair makePair(double d_bg, double d_fg) {
  const int W = 320, H = 200;
  Pair p;
  const cv::Mat bg = texture(W + 80, H, 1);
  const cv::Mat fg = texture(W + 80, H, 2);
  p.left = bg(cv::Rect(0, 0, W, H)).clone();
  // right(x) = bg(x + d_bg): a left pixel x is seen at x - d_bg.
  p.right = shifted(bg, d_bg)(cv::Rect(0, 0, W, H)).clone();
  p.square = cv::Rect(160, 50, 90, 100);
  p.gt_disp = cv::Mat(H, W, CV_32F, cv::Scalar(d_bg));
  // Foreground square: left(x) = fg(x - x0) on the square; right(x - d_fg) = the same.
  const int di = static_cast<int>(d_fg);
  for (int y = p.square.y; y < p.square.br().y; ++y)
    for (int x = p.square.x; x < p.square.br().x; ++x) {
      const std::uint8_t v = fg.at<std::uint8_t>(y, x - p.square.x + 10);
      p.left.at<std::uint8_t>(y, x) = v;
      p.right.at<std::uint8_t>(y, x - di) = v;
      p.gt_disp.at<float>(y, x) = static_cast<float>(d_fg);
    }
  return p;
}

StereoRig rigFor(const cv::Mat& m) {
  StereoRig rig;
  rig.width = m.cols;
  rig.height = m.rows;
  rig.fx = rig.fy = 300;
  rig.cx = m.cols / 2.0;
  rig.cy = m.rows / 2.0;
  rig.baseline = 0.1;
  return rig;
}

TEST(StereoDepth, RecoversKnownDisparities) {
  const Pair p = makePair(12.25, 30);
  DenseParams params;
  params.num_disparities = 48;
  params.min_depth = 0.1;
  StereoDepth sd(rigFor(p.left), params);
  Result<DenseDepth> r = sd.compute(p.left, p.right);
  ASSERT_TRUE(r.ok()) << r.message();
  const cv::Mat& d = r->disparity;
  long valid_bg = 0, n_bg = 0, good_bg = 0, valid_fg = 0, n_fg = 0, good_fg = 0;
  double err_bg = 0;
  long occ = 0, occ_wrong = 0;
  for (int y = 10; y < d.rows - 10; ++y)
    for (int x = 50; x < d.cols - 10; ++x) {
      const float dv = d.at<float>(y, x);
      const bool in_sq = p.square.contains(cv::Point(x, y));
      // Background pixels left of the square hidden in the right image (occluded band).
      const bool occluded = !in_sq && y >= p.square.y && y < p.square.br().y && x >= p.square.x - 18 &&
                            x < p.square.x;
      if (occluded) {
        ++occ;
        if (dv > 0 && std::abs(dv - 12.25) > 1) ++occ_wrong;
        continue;
      }
      const bool near_edge = std::abs(x - p.square.x) < 4 || std::abs(x - p.square.br().x) < 4 ||
                             std::abs(y - p.square.y) < 4 || std::abs(y - p.square.br().y) < 4;
      if (near_edge) continue;
      if (in_sq) {
        ++n_fg;
        if (dv > 0) ++valid_fg, good_fg += std::abs(dv - 30) <= 1;
      } else {
        ++n_bg;
        if (dv > 0) {
          ++valid_bg;
          good_bg += std::abs(dv - 12.25) <= 1;
          err_bg += std::abs(dv - 12.25);
        }
      }
    }
  EXPECT_GT(double(valid_bg) / n_bg, 0.9);
  EXPECT_GT(double(valid_fg) / n_fg, 0.9);
  EXPECT_GT(double(good_bg) / valid_bg, 0.98);
  EXPECT_GT(double(good_fg) / valid_fg, 0.98);
  EXPECT_LT(err_bg / valid_bg, 0.3);  // sub-pixel
  EXPECT_LT(double(occ_wrong) / occ, 0.15) << occ_wrong << " of " << occ;
  // Depth = bf / d.
  const int y = 20, x = 100;
  ASSERT_GT(d.at<float>(y, x), 0);
  EXPECT_NEAR(r->depth.at<float>(y, x), 30.0 / d.at<float>(y, x), 1e-4);

  // The accuracy helper agrees (gt depth = bf / gt disparity).
  cv::Mat gt_depth = 30.0 / p.gt_disp;
  const DisparityAccuracy acc = disparityAccuracy(d, gt_depth, 30.0, 48);
  EXPECT_GT(acc.share1(), 0.95);
}

TEST(StereoDepth, LrCheckRejectsOccludedBand) {
  const Pair p = makePair(8, 28);
  DenseParams params;
  params.num_disparities = 48;
  params.min_depth = 0.1;
  params.speckle_window = 0;
  params.uniqueness_ratio = 0;
  auto wrongInBand = [&](bool lr) {
    params.lr_check = lr;
    StereoDepth sd(rigFor(p.left), params);
    Result<DenseDepth> r = sd.compute(p.left, p.right);
    EXPECT_TRUE(r.ok());
    long wrong = 0;
    for (int y = p.square.y + 3; y < p.square.br().y - 3; ++y)
      for (int x = p.square.x - 18; x < p.square.x - 2; ++x) {
        const float dv = r->disparity.at<float>(y, x);
        if (dv > 0 && std::abs(dv - 8) > 1) ++wrong;
      }
    return wrong;
  };
  const long without = wrongInBand(false), with = wrongInBand(true);
  EXPECT_LT(with, without);
  EXPECT_LT(with, 0.1 * 16 * 94);
  // The half-resolution check rejects the band too.
  params.lr_check_full = false;
  const long half = wrongInBand(true);
  EXPECT_LT(half, without);
  EXPECT_LT(half, 0.1 * 16 * 94);
}

TEST(StereoDepth, RejectsBadInput) {
  DenseParams params;
  StereoRig rig;
  rig.width = 100;
  rig.height = 50;
  StereoDepth sd(rig, params);
  EXPECT_FALSE(sd.compute(cv::Mat(), cv::Mat()).ok());
  EXPECT_FALSE(sd.compute(cv::Mat(50, 100, CV_8U), cv::Mat(50, 90, CV_8U)).ok());
  EXPECT_FALSE(sd.compute(cv::Mat(40, 100, CV_8U), cv::Mat(40, 100, CV_8U)).ok());
}

}  // namespace
}  // namespace dymslam
