// The generic engine: quantization, linkage, and multi-line / multi-plane problems.
#include <algorithm>
#include <map>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "dymslam/segmentation/geometric_models.h"
#include "dymslam/segmentation/multi_model.h"
#include "seg_test_util.h"

namespace dymslam {
namespace {

TEST(Quantize, HandWorkedColumn) {
  // rmin = 0, rmax = 10, theta = 200: q = floor(r * 20).
  const std::vector<double> r = {0.0, 0.04, 0.05, 0.09, 0.1, 0.15, 5.0, 10.0};
  const std::vector<int> q = quantizeResiduals(r, 200);
  EXPECT_EQ(q, (std::vector<int>{0, 0, 1, 1, 2, 3, 100, 200}));
  // lambda = 1 keeps q in {0, 1}: strength 2 for q = 0, 1 for q = 1, 0 otherwise.
  EXPECT_EQ(preferenceStrengths(r, 200, 1), (std::vector<int>{2, 2, 1, 1, 0, 0, 0, 0}));
  // lambda = 3 keeps q <= 3.
  EXPECT_EQ(preferenceStrengths(r, 200, 3), (std::vector<int>{4, 4, 3, 3, 2, 1, 0, 0}));
}

TEST(Quantize, OffsetMinimumAndCap) {
  // rmin = 1, rmax = 3, theta = 4: q = floor((r - 1) * 2).
  EXPECT_EQ(quantizeResiduals({1.0, 1.4, 1.5, 2.0, 3.0}, 4), (std::vector<int>{0, 0, 1, 2, 4}));
  // Cap at 2: r = 3 -> 2; range [1, 2], theta 4: q = floor((r - 1) * 4).
  EXPECT_EQ(quantizeResiduals({1.0, 1.4, 1.5, 2.0, 3.0}, 4, 2.0), (std::vector<int>{0, 1, 2, 4, 4}));
  // Constant column: everything q = 0 (every point prefers).
  EXPECT_EQ(preferenceStrengths({2.0, 2.0}, 200, 1), (std::vector<int>{2, 2}));
  EXPECT_TRUE(quantizeResiduals({}, 200).empty());
}

PreferenceSet set(int m, std::initializer_list<int> js) {
  PreferenceSet p(m);
  for (int j : js) p.set(j);
  return p;
}

TEST(Linkage, JaccardAndBitsets) {
  const PreferenceSet a = set(130, {0, 1, 2, 64, 129}), b = set(130, {1, 2, 129, 100});
  EXPECT_EQ(a.count(), 5);
  EXPECT_TRUE(a.test(129));
  EXPECT_FALSE(a.test(128));
  EXPECT_NEAR(jaccardDistance(a, b), 1.0 - 3.0 / 6.0, 1e-12);
  EXPECT_EQ(jaccardDistance(PreferenceSet(10), PreferenceSet(10)), 1.0);
  EXPECT_EQ(jaccardDistance(a, a), 0.0);
}

TEST(Linkage, TinyHandMadeMatrix) {
  // Hypotheses 0..5. Points 0-2 prefer {0,1,2}-ish, points 3-5 prefer {3,4,5}-ish, point 6
  // prefers nothing, point 7 only hypothesis 2 and 3 (bridges; joins neither once the
  // groups' intersections exclude it).
  std::vector<PreferenceSet> rows = {set(6, {0, 1, 2}), set(6, {0, 1, 2}), set(6, {0, 1}),
                                     set(6, {3, 4, 5}), set(6, {3, 4}),    set(6, {4, 5}),
                                     PreferenceSet(6),  set(6, {2, 3})};
  // Hand-worked: d(0,1)=0 -> {0,1} pref {0,1,2}; d({0,1},2)=1/3, d(3,4)=1/3 tie, d(4,5)=2/3.
  // Merge {0,1}+2 -> pref {0,1}; 3+4 -> pref {3,4}; then {3,4}+5 (d=2/3) -> pref {4};
  // point 7 {2,3} vs {0,1}: 1, vs {4}: 1 -> stays alone.
  const auto clusters = jLinkage(rows);
  ASSERT_EQ(clusters.size(), 4u);
  EXPECT_EQ(clusters[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(clusters[1], (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(clusters[2], (std::vector<int>{6}));
  EXPECT_EQ(clusters[3], (std::vector<int>{7}));
}

TEST(MultiModel, LinesWithOutliers) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.002);
  std::uniform_real_distribution<double> u01(0, 1);
  // Four lines in the unit square, 80 points each, plus 30 % outliers.
  const double lines[4][3] = {{0.2, 0.1, 0.9}, {0.1, 0.8, 0.9}, {0.9, 0.1, 0.1}, {0.2, 0.9, 0.8}};  // p0 -> p1
  std::vector<Eigen::Vector2d> pts;
  std::vector<int> gt;
  for (int l = 0; l < 4; ++l) {
    const Eigen::Vector2d a(lines[l][0], lines[l][1]);
    const Eigen::Vector2d b(lines[l][2], l == 0 ? 0.9 : l == 1 ? 0.2 : l == 2 ? 0.9 : 0.85);
    const Eigen::Vector2d n = Eigen::Vector2d(-(b - a).y(), (b - a).x()).normalized();
    for (int k = 0; k < 80; ++k) {
      pts.push_back(a + u01(rng) * (b - a) + noise(rng) * n);
      gt.push_back(l);
    }
  }
  const int n_out = static_cast<int>(0.3 * pts.size() / 0.7);
  for (int k = 0; k < n_out; ++k) {
    pts.push_back(Eigen::Vector2d(u01(rng), u01(rng)));
    gt.push_back(-1);
  }
  LineFamily2D fam(pts);
  MultiModelParams p;
  p.inlier_threshold = 0.007;  // 3.5 sigma
  p.residual_cap = 0.5;
  p.min_cluster_size = 25;  // a random line through the outliers collects ~10-20 points
  p.lambda = 2;
  const MultiModelResult res = fitMultipleModels(fam, p);
  EXPECT_EQ(res.models.size(), 4u);
  const double err = test::misclassification(gt, res.labels);
  EXPECT_LE(err, 0.05) << "misclassification " << err;
  int a = 0, b = 0;
  for (size_t i = 0; i < gt.size(); ++i) { a += gt[i] < 0 && res.labels[i] >= 0; b += gt[i] >= 0 && res.labels[i] < 0; }
  std::printf("outliers as inliers %d, inliers as outliers %d\n", a, b);
}

TEST(MultiModel, PlanesWithOutliers) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.005);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d normals[3] = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0.2).normalized(),
                                      Eigen::Vector3d(0.3, 1, 0).normalized()};
  const Eigen::Vector3d centres[3] = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.5, 0, 1), Eigen::Vector3d(0, 2.5, 0.5)};
  std::vector<Eigen::Vector3d> pts;
  std::vector<int> gt;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e1 = normals[k].unitOrthogonal(), e2 = normals[k].cross(e1);
    for (int i = 0; i < 120; ++i) {
      pts.push_back(centres[k] + u(rng) * e1 + u(rng) * e2 + noise(rng) * normals[k]);
      gt.push_back(k);
    }
  }
  for (int i = 0; i < 150; ++i) {
    pts.push_back(Eigen::Vector3d(u(rng) * 2 + 1, u(rng) * 2 + 1, u(rng) * 2));
    gt.push_back(-1);
  }
  PlaneFamily3D fam(pts);
  MultiModelParams p;
  p.inlier_threshold = 0.02;
  p.residual_cap = 1.0;
  p.min_cluster_size = 25;  // a random plane through the outliers collects a few points
  p.lambda = 2;
  const MultiModelResult res = fitMultipleModels(fam, p);
  EXPECT_EQ(res.models.size(), 3u);
  const double err = test::misclassification(gt, res.labels);
  EXPECT_LE(err, 0.05) << "misclassification " << err;
}

TEST(MultiModel, DeterministicForSeed) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 100; ++i) pts.push_back(Eigen::Vector2d(u01(rng), i < 50 ? 0.5 : u01(rng)));
  LineFamily2D fam(pts);
  MultiModelParams p;
  p.inlier_threshold = 0.01;
  const auto a = fitMultipleModels(fam, p), b = fitMultipleModels(fam, p);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_GE(a.models.size(), 1u);
}

}  // namespace
}  // namespace dymslam
