#include "dymslam/eval/camera_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dymslam/eval/association.h"
#include "dymslam/eval/evaluate.h"

namespace dymslam {
namespace {

constexpr double kDeg = M_PI / 180.0;

SE3 pose(const Eigen::Vector3d& t, double yaw = 0, double pitch = 0) {
  SE3 T = SE3::Identity();
  T.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() = t;
  return T;
}

// A curved, non-planar camera path (camera looking along its z).
std::vector<SE3> curvedPath(int n) {
  std::vector<SE3> p;
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * i;
    p.push_back(pose({2.0 * std::sin(s), 0.3 * std::sin(2 * s), 3.0 * s}, 0.5 * s, 0.1 * std::cos(s)));
  }
  return p;
}

TEST(Association, NearestWithinToleranceOneToOne) {
  const std::vector<double> gt = {0.0, 0.1, 0.2, 0.3, 0.4};
  const std::vector<double> est = {0.0004, 0.1, 0.1003, 0.26, 0.4001};
  EXPECT_NEAR(defaultTimeTolerance(gt), 0.05, 1e-12);
  const auto m = associateByTime(est, gt, 0.001);
  ASSERT_EQ(m.size(), 3u);  // 0.26 is too far; 0.1 wins over 0.1003
  EXPECT_EQ(m[0].est, 0);
  EXPECT_EQ(m[0].gt, 0);
  EXPECT_EQ(m[1].est, 1);
  EXPECT_EQ(m[1].gt, 1);
  EXPECT_EQ(m[2].est, 4);
  EXPECT_EQ(m[2].gt, 4);
  EXPECT_EQ(defaultTimeTolerance({1.0}), 1e-3);
}

TEST(CameraMetrics, ConstantShiftGivesUnalignedAteOnly) {
  const auto gt = curvedPath(50);
  std::vector<SE3> est;
  for (const auto& T : gt) {
    SE3 E = T;
    E.translation() += Eigen::Vector3d(0.1, 0, 0);  // world shift
    est.push_back(E);
  }
  EXPECT_NEAR(rmse(translationErrors(gt, est)), 0.1, 1e-12);
  const SE3 S = alignSE3(gt, est);
  EXPECT_NEAR(rmse(translationErrors(gt, est, S)), 0.0, 1e-9);
  EXPECT_NEAR(rmse(rotationErrorsDeg(gt, est, S)), 0.0, 1e-6);
  EXPECT_NEAR(*sim3Scale(gt, est), 1.0, 1e-9);
  const RelativeError rpe = relativePoseError(gt, est);
  EXPECT_NEAR(*rpe.trans_rmse_m, 0.0, 1e-12);
}

TEST(CameraMetrics, OneDegreeRotationPerturbation) {
  const auto gt = curvedPath(40);
  std::vector<SE3> est;
  const Eigen::Matrix3d dR =
      Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (const auto& T : gt) {
    SE3 E = T;
    E.linear() = T.linear() * dR;
    est.push_back(E);
  }
  EXPECT_NEAR(rmse(rotationErrorsDeg(gt, est)), 1.0, 1e-9);
  const SE3 S = alignSE3(gt, est);  // positions identical: S = identity
  EXPECT_NEAR(rmse(rotationErrorsDeg(gt, est, S)), 1.0, 1e-6);
  EXPECT_NEAR(rmse(translationErrors(gt, est, S)), 0.0, 1e-9);
}

TEST(CameraMetrics, WorldRotationIsRemovedByAlignment) {
  const auto gt = curvedPath(40);
  const SE3 W = pose({1, -2, 0.5}, 0.3, -0.2);
  std::vector<SE3> est;
  for (const auto& T : gt) est.push_back(W * T);
  const SE3 S = alignSE3(gt, est);
  EXPECT_NEAR(rmse(translationErrors(gt, est, S)), 0.0, 1e-9);
  EXPECT_NEAR(rmse(rotationErrorsDeg(gt, est, S)), 0.0, 1e-6);
  EXPECT_GT(rmse(translationErrors(gt, est)), 0.5);
}

TEST(CameraMetrics, StraightLinePathLengthAndDegenerateAlignment) {
  std::vector<SE3> gt, est;
  for (int i = 0; i <= 20; ++i) {
    gt.push_back(pose({0, 0, 0.25 * i}));
    est.push_back(pose({0.05, 0, 0.25 * i}));
  }
  EXPECT_NEAR(pathLength(gt), 5.0, 1e-12);
  const SE3 S = alignSE3(gt, est);  // collinear: rotation from orientations
  EXPECT_NEAR(rmse(translationErrors(gt, est, S)), 0.0, 1e-12);
  EXPECT_NEAR(rmse(rotationErrorsDeg(gt, est, S)), 0.0, 1e-9);
  EXPECT_NEAR(rmse(translationErrors(gt, est)), 0.05, 1e-12);
}

TEST(CameraMetrics, RpeWithKnownPerStepError) {
  // GT steps 0.1 m along z; the estimate steps 0.12 m and turns 0.5 deg per step
  // about its own y axis in addition: every relative motion is off by the same
  // transform, so the RMSE equals the per-step error.
  std::vector<SE3> gt, est;
  SE3 g = SE3::Identity(), e = SE3::Identity();
  const SE3 step_g = pose({0, 0, 0.1});
  const SE3 step_e = pose({0, 0, 0.12}, 0.5 * kDeg);
  for (int i = 0; i < 30; ++i) {
    gt.push_back(g);
    est.push_back(e);
    g = g * step_g;
    e = e * step_e;
  }
  const SE3 E = step_g.inverse() * step_e;
  const RelativeError r = relativePoseError(gt, est);
  EXPECT_EQ(r.pairs, 29);
  EXPECT_NEAR(*r.trans_rmse_m, E.translation().norm(), 1e-12);
  EXPECT_NEAR(*r.trans_rmse_m, 0.02, 1e-12);
  EXPECT_NEAR(*r.rot_rmse_deg, 0.5, 1e-9);
}

TEST(KittiMetrics, ScaleErrorOn300mPath) {
  // 301 poses 1 m apart (300 m), the estimate 2% too long.
  std::vector<SE3> gt, est;
  for (int i = 0; i <= 300; ++i) {
    gt.push_back(pose({0, 0, 1.0 * i}));
    est.push_back(pose({0, 0, 1.02 * i}));
  }
  const KittiRelativeError k = kittiRelativeError(gt, est);
  ASSERT_TRUE(k.t_rel_percent.has_value());
  // As in the devkit, a segment ends at the first pose more than `len` beyond
  // its start (here len + 1 poses on), and the error is divided by len:
  // 100 m segments start at frames 0..190 (step 10): 20, each 2% * 101/100;
  // 200 m segments start at 0..90: 10, each 2% * 201/200.
  EXPECT_EQ(k.segments, 30);
  EXPECT_NEAR(*k.t_rel_percent, (20 * 2.0 * 1.01 + 10 * 2.0 * 1.005) / 30, 1e-9);
  EXPECT_NEAR(*k.r_rel_deg_per_100m, 0.0, 1e-9);
  std::vector<SE3> short_gt(gt.begin(), gt.begin() + 50), short_est(est.begin(), est.begin() + 50);
  EXPECT_FALSE(kittiRelativeError(short_gt, short_est).t_rel_percent.has_value());
}

TEST(KittiMetrics, RotationDrift) {
  // 0.01 deg of extra yaw per metre: a segment of nominal length L spans L + 1
  // poses, so its error is 0.01 (L + 1) deg / L; 100 m segments start at
  // 0..140 (15), 200 m at 0..40 (5).
  std::vector<SE3> gt, est;
  SE3 e = SE3::Identity();
  for (int i = 0; i <= 250; ++i) {
    gt.push_back(pose({0, 0, 1.0 * i}));
    est.push_back(e);
    e = e * pose({0, 0, 1.0}, 0.01 * kDeg);
  }
  const KittiRelativeError k = kittiRelativeError(gt, est);
  ASSERT_TRUE(k.r_rel_deg_per_100m.has_value());
  EXPECT_EQ(k.segments, 20);
  EXPECT_NEAR(*k.r_rel_deg_per_100m, (15 * 1.01 + 5 * 1.005) / 20, 1e-6);
}

TEST(EvaluateCamera, MissingFramesAndPercent) {
  Trajectory gt, est;
  for (int i = 0; i < 11; ++i) {
    gt.push_back({0.1 * i, pose({0, 0, 0.1 * i})});
    if (i != 5) est.push_back({0.1 * i + 1e-4, pose({0, 0, 0.1 * i})});
  }
  const CameraResult c = evaluateCamera(est, gt, 0.01);
  EXPECT_EQ(c.matched, 10);
  EXPECT_EQ(c.gt_frames_without_estimate, 1);
  EXPECT_NEAR(c.path_length_m, 1.0, 1e-12);
  EXPECT_NEAR(*c.ate_rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(*c.ate_percent_of_path, 0.0, 1e-9);
  EXPECT_FALSE(c.t_rel_percent.has_value());
}

}  // namespace
}  // namespace dymslam
