#include "dymslam/tracking/stereo_matcher.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "dymslam/tracking/features.h"
#include "common/dev_rig.h"

namespace dymslam {
namespace {

StereoRig rig() { return test::devRig(); }

// A smooth random texture sampled at (x + shift, y): a rectified pair of a
// fronto-parallel plane with disparity `shift` (left pixel u is at u - shift on the right).
cv::Mat texture(double shift, int w, int h) {
  cv::Mat base(h / 3 + 4, w / 3 + 8, CV_32F);
  cv::RNG rng(42);
  rng.fill(base, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(base, base, cv::Size(0, 0), 0.7);
  cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      mapx.at<float>(y, x) = static_cast<float>((x + shift) / 3.0);
      mapy.at<float>(y, x) = static_cast<float>(y / 3.0);
    }
  cv::Mat out;
  cv::remap(base, out, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  out.convertTo(out, CV_8U);
  return out;
}

TEST(StereoMatcher, RecoversKnownSubpixelDisparity) {
  const StereoRig r = rig();
  TrackerParams p;
  FeatureExtractor fe(p);
  for (double d : {6.0, 9.3, 14.6}) {
    const cv::Mat left = texture(0, r.width, r.height), right = texture(d, r.width, r.height);
    std::vector<cv::KeyPoint> kl, kr;
    cv::Mat dl, dr;
    fe.extract(left, &kl, &dl);
    fe.extract(right, &kr, &dr);
    ASSERT_GT(kl.size(), 300u);
    const std::vector<float> ur = matchStereo(left, right, kl, dl, kr, dr, r, p);
    ASSERT_EQ(ur.size(), kl.size());
    std::vector<double> err;
    int gross = 0;
    for (std::size_t i = 0; i < kl.size(); ++i) {
      if (ur[i] < 0) continue;
      const double e = std::abs((kl[i].pt.x - ur[i]) - d);
      err.push_back(e);
      if (e > 1.0) ++gross;
    }
    ASSERT_GT(err.size(), 0.5 * kl.size()) << "d=" << d;
    std::sort(err.begin(), err.end());
    EXPECT_LT(err[err.size() / 2], 0.1) << "median error, d=" << d;
    EXPECT_LT(err[err.size() * 9 / 10], 0.25) << "90th percentile error, d=" << d;
    EXPECT_LT(gross, 0.02 * err.size()) << "d=" << d;
  }
}

TEST(StereoMatcher, SadRefinementFindsShift) {
  const cv::Mat left = texture(0, 200, 100), right = texture(4.4, 200, 100);
  float ur = -1;
  // Guess off by one pixel: refinement searches around it.
  ASSERT_TRUE(refineDisparitySad(left, right, 100, 50, 97, 5, 4, &ur));
  EXPECT_NEAR(ur, 100 - 4.4, 0.15);
  // Patch outside the image: rejected, no crash.
  EXPECT_FALSE(refineDisparitySad(left, right, 2, 50, 0, 5, 4, &ur));
}

TEST(StereoMatcher, DepthRangeRejectsTooNearMatches) {
  const StereoRig r = rig();
  TrackerParams p;
  p.min_depth = 42.0 / 8.0;  // disparity at most 8 px
  FeatureExtractor fe(p);
  const cv::Mat left = texture(0, r.width, r.height), right = texture(12.0, r.width, r.height);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  fe.extract(left, &kl, &dl);
  fe.extract(right, &kr, &dr);
  const std::vector<float> ur = matchStereo(left, right, kl, dl, kr, dr, r, p);
  int near_matches = 0;
  for (std::size_t i = 0; i < ur.size(); ++i)
    if (ur[i] >= 0 && kl[i].pt.x - ur[i] > 10) ++near_matches;
  EXPECT_EQ(near_matches, 0);
}

TEST(Features, BlankImageGivesNoFeatures) {
  TrackerParams p;
  FeatureExtractor fe(p);
  std::vector<cv::KeyPoint> k;
  cv::Mat d;
  fe.extract(cv::Mat::zeros(376, 672, CV_8U), &k, &d);
  EXPECT_TRUE(k.empty());
  EXPECT_EQ(d.rows, 0);
  fe.extract(cv::Mat(), &k, &d);
  EXPECT_TRUE(k.empty());
}

TEST(Features, SpreadOverTheGrid) {
  TrackerParams p;
  FeatureExtractor fe(p);
  std::vector<cv::KeyPoint> k;
  cv::Mat d;
  fe.extract(texture(0, 672, 376), &k, &d);
  ASSERT_EQ(d.rows, static_cast<int>(k.size()));
  EXPECT_LE(static_cast<int>(k.size()), p.n_features + p.grid_cols * p.grid_rows);
  int quadrant[4] = {0, 0, 0, 0};
  for (const auto& kp : k) quadrant[(kp.pt.x > 336) + 2 * (kp.pt.y > 188)]++;
  for (int q : quadrant) EXPECT_GT(q, static_cast<int>(k.size()) / 6);
}

}  // namespace
}  // namespace dymslam
