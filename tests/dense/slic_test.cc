#include <gtest/gtest.h>

#include <set>

#include <opencv2/imgproc.hpp>

#include "dymslam/dense/slic.h"

namespace dymslam {
namespace {

// One colour everywhere (mild noise); a disc at 2 m in front of a plane at 4 m.
struct Scene {
  cv::Mat bgr, depth, inside;
};

Scene depthEdgeScene() {
  const int W = 320, H = 240;
  Scene s;
  s.bgr = cv::Mat(H, W, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::Mat noise(H, W, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 6);
  s.bgr += noise;
  s.depth = cv::Mat(H, W, CV_32F, cv::Scalar(4.0f));
  s.inside = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  cv::circle(s.inside, cv::Point(147, 113), 63, cv::Scalar(1), cv::FILLED);
  s.depth.setTo(2.0f, s.inside);
  return s;
}

// Superpixels that hold pixels on both sides of the depth edge.
int crossing(const Superpixels& sp, const cv::Mat& inside) {
  std::vector<int> in(sp.size(), 0), out(sp.size(), 0);
  for (int y = 0; y < inside.rows; ++y)
    for (int x = 0; x < inside.cols; ++x) {
      const int s = sp.labels.at<int>(y, x);
      (inside.at<std::uint8_t>(y, x) ? in : out)[s]++;
    }
  int n = 0;
  for (int s = 0; s < sp.size(); ++s) n += in[s] > 0 && out[s] > 0;
  return n;
}

TEST(Slic, DepthTermKeepsSuperpixelsOffTheDepthEdge) {
  const Scene s = depthEdgeScene();
  DenseParams p;
  p.slic_superpixels = 300;
  SlicDepth slic(p);
  Result<Superpixels> with = slic.compute(s.bgr, s.depth, true);
  ASSERT_TRUE(with.ok()) << with.message();
  Result<Superpixels> without = slic.compute(s.bgr, s.depth, false);
  ASSERT_TRUE(without.ok());
  EXPECT_EQ(crossing(*with, s.inside), 0);
  EXPECT_GT(crossing(*without, s.inside), 5);
}

TEST(Slic, LabelsAreCompactConnectedAndStatsConsistent) {
  const Scene s = depthEdgeScene();
  DenseParams p;
  p.slic_superpixels = 300;
  SlicDepth slic(p);
  Result<Superpixels> r = slic.compute(s.bgr, s.depth);
  ASSERT_TRUE(r.ok());
  const Superpixels& sp = *r;
  EXPECT_GT(sp.size(), 200);
  EXPECT_LT(sp.size(), 420);
  // Every id is used, every superpixel is one 4-connected component, counts add up.
  long total = 0;
  for (int k = 0; k < sp.size(); ++k) {
    EXPECT_GT(sp.sp[k].count, 0);
    total += sp.sp[k].count;
    cv::Mat m = (sp.labels == k);
    cv::Mat cc;
    EXPECT_EQ(cv::connectedComponents(m, cc, 4), 2) << "superpixel " << k;
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_EQ(total, long(s.bgr.total()));
  // Centroid and inverse depth of superpixel 0.
  const Superpixel& a = sp.sp[0];
  EXPECT_TRUE(std::abs(a.inv_depth - 0.25f) < 1e-4 || std::abs(a.inv_depth - 0.5f) < 1e-4);
  EXPECT_EQ(a.depth_count, a.count);
}

TEST(Slic, WorksWithoutDepthAndRejectsBadInput) {
  const Scene s = depthEdgeScene();
  DenseParams p;
  SlicDepth slic(p);
  Result<Superpixels> r = slic.compute(s.bgr, cv::Mat());
  ASSERT_TRUE(r.ok());
  for (const Superpixel& q : r->sp) EXPECT_EQ(q.inv_depth, 0.f);
  EXPECT_FALSE(slic.compute(cv::Mat(), cv::Mat()).ok());
  EXPECT_FALSE(slic.compute(s.bgr, cv::Mat(10, 10, CV_32F)).ok());
}

}  // namespace
}  // namespace dymslam
