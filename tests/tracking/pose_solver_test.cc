#include "dymslam/tracking/pose_solver.h"

#include <random>

#include <gtest/gtest.h>
#include "common/dev_rig.h"

namespace dymslam {
namespace {

StereoRig rig() { return test::devRig(); }

SE3 makePose(double rx, double ry, double rz, double tx, double ty, double tz) {
  SE3 T = SE3::Identity();
  T.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << tx, ty, tz;
  return T;
}

// Observation of world point p by a camera at T_cw, with pixel noise.
bool observe(const StereoRig& r, const SE3& T_cw, const Eigen::Vector3d& p, double noise, std::mt19937& rng,
             PoseObservation* o) {
  Eigen::Vector3d uvr;
  if (!projectStereo(r, T_cw * p, &uvr)) return false;
  if (uvr.x() < 0 || uvr.x() >= r.width || uvr.y() < 0 || uvr.y() >= r.height || uvr.z() < 0) return false;
  std::normal_distribution<double> n(0, noise);
  o->p_ref = p;
  o->u = uvr.x() + n(rng);
  o->v = uvr.y() + n(rng);
  o->ur = uvr.z() + n(rng);
  return true;
}

double rotErrDeg(const SE3& a, const SE3& b) { return rotationAngle(a.linear().transpose() * b.linear()) * 180 / M_PI; }

TEST(PoseSolver, JacobianMatchesNumericDerivative) {
  const StereoRig r = rig();
  const SE3 T = makePose(0.1, -0.2, 0.05, 0.3, -0.1, 0.2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < 20; ++k) {
    PoseObservation o;
    o.p_ref = T.inverse() * Eigen::Vector3d(2 * U(rng), U(rng), 3 + 2 * U(rng));
    o.u = 300 + 50 * U(rng);
    o.v = 200 + 50 * U(rng);
    o.ur = (k % 3 == 0) ? -1 : o.u - 20;  // some mono observations
    Eigen::Vector3d r0;
    Eigen::Matrix<double, 3, 6> J;
    ASSERT_TRUE(stereoResidual(r, T, o, &r0, &J));
    const double h = 1e-6;
    for (int c = 0; c < 6; ++c) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(c) = h;
      Eigen::Vector3d rp, rm;
      ASSERT_TRUE(stereoResidual(r, applyLeftPerturbation(d, T), o, &rp, nullptr));
      ASSERT_TRUE(stereoResidual(r, applyLeftPerturbation(-d, T), o, &rm, nullptr));
      const Eigen::Vector3d num = (rp - rm) / (2 * h);
      for (int row = 0; row < 3; ++row)
        EXPECT_NEAR(J(row, c), num(row), 1e-4 * std::max(1.0, std::abs(num(row)))) << "k=" << k << " row=" << row << " col=" << c;
    }
    if (!o.stereo()) {
      EXPECT_EQ(J.row(2).norm(), 0.0);
    }
  }
}

TEST(PoseSolver, AlignRigidRecoversTransform) {
  const SE3 T = makePose(0.3, 0.2, -0.4, 1, 2, -3);
  std::vector<Eigen::Vector3d> a = {{0, 0, 1}, {1, 0, 2}, {0, 1, 3}, {1, 1, 1}}, b;
  for (const auto& p : a) b.push_back(T * p);
  SE3 E;
  ASSERT_TRUE(alignRigid(a, b, &E));
  EXPECT_LT((E.matrix() - T.matrix()).norm(), 1e-9);
  std::vector<Eigen::Vector3d> collinear = {{0, 0, 1}, {0, 0, 2}, {0, 0, 3}};
  EXPECT_FALSE(alignRigid(collinear, collinear, &E));
}

// A static scene (60 %), a second rigidly moving object (35 %) and gross outliers (5 %).
struct Scene {
  std::vector<PoseObservation> obs;
  std::vector<int> kind;  // 0 static, 1 moving object, 2 outlier
};

Scene makeScene(const SE3& T_cw, double noise, std::uint32_t seed) {
  const StereoRig r = rig();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  Scene s;
  // The object moved between the map and now: its points are seen displaced by T_obj.
  const SE3 T_obj = makePose(0.0, 0.15, 0.0, 0.25, 0.0, -0.2);
  const SE3 T_wc = T_cw.inverse();
  while (s.obs.size() < 400) {
    const int k = s.obs.size() < 240 ? 0 : (s.obs.size() < 380 ? 1 : 2);
    Eigen::Vector3d pc;
    if (k == 1) pc << 0.6 + 0.4 * U(rng), 0.3 * U(rng), 2.5 + 0.4 * U(rng);  // compact object
    else pc << 4 * U(rng), 2 * U(rng), 6 + 4 * U(rng);
    Eigen::Vector3d pw = T_wc * pc;
    PoseObservation o;
    if (k == 1) {
      // Observed where the object is now, mapped where it was.
      if (!observe(r, T_cw, T_obj * pw, noise, rng, &o)) continue;
      o.p_ref = pw;
    } else {
      if (!observe(r, T_cw, pw, noise, rng, &o)) continue;
      if (k == 2) {
        o.u = 20 + 630 * (U(rng) + 1) / 2;
        o.v = 20 + 330 * (U(rng) + 1) / 2;
        o.ur = o.u - 5 - 20 * (U(rng) + 1);
      }
    }
    s.obs.push_back(o);
    s.kind.push_back(k);
  }
  return s;
}

TEST(PoseSolver, RansacIgnoresSecondMotionAndOutliers) {
  const StereoRig r = rig();
  const SE3 T_cw = makePose(0.02, -0.05, 0.01, 0.05, -0.02, -0.12);
  const Scene s = makeScene(T_cw, 0.5, 7);
  PoseSolverOptions opt;
  const SE3 prior = SE3::Identity();  // a poor prior: the solver must find the motion
  const PoseEstimate e = estimatePose(r, s.obs, opt, &prior);
  ASSERT_TRUE(e.ok);
  EXPECT_LT(rotErrDeg(e.T_cam_ref, T_cw), 0.05);
  EXPECT_LT((e.T_cam_ref.translation() - T_cw.translation()).norm(), 0.005);
  int static_in = 0, moving_in = 0, n_static = 0, n_moving = 0;
  for (std::size_t i = 0; i < s.obs.size(); ++i) {
    if (s.kind[i] == 0) ++n_static, static_in += e.inliers[i];
    if (s.kind[i] == 1) ++n_moving, moving_in += e.inliers[i];
  }
  EXPECT_GT(static_in, 0.9 * n_static);
  EXPECT_LT(moving_in, 0.05 * n_moving);
  // Deterministic: the same input gives the same answer.
  const PoseEstimate e2 = estimatePose(r, s.obs, opt, &prior);
  EXPECT_EQ(e.T_cam_ref.matrix(), e2.T_cam_ref.matrix());
  EXPECT_EQ(e.inliers, e2.inliers);
}

TEST(PoseSolver, GoodPriorShortcutAndRansacAgree) {
  const StereoRig r = rig();
  const SE3 T_cw = makePose(0.02, -0.05, 0.01, 0.05, -0.02, -0.12);
  Scene s = makeScene(T_cw, 0.5, 9);
  // Keep the static points and a few outliers: a good prior explains > 70 %.
  std::vector<PoseObservation> obs;
  for (std::size_t i = 0; i < s.obs.size(); ++i)
    if (s.kind[i] != 1) obs.push_back(s.obs[i]);
  const SE3 prior = makePose(0.002, 0.001, 0.0, 0.01, 0.0, 0.005) * T_cw;
  PoseSolverOptions opt;
  const PoseEstimate shortcut = estimatePose(r, obs, opt, &prior);
  opt.accept_prior_ratio = 2.0;  // always sample
  const PoseEstimate sampled = estimatePose(r, obs, opt, &prior);
  ASSERT_TRUE(shortcut.ok);
  ASSERT_TRUE(sampled.ok);
  for (const PoseEstimate* e : {&shortcut, &sampled}) {
    EXPECT_LT(rotErrDeg(e->T_cam_ref, T_cw), 0.05);
    EXPECT_LT((e->T_cam_ref.translation() - T_cw.translation()).norm(), 0.005);
  }
}

TEST(PoseSolver, RefineConvergesToExactPoseWithoutNoise) {
  const StereoRig r = rig();
  const SE3 T_cw = makePose(0.05, 0.1, -0.03, 0.2, 0.1, 0.3);
  Scene s = makeScene(T_cw, 0.0, 11);
  std::vector<PoseObservation> good;
  for (std::size_t i = 0; i < s.obs.size(); ++i)
    if (s.kind[i] == 0) good.push_back(s.obs[i]);
  for (std::size_t i = 0; i < good.size(); i += 2) good[i].ur = -1;  // mix in mono observations
  PoseSolverOptions opt;
  opt.sigma_px = 20;  // wide gate: the start is far off
  const SE3 start = makePose(0.01, 0.0, 0.01, 0.02, -0.02, 0.03) * T_cw;
  const PoseEstimate e = refinePose(r, good, start, opt);
  ASSERT_TRUE(e.ok);
  EXPECT_LT((e.T_cam_ref.matrix() - T_cw.matrix()).norm(), 1e-6);
}

TEST(PoseSolver, TooFewObservationsFails) {
  const StereoRig r = rig();
  std::vector<PoseObservation> obs(2);
  PoseSolverOptions opt;
  EXPECT_FALSE(estimatePose(r, obs, opt, nullptr).ok);
  EXPECT_FALSE(estimatePose(r, {}, opt, nullptr).ok);
}

}  // namespace
}  // namespace dymslam
