#include "dymslam/eval/object_metrics.h"

#include <filesystem>
#include <fstream>

#include "dymslam/eval/run_output.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dymslam/eval/camera_metrics.h"
#include "dymslam/eval/mask_metrics.h"
#include "dymslam/eval/object_association.h"

namespace dymslam {
namespace {

constexpr double kDeg = M_PI / 180.0;

SE3 pose(const Eigen::Vector3d& t, const Eigen::Vector3d& axis, double angle) {
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// A spinning, driving object.
std::vector<SE3> objectPath(int n) {
  std::vector<SE3> p;
  for (int i = 0; i < n; ++i)
    p.push_back(pose({0.5 * std::sin(0.2 * i), 0.1, 3.0 + 0.05 * i}, {0.1, 1, 0.2}, 3.0 * kDeg * i));
  return p;
}

const SE3 kX = pose({0.3, -0.2, 0.15}, {1, 1, 0}, 25 * kDeg);

TEST(ObjectMetrics, OffsetRecoveredExactly) {
  std::vector<ObjectPosePair> pairs;
  const auto gt = objectPath(30);
  for (int i = 0; i < 30; ++i) pairs.push_back({i, gt[i], gt[i] * kX});
  const SE3 X = solveObjectOffset(pairs);
  EXPECT_LT((X.matrix() - kX.matrix()).norm(), 1e-9);
  EXPECT_NEAR(rmse(objectPositionErrors(pairs, X)), 0.0, 1e-9);
  EXPECT_NEAR(rmse(objectRotationErrorsDeg(pairs, X)), 0.0, 1e-6);
  const ObjectMotionError m = objectMotionError(pairs, X);
  EXPECT_EQ(m.pairs, 29);
  EXPECT_NEAR(*m.trans_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(*m.rot_rmse_deg, 0.0, 1e-6);
}

TEST(ObjectMetrics, KnownNoiseGivesKnownRmse) {
  // est = gt * N_f * X with N_f a translation of +-d along the object's x
  // (alternating, zero mean over an even count): X is still exact and the
  // position error is d on every frame.
  const double d = 0.04;
  const auto gt = objectPath(40);
  std::vector<ObjectPosePair> pairs;
  for (int i = 0; i < 40; ++i) {
    SE3 N = SE3::Identity();
    N.translation() << (i % 2 ? d : -d), 0, 0;
    pairs.push_back({i, gt[i], gt[i] * N * kX});
  }
  const SE3 X = solveObjectOffset(pairs);
  EXPECT_LT((X.matrix() - kX.matrix()).norm(), 1e-9);
  EXPECT_NEAR(rmse(objectPositionErrors(pairs, X)), d, 1e-9);
  EXPECT_NEAR(rmse(objectRotationErrorsDeg(pairs, X)), 0.0, 1e-6);
}

TEST(ObjectMetrics, RotationNoiseGivesKnownRmse) {
  // est = gt * R_f * X, R_f = +-2 deg about the object's z: rotation error 2 deg.
  const auto gt = objectPath(20);
  std::vector<ObjectPosePair> pairs;
  for (int i = 0; i < 20; ++i)
    pairs.push_back({i, gt[i], gt[i] * pose({0, 0, 0}, {0, 0, 1}, (i % 2 ? 2 : -2) * kDeg) * kX});
  const SE3 X = solveObjectOffset(pairs);
  EXPECT_NEAR(rmse(objectRotationErrorsDeg(pairs, X)), 2.0, 1e-6);
}

TEST(ObjectMetrics, MotionErrorKnownPerStep) {
  // Object translating 0.1 m per frame along its own x; the estimate moves
  // 0.13 m: motion error 0.03 m per frame pair. Gaps in frames are skipped.
  std::vector<ObjectPosePair> pairs;
  SE3 g = pose({1, 0, 5}, {0, 1, 0}, 0.3), e = g * kX;
  const SE3 sg = pose({0.1, 0, 0}, {0, 0, 1}, 0), se = pose({0.13, 0, 0}, {0, 0, 1}, 0);
  for (int f = 0; f < 10; ++f) {
    pairs.push_back({f < 5 ? f : f + 1, g, e});
    g = g * sg;
    e = e * kX.inverse() * se * kX;  // the same motion seen in the estimated frame
  }
  const ObjectMotionError m = objectMotionError(pairs, kX);
  EXPECT_EQ(m.pairs, 8);  // 4 + 4: the pair across the frame gap is not used
  EXPECT_NEAR(*m.trans_rmse_m, 0.03, 1e-9);
  EXPECT_NEAR(*m.rot_rmse_deg, 0.0, 1e-6);
}

TEST(MaskMetrics, IoUIgnores255) {
  cv::Mat gt(4, 4, CV_8U, cv::Scalar(0)), est(4, 4, CV_16U, cv::Scalar(0));
  // GT object 1: 4 pixels in the top-left 2x2 block, plus a 255 band in column 2.
  gt(cv::Rect(0, 0, 2, 2)).setTo(1);
  gt(cv::Rect(2, 0, 1, 4)).setTo(255);
  // Estimate label 7: the 2x2 block shifted right by one (2 inside, 2 on the
  // 255 band, ignored) and one extra pixel at (3,3).
  est(cv::Rect(1, 0, 2, 2)).setTo(7);
  est.at<uint16_t>(3, 3) = 7;
  // Intersection = 2 (column 1), union = 4 (GT) + 1 (extra) = 5.
  EXPECT_NEAR(*maskIoU(gt, 1, est, 7), 2.0 / 5.0, 1e-12);
  EXPECT_FALSE(maskIoU(gt, 3, est, 9).has_value());  // both empty
  EXPECT_NEAR(*maskIoU(gt, 1, est, 9), 0.0, 1e-12);
  MaskOverlap ov;
  ov.add(gt, est);
  ov.add(gt, est);
  EXPECT_NEAR(ov.iou(1, 7), 2.0 / 5.0, 1e-12);
  EXPECT_EQ(ov.gt_area.at(1), 8);
  EXPECT_EQ(ov.est_area.at(7), 6);
}

TEST(Association, GreedyOneToOne) {
  const auto a = greedyAssign({{1, 5, 0.6}, {2, 5, 0.8}, {1, 6, 0.3}, {3, 6, 0.2}});
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.at(2), 5);
  EXPECT_EQ(a.at(1), 6);
  EXPECT_EQ(a.count(3), 0u);
}

TEST(Association, MaskCandidatesAndTrajectoryFallback) {
  cv::Mat gt(2, 4, CV_8U, cv::Scalar(0)), est(2, 4, CV_8U, cv::Scalar(0));
  gt(cv::Rect(0, 0, 2, 2)).setTo(1);
  gt(cv::Rect(2, 0, 2, 2)).setTo(2);
  est(cv::Rect(0, 0, 3, 2)).setTo(4);  // covers object 1 and half of object 2
  MaskOverlap ov;
  ov.add(gt, est);
  const auto a = greedyAssign(maskCandidates(ov, 0.05));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a.at(1), 4);  // IoU 4/6 beats 2/8

  ObjectTracks gtt;
  std::map<int, Trajectory> estt;
  for (int i = 0; i < 5; ++i) {
    ObjectObservation o;
    o.frame = i;
    o.t = 0.1 * i;
    o.T_world_object = pose({1.0, 0, 0.1 * i}, {0, 0, 1}, 0);
    gtt[1].push_back(o);
    o.T_world_object = pose({-1.0, 0, 0.1 * i}, {0, 0, 1}, 0);
    gtt[2].push_back(o);
    estt[9].push_back({0.1 * i, pose({-0.9, 0, 0.1 * i}, {0, 0, 1}, 0)});
    estt[3].push_back({0.1 * i, pose({50, 0, 0}, {0, 0, 1}, 0)});
  }
  const auto b = greedyAssign(trajectoryCandidates(gtt, estt, 0.01, 2.0));
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b.at(2), 9);
}

}  // namespace
}  // namespace dymslam

namespace dymslam {
namespace {

TEST(RunOutput, ObjectDirectoryIdsBeyondIntAreRejectedNotWrapped) {
  // ("4294967297" and "99999999999999999999" became 1 and -1)
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "run_output_ids";
  for (const char* name : {"4294967297", "99999999999999999999", "0", "x1", "2147483648"}) {
    fs::remove_all(dir);
    fs::create_directories(dir / "objects" / name);
    { std::ofstream(dir / "camera_tum.txt") << "0 0 0 0 0 0 0 1\n"; }
    Result<RunOutput> r = loadRunOutput(dir.string());
    EXPECT_FALSE(r.ok()) << name;
    if (!r.ok()) EXPECT_NE(r.message().find("object directory name"), std::string::npos) << r.message();
  }
  fs::remove_all(dir);
  fs::create_directories(dir / "objects" / "2147483647");
  { std::ofstream(dir / "camera_tum.txt") << "0 0 0 0 0 0 0 1\n"; }
  EXPECT_TRUE(loadRunOutput(dir.string()).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dymslam
