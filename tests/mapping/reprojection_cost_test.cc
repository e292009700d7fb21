#include <memory>
#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "motion_prior_cost.h"
#include "reprojection_cost.h"
#include "synthetic_scene.h"

namespace dymslam {
namespace {

using mapping_internal::MonoReprojectionCost;
using mapping_internal::PinholeStereo;
using mapping_internal::StereoReprojectionCost;

PinholeStereo cam() {
  const StereoRig r = test::devRig();
  return PinholeStereo{r.fx, r.fy, r.cx, r.cy, r.bf()};
}

// Central differences of the cost's residuals w.r.t. one parameter block.
Eigen::MatrixXd numericJacobian(const ceres::CostFunction& f, std::vector<std::vector<double>> params, int block) {
  const int nr = f.num_residuals();
  const int nb = static_cast<int>(params[block].size());
  Eigen::MatrixXd J(nr, nb);
  for (int k = 0; k < nb; ++k) {
    const double h = 1e-6;
    std::vector<double> rp(nr), rm(nr);
    const double x = params[block][k];
    params[block][k] = x + h;
    const double* p1[2] = {params[0].data(), params[1].data()};
    EXPECT_TRUE(f.Evaluate(p1, rp.data(), nullptr));
    params[block][k] = x - h;
    EXPECT_TRUE(f.Evaluate(p1, rm.data(), nullptr));
    params[block][k] = x;
    for (int i = 0; i < nr; ++i) J(i, k) = (rp[i] - rm[i]) / (2 * h);
  }
  return J;
}

void checkJacobians(const ceres::CostFunction& f, const std::vector<std::vector<double>>& params) {
  const int nr = f.num_residuals();
  std::vector<double> r(nr), Jpose(nr * 7), Jpoint(nr * 3);
  double* jac[2] = {Jpose.data(), Jpoint.data()};
  const double* p[2] = {params[0].data(), params[1].data()};
  ASSERT_TRUE(f.Evaluate(p, r.data(), jac));
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> A(Jpose.data(), nr, 7);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> B(Jpoint.data(), nr, 3);
  const Eigen::MatrixXd NA = numericJacobian(f, params, 0);
  const Eigen::MatrixXd NB = numericJacobian(f, params, 1);
  EXPECT_LT((A - NA).norm(), 1e-5 * std::max(1.0, NA.norm())) << "analytic\n" << A << "\nnumeric\n" << NA;
  EXPECT_LT((B - NB).norm(), 1e-5 * std::max(1.0, NB.norm())) << "analytic\n" << B << "\nnumeric\n" << NB;
}

TEST(ReprojectionCost, AnalyticJacobiansMatchNumericDerivatives) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    // A point in front of the camera: p_world = R^T (pc - t).
    const Eigen::Vector3d t(g(rng), g(rng), g(rng));
    const Eigen::Vector3d pc(g(rng), g(rng), 3 + std::abs(g(rng)) * 4);
    const Eigen::Vector3d pw = q.toRotationMatrix().transpose() * (pc - t);
    std::vector<std::vector<double>> params = {{q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()},
                                               {pw.x(), pw.y(), pw.z()}};
    const double sigma = 1.0 + 0.2 * (trial % 3);
    StereoReprojectionCost s(cam(), Eigen::Vector3d(300, 200, 280), sigma);
    checkJacobians(s, params);
    StereoReprojectionCost sd(cam(), Eigen::Vector3d(300, 200, 280), sigma, 5.0);  // (u_l, v, 5 disparity)
    checkJacobians(sd, params);
    MonoReprojectionCost m(cam(), Eigen::Vector2d(300, 200), sigma);
    checkJacobians(m, params);
  }
}

TEST(ReprojectionCost, DisparityWeightScalesOnlyTheDisparityResidual) {
  const PinholeStereo c = cam();
  std::vector<double> pose = {0, 0, 0, 1, 0, 0, 0}, point = {0.2, -0.1, 3.0};
  const double* p[2] = {pose.data(), point.data()};
  const double u = c.fx * 0.2 / 3.0 + c.cx, v = c.fy * -0.1 / 3.0 + c.cy, d = c.bf / 3.0;
  // measured 1 px right in u_l and u_r (the same disparity), then 0.5 px more disparity
  double r[3];
  ASSERT_TRUE(StereoReprojectionCost(c, Eigen::Vector3d(u + 1, v, u + 1 - d), 1.0, 4.0).Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0], -1, 1e-9);
  EXPECT_NEAR(r[1], 0, 1e-9);
  EXPECT_NEAR(r[2], 0, 1e-9);
  ASSERT_TRUE(StereoReprojectionCost(c, Eigen::Vector3d(u, v, u - d - 0.5), 2.0, 4.0).Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0], 0, 1e-9);
  EXPECT_NEAR(r[2], 4.0 * -0.5 / 2.0, 1e-9);  // k (predicted - measured disparity) / sigma
}

TEST(ReprojectionCost, ZeroAtTheTrueProjectionAndWhitened) {
  const StereoRig rig = test::devRig();
  const Eigen::Vector3d pc(0.5, -0.3, 4.0);
  Eigen::Vector3d z;
  ASSERT_TRUE(test::project(rig, pc, &z));
  std::vector<double> pose = {0, 0, 0, 1, 0, 0, 0};
  const double* p[2] = {pose.data(), pc.data()};
  double r[3];
  StereoReprojectionCost exact(cam(), z, 1.0);
  ASSERT_TRUE(exact.Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0], 0, 1e-9);
  EXPECT_NEAR(r[1], 0, 1e-9);
  EXPECT_NEAR(r[2], 0, 1e-9);
  StereoReprojectionCost off(cam(), z + Eigen::Vector3d(2, -4, 6), 2.0);
  ASSERT_TRUE(off.Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0], -1, 1e-9);
  EXPECT_NEAR(r[1], 2, 1e-9);
  EXPECT_NEAR(r[2], -3, 1e-9);
  // Behind the camera: evaluation fails (Ceres rejects the step).
  const Eigen::Vector3d behind(0, 0, -1);
  const double* pb[2] = {pose.data(), behind.data()};
  EXPECT_FALSE(exact.Evaluate(pb, r, nullptr));
}

TEST(ReprojectionCost, ManifoldJacobianMatchesTangentDifferences) {
  // The 6-DoF Jacobian Ceres forms (ambient J x PlusJacobian) against differences of
  // r(Plus(x, delta)): checks that the pose layout matches the manifold.
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> M{
      ceres::EigenQuaternionManifold(), ceres::EuclideanManifold<3>()};
  Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  std::vector<double> x = {q.x(), q.y(), q.z(), q.w(), 0.1, -0.2, 0.3};
  const Eigen::Vector3d pw(0.4, 0.2, 5.0);
  StereoReprojectionCost f(cam(), Eigen::Vector3d(320, 190, 310), 1.0);
  double r[3], Ja[21], Jp[9];
  double* jac[2] = {Ja, Jp};
  const double* p[2] = {x.data(), pw.data()};
  ASSERT_TRUE(f.Evaluate(p, r, jac));
  double P[7 * 6];
  ASSERT_TRUE(M.PlusJacobian(x.data(), P));
  const Eigen::Matrix<double, 3, 6> J = Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>>(Ja) *
                                        Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(P);
  for (int k = 0; k < 6; ++k) {
    const double h = 1e-6;
    double d[6] = {0, 0, 0, 0, 0, 0}, xp[7], xm[7], rp[3], rm[3];
    d[k] = h;
    M.Plus(x.data(), d, xp);
    d[k] = -h;
    M.Plus(x.data(), d, xm);
    const double* pp[2] = {xp, pw.data()};
    const double* pm[2] = {xm, pw.data()};
    ASSERT_TRUE(f.Evaluate(pp, rp, nullptr));
    ASSERT_TRUE(f.Evaluate(pm, rm, nullptr));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(J(i, k), (rp[i] - rm[i]) / (2 * h), 1e-4 * std::max(1.0, std::abs(J(i, k))));
  }
}

SE3 yawPose(double yaw, const Eigen::Vector3d& t) {
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

std::vector<double> poseBlock(const SE3& T) {
  const Eigen::Quaterniond q(T.linear());
  return {q.x(), q.y(), q.z(), q.w(), T.translation().x(), T.translation().y(), T.translation().z()};
}

TEST(MotionPriorCost, ZeroForAConstantBodyMotionAndTheAccelerationOtherwise) {
  // Body (object) poses B_k = A_k * T_k; A_k = camera poses, T_k = the blocks (camera <- object).
  const SE3 A0 = yawPose(0.1, Eigen::Vector3d(0.0, 0, 0)), A1 = yawPose(0.12, Eigen::Vector3d(0.05, 0, 0.1)),
            A2 = yawPose(0.15, Eigen::Vector3d(0.1, 0.01, 0.2));
  SE3 step = SE3::Identity();
  step.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  step.translation() = Eigen::Vector3d(0.03, 0, 0.06);
  const SE3 B0 = yawPose(0.4, Eigen::Vector3d(1, 0.2, 4)), B1 = B0 * step, B2 = B1 * step;
  const double sr = 0.02, st = 0.01;
  std::unique_ptr<ceres::CostFunction> f(mapping_internal::makeMotionPriorCost(A0, A1, A2, sr, st));
  auto eval = [&](const SE3& b2, double* r) {
    const std::vector<double> p0 = poseBlock(A0.inverse() * B0), p1 = poseBlock(A1.inverse() * B1),
                              p2 = poseBlock(A2.inverse() * b2);
    const double* p[3] = {p0.data(), p1.data(), p2.data()};
    return f->Evaluate(p, r, nullptr);
  };
  double r[6];
  ASSERT_TRUE(eval(B2, r));
  for (double x : r) EXPECT_NEAR(x, 0, 1e-9);
  // the last step turns 0.01 rad more and moves 5 mm more along the body's x
  SE3 extra = SE3::Identity();
  extra.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  extra.translation() = Eigen::Vector3d(0.005, 0, 0);
  ASSERT_TRUE(eval(B1 * step * extra, r));
  EXPECT_NEAR(Eigen::Vector3d(r[0], r[1], r[2]).norm(), 0.01 / sr, 1e-6);
  EXPECT_NEAR(Eigen::Vector3d(r[3], r[4], r[5]).norm(), 0.005 / st, 1e-6);
}

}  // namespace
}  // namespace dymslam
