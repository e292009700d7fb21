#include "dymslam/tracking/stereo_matcher.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "dymslam/tracking/features.h"
#include "dymslam/tracking/tracker.h"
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

// The tracker's features of both images and their stereo matches.
struct PairMatch {
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  std::vector<float> ur;
};

PairMatch extractAndMatch(const cv::Mat& left, const cv::Mat& right, const StereoRig& r, const TrackerParams& p,
                          std::vector<char>* direct = nullptr) {
  PairMatch m;
  FeatureExtractor fe(p);
  fe.extract(left, &m.kl, &m.dl);
  fe.extract(right, &m.kr, &m.dr);
  m.ur = matchStereo(left, right, m.kl, m.dl, m.kr, m.dr, r, p, direct);
  return m;
}

TEST(StereoMatcher, RecoversKnownSubpixelDisparity) {
  const StereoRig r = rig();
  TrackerParams p;
  for (double d : {6.0, 9.3, 14.6}) {
    const cv::Mat left = texture(0, r.width, r.height), right = texture(d, r.width, r.height);
    const PairMatch m = extractAndMatch(left, right, r, p);
    const std::vector<cv::KeyPoint>& kl = m.kl;
    const std::vector<float>& ur = m.ur;
    ASSERT_GT(kl.size(), 300u);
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
  const cv::Mat left = texture(0, r.width, r.height), right = texture(12.0, r.width, r.height);
  const PairMatch m = extractAndMatch(left, right, r, p);
  const std::vector<cv::KeyPoint>& kl = m.kl;
  const std::vector<float>& ur = m.ur;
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

TEST(Features, FocusBoxGetsOneMoreCornerPerCell) {
  TrackerParams p;
  p.focus_cell_px = 10;
  FeatureExtractor fe(p);
  const cv::Mat img = texture(0, 672, 376);
  std::vector<cv::KeyPoint> base, focused;
  cv::Mat d0, d1;
  fe.extract(img, &base, &d0);
  const cv::Rect box(300, 150, 60, 40);  // 6 x 4 cells
  fe.extract(img, &focused, &d1, {box});
  ASSERT_EQ(d1.rows, static_cast<int>(focused.size()));
  auto inside = [&](const std::vector<cv::KeyPoint>& k) {
    int n = 0;
    for (const auto& kp : k) n += box.contains(cv::Point(static_cast<int>(kp.pt.x), static_cast<int>(kp.pt.y)));
    return n;
  };
  const int added = static_cast<int>(focused.size() - base.size());
  EXPECT_GT(added, 12);      // the texture has spare corners in most cells
  EXPECT_LE(added, 6 * 4);   // at most one per cell
  EXPECT_EQ(inside(focused) - inside(base), added);  // all of them in the box
  // the grid's corners are all still there, and none is taken twice
  std::set<std::pair<float, float>> seen;
  for (const auto& kp : focused) EXPECT_TRUE(seen.insert({kp.pt.x, kp.pt.y}).second);
  for (const auto& kp : base) EXPECT_TRUE(seen.count({kp.pt.x, kp.pt.y}));
  // off: the box changes nothing
  TrackerParams off;
  std::vector<cv::KeyPoint> k;
  FeatureExtractor(off).extract(img, &k, &d1, {box});
  EXPECT_EQ(k.size(), base.size());
}

// The tracker on a textured plane at disparity 9 whose image moves 0.35 px left per frame:
// each track's image motion (current - previous position), per frame.
std::vector<double> trackMotions(const TrackerParams& p) {
  const StereoRig r = rig();
  Tracker tracker(r, p);
  std::vector<double> du;
  for (int k = 0; k < 4; ++k) {
    StereoFrame f;
    f.index = k;
    f.timestamp = k / 15.0;
    cv::cvtColor(texture(0.35 * k, r.width, r.height), f.left, cv::COLOR_GRAY2BGR);
    cv::cvtColor(texture(0.35 * k + 9.0, r.width, r.height), f.right, cv::COLOR_GRAY2BGR);
    const TrackedFrame t = tracker.track(f);
    if (k == 0) continue;
    for (const Feature& ft : t.features)
      if (ft.has_prev) du.push_back(ft.kp.pt.x - ft.uv_prev.x);
  }
  return du;
}

double medianAbsError(std::vector<double> v, double truth) {
  for (double& x : v) x = std::abs(x - truth);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(Tracker, TracksFollowSubpixelMotionWithKlt) {
  TrackerParams off, on;
  on.temporal_klt_half_window = 4;
  const std::vector<double> d_off = trackMotions(off), d_on = trackMotions(on);
  ASSERT_GT(d_off.size(), 500u);
  ASSERT_GT(d_on.size(), 500u);
  // detected corners move by whole pixels (0 or -1); aligned tracks by the true -0.35
  EXPECT_GT(medianAbsError(d_off, -0.35), 0.3);
  EXPECT_LT(medianAbsError(d_on, -0.35), 0.05);
}

TEST(StereoMatcher, SubpixelKeypointKeepsItsDisparity) {
  // The patches are compared on the pixel grid; a keypoint off the grid (sub-pixel corner)
  // must get the disparity of its pixel, not one biased by its offset.
  const StereoRig r = rig();
  TrackerParams p;
  const double d = 9.3;
  const cv::Mat left = texture(0, r.width, r.height), right = texture(d, r.width, r.height);
  PairMatch m;
  FeatureExtractor fe(p);
  fe.extract(left, &m.kl, &m.dl);
  fe.extract(right, &m.kr, &m.dr);
  for (std::size_t i = 0; i < m.kl.size(); ++i) m.kl[i].pt.x += i % 2 ? 0.3f : -0.3f;
  m.ur = matchStereo(left, right, m.kl, m.dl, m.kr, m.dr, r, p);
  std::vector<double> err;
  for (std::size_t i = 0; i < m.kl.size(); ++i)
    if (m.ur[i] >= 0) err.push_back(std::abs((m.kl[i].pt.x - m.ur[i]) - d));
  ASSERT_GT(err.size(), 0.5 * m.kl.size());
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.1);
}

}  // namespace
}  // namespace dymslam

namespace dymslam {
namespace {

TEST(StereoMatcher, DirectSearchRecoversKnownDisparity) {
  for (double d : {5.3, 12.6, 30.25}) {
    const cv::Mat left = texture(0, 320, 120), right = texture(d, 320, 120);
    std::vector<double> err;
    for (int u = 80; u < 300; u += 7)
      for (int v = 20; v < 100; v += 9) {
        float ur = -1;
        if (searchDisparitySad(left, right, u, v, 1, 60, 5, 0.7, &ur)) err.push_back(std::abs((u - ur) - d));
      }
    ASSERT_GT(err.size(), 200u) << "d=" << d;
    std::sort(err.begin(), err.end());
    EXPECT_LT(err[err.size() / 2], 0.1) << "median error, d=" << d;
    EXPECT_LT(err[err.size() * 95 / 100], 0.3) << "95th percentile error, d=" << d;
  }
}

TEST(StereoMatcher, DirectSearchRejectsAmbiguousAndOutOfRangeMatches) {
  // Vertical stripes with a period of 8 px: every 8 px of disparity fits as well.
  cv::Mat stripes(60, 200, CV_8U);
  for (int x = 0; x < stripes.cols; ++x) stripes.col(x).setTo(x % 8 < 4 ? 40 : 200);
  float ur = -1;
  EXPECT_FALSE(searchDisparitySad(stripes, stripes, 120, 30, 1, 40, 5, 0.7, &ur));
  // The true disparity outside the searched range, or the window outside the image.
  const cv::Mat left = texture(0, 320, 120), right = texture(20, 320, 120);
  EXPECT_FALSE(searchDisparitySad(left, right, 150, 60, 30, 60, 5, 0.7, &ur) && std::abs((150 - ur) - 20) < 1);
  EXPECT_FALSE(searchDisparitySad(left, right, 3, 60, 1, 60, 5, 0.7, &ur));
}

TEST(StereoMatcher, FeaturesWithoutDescriptorMatchGetTheDirectSearch) {
  const StereoRig r = rig();
  TrackerParams p;
  p.stereo_max_hamming = -1;  // no descriptor match passes: only the direct search remains
  const cv::Mat left = texture(0, r.width, r.height), right = texture(9.3, r.width, r.height);
  std::vector<char> direct;
  const PairMatch m = extractAndMatch(left, right, r, p, &direct);
  const std::vector<cv::KeyPoint>& kl = m.kl;
  const std::vector<float>& ur = m.ur;
  int n = 0, good = 0;
  for (std::size_t i = 0; i < kl.size(); ++i) {
    if (ur[i] < 0) continue;
    EXPECT_TRUE(direct[i]);
    ++n;
    good += std::abs((kl[i].pt.x - ur[i]) - 9.3) < 0.3;
  }
  EXPECT_GT(n, static_cast<int>(kl.size() / 2));
  EXPECT_GT(good, 0.95 * n);
  p.stereo_search_uniqueness = 0;  // direct search off: nothing
  const std::vector<float> none = matchStereo(left, right, kl, m.dl, m.kr, m.dr, r, p, &direct);
  EXPECT_TRUE(std::all_of(none.begin(), none.end(), [](float u) { return u < 0; }));
}

}  // namespace
}  // namespace dymslam
