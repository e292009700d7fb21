#include "dymslam/output/object_velocity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dymslam {
namespace {

SE3 pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  SE3 T = SE3::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

const Eigen::Matrix3d kR0 = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();

// Constant velocity on a straight line, rotation fixed.
std::vector<StampedPose> straight(double hz, double seconds, const Eigen::Vector3d& p0, const Eigen::Vector3d& v) {
  std::vector<StampedPose> out;
  for (int i = 0; i <= static_cast<int>(std::lround(seconds * hz)); ++i) {
    const double t = 10.0 + i / hz;
    out.push_back({t, pose(kR0, p0 + v * (t - 10.0))});
  }
  return out;
}

// Constant world-frame twist: T(t) = exp((t - 10) xi) T0.
Twist turnTwist() {
  // turning at 0.6 rad/s about a vertical (-y) axis through (2, 0, 5), climbing at 0.1 m/s
  const Eigen::Vector3d w(0, -0.6, 0), c(2, 0, 5);
  Twist xi;
  xi.tail<3>() = w;
  xi.head<3>() = -w.cross(c) + Eigen::Vector3d(0, -0.1, 0);
  return xi;
}
const SE3 kT0 = pose(kR0, Eigen::Vector3d(3.5, 1.0, 5.5));  // the origin 1.6 m from the axis

ObjectVelocityParams params(double window_s, VelocityModel model = VelocityModel::kAuto) {
  ObjectVelocityParams p;
  p.window_s = window_s;
  p.model = model;
  return p;
}

std::vector<StampedPose> turning(double hz, double seconds) {
  std::vector<StampedPose> out;
  for (int i = 0; i <= static_cast<int>(std::lround(seconds * hz)); ++i) {
    const double t = 10.0 + i / hz;
    out.push_back({t, se3Exp((t - 10.0) * turnTwist()) * kT0});
  }
  return out;
}

TEST(ObjectVelocityTest, StraightLineAtConstantVelocityIsExact) {
  const Eigen::Vector3d p0(1, -2, 8), v(1.5, 0.0, -3.0);
  for (double hz : {10.0, 15.0}) {
    const auto poses = straight(hz, 2.0, p0, v);
    EXPECT_EQ(fitObjectVelocity(poses, {}).poses, static_cast<int>(hz / 2) + 1) << hz;  // 0.5 s by default
    const ObjectVelocity r = fitObjectVelocity(poses, params(1.0));
    ASSERT_TRUE(r.valid) << hz;
    EXPECT_EQ(r.poses, static_cast<int>(hz) + 1) << hz;  // the last 1.0 s, both ends included
    EXPECT_NEAR((r.v - v).norm(), 0.0, 1e-9) << hz;
    EXPECT_NEAR(r.w.norm(), 0.0, 1e-9) << hz;
    EXPECT_NEAR(r.sigma_v, 0.0, 1e-9) << hz;
    EXPECT_NEAR(r.sigma_w, 0.0, 1e-9) << hz;
    const double t = poses.back().t;
    for (double dt : kPredictionHorizons)
      EXPECT_NEAR((r.predict(dt) - (p0 + v * (t + dt - 10.0))).norm(), 0.0, 1e-9) << hz << " " << dt;
  }
}

TEST(ObjectVelocityTest, ConstantTurnGivesTheAngularVelocityAndThePointOnTheArc) {
  const Twist xi = turnTwist();
  for (double hz : {10.0, 15.0}) {
    const auto poses = turning(hz, 2.0);
    const ObjectVelocity r = fitObjectVelocity(poses, {});
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.model, VelocityModel::kConstantTwist);
    EXPECT_NEAR((r.w - xi.tail<3>()).norm(), 0.0, 1e-9) << hz;
    const Eigen::Vector3d p = poses.back().T.translation();
    const Eigen::Vector3d v = xi.tail<3>().cross(p) + xi.head<3>();  // the origin's velocity now
    EXPECT_GT(v.norm(), 0.9);
    EXPECT_NEAR((r.v - v).norm(), 0.0, 1e-9) << hz;
    EXPECT_NEAR(r.sigma_v, 0.0, 1e-9);
    EXPECT_NEAR(r.sigma_w, 0.0, 1e-9);
    for (double dt : kPredictionHorizons) {
      const Eigen::Vector3d truth = (se3Exp(dt * xi) * poses.back().T).translation();
      EXPECT_NEAR((r.predict(dt) - truth).norm(), 0.0, 1e-9) << hz << " " << dt;
    }
    // A straight-line fit of the origin lags on the arc: its velocity is off and its 1 s
    // prediction cuts the corner (the reason for the constant-twist model).
    const ObjectVelocity l = fitObjectVelocity(poses, params(1.0, VelocityModel::kLinear));
    ASSERT_TRUE(l.valid);
    EXPECT_NEAR((l.w - xi.tail<3>()).norm(), 0.0, 1e-9);
    EXPECT_GT((l.v - v).norm(), 0.1) << hz;
    EXPECT_GT((l.predict(1.0) - (se3Exp(xi) * poses.back().T).translation()).norm(), 0.3) << hz;
    EXPECT_GT(l.sigma_v, 0.01);  // and its residuals say so
  }
}

// An object carried along a straight line while it spins about a vertical axis through its
// origin (the dev_corridor "crosser"): no screw motion, the straight line fits and is taken.
TEST(ObjectVelocityTest, SpinningWhileCarriedAlongALineTakesTheStraightLine) {
  const Eigen::Vector3d v(0.9, 0.0, -0.3), w(0, -0.5, 0);
  std::vector<StampedPose> poses;
  for (int i = 0; i <= 30; ++i) {
    const double t = i / 15.0;
    poses.push_back({t, pose(so3Exp(t * w) * kR0, Eigen::Vector3d(-1, 0.4, 6) + t * v)});
  }
  const ObjectVelocity r = fitObjectVelocity(poses, {});
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.model, VelocityModel::kLinear);
  EXPECT_NEAR((r.v - v).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.w - w).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.predict(1.0) - (Eigen::Vector3d(-1, 0.4, 6) + 3.0 * v)).norm(), 0.0, 1e-9);
  // the constant twist would put it on an arc of radius |v| / |w| = 1.9 m
  const ObjectVelocity t = fitObjectVelocity(poses, params(0.5, VelocityModel::kConstantTwist));
  EXPECT_GT((t.predict(1.0) - (Eigen::Vector3d(-1, 0.4, 6) + 3.0 * v)).norm(), 0.2);
}

// Noisy poses of a turning object: the sigmas are the standard errors of the slopes,
// sigma / sqrt(sum (tau - mean tau)^2) per component (for v a little more: the error of w).
TEST(ObjectVelocityTest, NoisyPosesGiveSigmaNearTheTrueStandardError) {
  const double hz = 15.0, sp = 0.02, sr = 0.01;  // 2 cm, 0.57 deg per component
  Twist xi;
  xi.tail<3>() = Eigen::Vector3d(0, 0.2, 0);
  xi.head<3>() = Eigen::Vector3d(2.0, 0.0, 1.0);
  const SE3 T0 = pose(kR0, Eigen::Vector3d(1, 2, 3));
  std::mt19937 rng(42);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto noise = [&](double s) { return Eigen::Vector3d(s * n01(rng), s * n01(rng), s * n01(rng)); };
  const int trials = 2000;
  double sv2 = 0, sw2 = 0, ev2 = 0, ew2 = 0, pv2 = 0, pw2 = 0;
  int n = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<StampedPose> poses, position_noise_only;
    for (int i = 0; i <= 15; ++i) {  // 1 s at 15 Hz
      const double t = i / hz;
      const SE3 T = se3Exp(t * xi) * T0;
      const Eigen::Vector3d np = noise(sp);
      poses.push_back({t, pose(so3Exp(noise(sr)) * T.linear(), T.translation() + np)});
      position_noise_only.push_back({t, pose(T.linear(), T.translation() + np)});
    }
    const Eigen::Vector3d v_true = xi.tail<3>().cross((se3Exp(1.0 * xi) * T0).translation()) + xi.head<3>();
    const ObjectVelocity r = fitObjectVelocity(poses, params(1.0, VelocityModel::kConstantTwist));
    ASSERT_TRUE(r.valid);
    n = r.poses;
    sv2 += r.sigma_v * r.sigma_v;
    sw2 += r.sigma_w * r.sigma_w;
    ev2 += (r.v - v_true).squaredNorm() / 3;
    ew2 += (r.w - xi.tail<3>()).squaredNorm() / 3;
    const ObjectVelocity q = fitObjectVelocity(position_noise_only, params(1.0, VelocityModel::kConstantTwist));
    EXPECT_NEAR((q.w - xi.tail<3>()).norm(), 0.0, 1e-9);
    pv2 += q.sigma_v * q.sigma_v;
    pw2 += (q.v - v_true).squaredNorm() / 3;
  }
  ASSERT_EQ(n, 16);
  double sxx = 0;
  for (int i = 0; i < n; ++i) sxx += std::pow(i / hz - 0.5, 2);
  const double se_v = sp / std::sqrt(sxx), se_w = sr / std::sqrt(sxx);
  // exact rotations: sigma_v is the slope's standard error (the mean of s^2 is the variance)
  // and the errors have that spread
  EXPECT_NEAR(std::sqrt(pv2 / trials) / se_v, 1.0, 0.05);
  EXPECT_NEAR(std::sqrt(pw2 / trials) / se_v, 1.0, 0.05);
  // noisy rotations too: sigma_w the same for the rotation vectors; sigma_v a little larger
  // (the error of w), and still what the errors are
  EXPECT_NEAR(std::sqrt(sw2 / trials) / se_w, 1.0, 0.05);
  EXPECT_NEAR(std::sqrt(ew2 / trials) / se_w, 1.0, 0.05);
  EXPECT_GT(std::sqrt(sv2 / trials), std::sqrt(pv2 / trials));
  EXPECT_NEAR(std::sqrt(sv2 / trials) / std::sqrt(ev2 / trials), 1.0, 0.07);
}

TEST(ObjectVelocityTest, TheWindowIsInSecondsAndOlderPosesAreLeftOut) {
  // 1 m/s for 3 s, then 4 m/s: 1 s later only the new speed is in the window.
  std::vector<StampedPose> poses;
  for (int i = 0; i <= 60; ++i) {  // 15 Hz, 4 s
    const double t = i / 15.0;
    const double x = t <= 3.0 ? t : 3.0 + 4.0 * (t - 3.0);
    poses.push_back({t, pose(kR0, Eigen::Vector3d(x, 0, 0))});
  }
  const ObjectVelocity r = fitObjectVelocity(poses, params(1.0));
  EXPECT_EQ(r.poses, 16);
  EXPECT_NEAR(r.v.x(), 4.0, 1e-9);
  const ObjectVelocity w = fitObjectVelocity(poses, params(2.0));
  EXPECT_EQ(w.poses, 31);
  EXPECT_LT(w.v.x(), 3.9);  // the older, slower poses pull it down
  EXPECT_EQ(fitObjectVelocity(poses, params(0.5)).poses, 8);
}

TEST(ObjectVelocityTest, TooFewPosesInTheWindowGiveNaN) {
  auto poses = straight(15.0, 2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0));
  EXPECT_FALSE(fitObjectVelocity({}, {}).valid);
  EXPECT_FALSE(fitObjectVelocity({poses[0]}, {}).valid);
  EXPECT_FALSE(fitObjectVelocity({poses[0], poses[1]}, {}).valid);
  EXPECT_TRUE(fitObjectVelocity({poses[0], poses[1], poses[2]}, {}).valid);
  // a gap longer than the window: only the pose after it
  EXPECT_FALSE(fitObjectVelocity({poses[0], poses[1], poses[2], poses[30]}, {}).valid);
  const ObjectVelocity none = fitObjectVelocity({poses[0]}, {});
  EXPECT_EQ(formatVelocityLine(1.5, none), "1.500000000 nan nan nan nan nan nan nan nan");
  EXPECT_EQ(formatPredictionLines(1.5, none), "1.500000000 0.5 nan nan nan\n1.500000000 1.0 nan nan nan");
  const ObjectVelocity r = fitObjectVelocity(poses, {});
  double t, vx, vy, vz, wx, wy, wz, sv, sw;
  ASSERT_EQ(std::sscanf(formatVelocityLine(2.0, r).c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf %lf", &t, &vx, &vy, &vz,
                        &wx, &wy, &wz, &sv, &sw),
            9);
  EXPECT_DOUBLE_EQ(t, 2.0);
  EXPECT_NEAR(vx, 1.0, 1e-6);
}

// The tracker gives at each pose what the fit of the poses up to it gives (causal), and a pose
// that comes again for a time already seen replaces the later ones.
TEST(ObjectVelocityTest, TrackerIsCausalAndReplacesPosesThatComeAgain) {
  const auto poses = turning(15.0, 3.0);
  ObjectVelocityTracker tracker;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const ObjectVelocity a = tracker.add(poses[i].t, poses[i].T);
    const ObjectVelocity b =
        fitObjectVelocity(std::vector<StampedPose>(poses.begin(), poses.begin() + i + 1), ObjectVelocityParams{});
    ASSERT_EQ(a.valid, b.valid) << i;
    EXPECT_EQ(a.valid, i >= 2) << i;
    if (a.valid) {
      EXPECT_NEAR((a.v - b.v).norm(), 0.0, 1e-12) << i;
    }
  }
  // a wrong pose at the last time, then the right one again: the wrong one is forgotten
  tracker.add(poses.back().t, pose(kR0, Eigen::Vector3d(100, 0, 0)));
  const ObjectVelocity again = tracker.add(poses.back().t, poses.back().T);
  EXPECT_NEAR((again.w - turnTwist().tail<3>()).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace dymslam
