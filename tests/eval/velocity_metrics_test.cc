#include "dymslam/eval/velocity_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dymslam/core/lie.h"

namespace dymslam {
namespace {

SE3 pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& p) {
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = p;
  return T;
}

// A GT object turning at constant twist (0.8 rad/s about a vertical axis off its origin) at
// 15 Hz, frames 0..59 but for a gap at 30..31, and an estimated frame offset X from it.
struct Turning {
  Twist xi;
  SE3 T0 = pose(0.3, {0, 1, 0}, {1.0, 0.2, 4.0});
  SE3 X = pose(0.5, {1, 0, 1}, {0.4, -0.1, 0.3});  // T_est = T_gt X
  std::vector<ObjectObservation> obs;
  Turning() {
    xi.tail<3>() = Eigen::Vector3d(0, -0.8, 0);
    xi.head<3>() = -xi.tail<3>().cross(Eigen::Vector3d(0.5, 0, 4.5)) + Eigen::Vector3d(0.2, 0, 0);
    for (int f = 0; f < 60; ++f)
      if (f != 30 && f != 31) obs.push_back({f, f / 15.0, gt(f / 15.0), 1000});
  }
  SE3 gt(double t) const { return se3Exp(t * xi) * T0; }
  SE3 est(double t) const { return gt(t) * X; }
  // the exact velocity of the estimated origin, and its exact predictions
  void exact(std::vector<VelocityRow>* v, std::vector<PredictionRow>* p) const {
    for (const ObjectObservation& o : obs) {
      const Eigen::Vector3d q = est(o.t).translation();
      v->push_back({o.t, xi.tail<3>().cross(q) + xi.head<3>(), xi.tail<3>(), 0.01, 0.001});
      for (double h : {0.5, 1.0}) p->push_back({o.t, h, est(o.t + h).translation()});
    }
  }
};

TEST(VelocityMetrics, CentralTwistAndInterpolationAreExactAtConstantTwist) {
  const Turning s;
  const auto xi = centralTwist(s.obs, 10);
  ASSERT_TRUE(xi);
  EXPECT_NEAR((*xi - s.xi).norm(), 0.0, 1e-9);
  EXPECT_FALSE(centralTwist(s.obs, 0));   // the first frame
  EXPECT_FALSE(centralTwist(s.obs, 29));  // frame 29: frame 30 is missing
  EXPECT_FALSE(centralTwist(s.obs, s.obs.size() - 1));
  const auto T = poseAtTime(s.obs, 10.5 / 15.0, 1e-6);  // half-way between frames 10 and 11
  ASSERT_TRUE(T);
  EXPECT_NEAR((T->matrix() - s.gt(10.5 / 15.0).matrix()).norm(), 0.0, 1e-9);
  EXPECT_TRUE(poseAtTime(s.obs, 2.0 / 15.0, 1e-6));
  EXPECT_FALSE(poseAtTime(s.obs, 30.5 / 15.0, 1e-6));  // in the gap
  EXPECT_FALSE(poseAtTime(s.obs, 4.5, 1e-6));          // after the last frame
}

TEST(VelocityMetrics, ExactVelocityOfTheEstimatedOriginScoresZero) {
  const Turning s;
  std::vector<VelocityRow> v;
  std::vector<PredictionRow> p;
  s.exact(&v, &p);
  const ObjectVelocityScore r = scoreObjectVelocity(s.obs, v, p, s.X, 1.0 / 30);
  EXPECT_EQ(r.velocity_frames, 58 - 2 - 2);  // not at the ends nor next to the gap
  ASSERT_TRUE(r.velocity_rmse_mps && r.angular_velocity_rmse_dps);
  EXPECT_NEAR(*r.velocity_rmse_mps, 0.0, 1e-9);
  EXPECT_NEAR(*r.angular_velocity_rmse_dps, 0.0, 1e-7);
  EXPECT_NEAR(*r.velocity_sigma_rms_mps, std::sqrt(3.0) * 0.01, 1e-12);
  EXPECT_NEAR(*r.prediction_rmse_m.at(0.5), 0.0, 1e-9);
  EXPECT_NEAR(*r.prediction_rmse_m.at(1.0), 0.0, 1e-9);
  // truth at t + 0.5 s: up to frame 59 - 7.5, not in the gap
  EXPECT_GT(r.prediction_frames.at(0.5), 40);
  EXPECT_LT(r.prediction_frames.at(1.0), r.prediction_frames.at(0.5));
  // The true object frame's origin moves differently from the estimated one: scored against
  // it (X ignored), the same exact file has an error.
  const ObjectVelocityScore wrong = scoreObjectVelocity(s.obs, v, p, SE3::Identity(), 1.0 / 30);
  EXPECT_GT(*wrong.velocity_rmse_mps, 0.1);
  EXPECT_GT(*wrong.prediction_rmse_m.at(1.0), 0.1);
}

TEST(VelocityMetrics, KnownOffsetsGiveThoseErrorsAndNaNLinesAreSkipped) {
  const Turning s;
  std::vector<VelocityRow> v;
  std::vector<PredictionRow> p;
  s.exact(&v, &p);
  for (auto& r : v) {
    r.v += Eigen::Vector3d(0.3, 0.0, -0.4);  // 0.5 m/s
    r.w += Eigen::Vector3d(0, 2.0, 0) * M_PI / 180;
  }
  for (auto& r : p) r.p += Eigen::Vector3d(0, r.t_ahead == 0.5 ? 0.1 : 0.2, 0);
  const int before = scoreObjectVelocity(s.obs, v, p, s.X, 1.0 / 30).velocity_frames;
  v[5].v.x() = NAN;  // no estimate at that frame
  p[10].p.y() = NAN;
  const ObjectVelocityScore r = scoreObjectVelocity(s.obs, v, p, s.X, 1.0 / 30);
  EXPECT_EQ(r.velocity_frames, before - 1);
  EXPECT_NEAR(*r.velocity_rmse_mps, 0.5, 1e-9);
  EXPECT_NEAR(*r.angular_velocity_rmse_dps, 2.0, 1e-7);
  EXPECT_NEAR(*r.prediction_rmse_m.at(0.5), 0.1, 1e-9);
  EXPECT_NEAR(*r.prediction_rmse_m.at(1.0), 0.2, 1e-9);
  const ObjectVelocityScore none = scoreObjectVelocity(s.obs, {}, {}, s.X, 1.0 / 30);
  EXPECT_FALSE(none.velocity_rmse_mps);
  EXPECT_FALSE(none.prediction_rmse_m.at(0.5));
}

TEST(VelocityMetrics, FilesAreParsedWithNaNAndBadLinesNamed) {
  auto v = parseVelocity("# header\n1.0 1 2 3 0.1 0.2 0.3 0.01 0.001\n\n1.1 nan nan nan nan nan nan nan nan\n", "v.txt");
  ASSERT_TRUE(v.ok()) << v.message();
  ASSERT_EQ(v->size(), 2u);
  EXPECT_DOUBLE_EQ((*v)[0].w.z(), 0.3);
  EXPECT_TRUE(std::isnan((*v)[1].v.x()));
  auto bad = parseVelocity("1.0 1 2 3\n", "v.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("v.txt:1"), std::string::npos) << bad.message();
  EXPECT_FALSE(parseVelocity("1.0 1 2 3 0.1 0.2 x 0.01 0.001\n", "v.txt").ok());
  auto p = parsePrediction("1.0 0.5 1 2 3\n1.0 1.0 nan nan nan\n", "p.txt");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ((*p)[0].t_ahead, 0.5);
  EXPECT_FALSE(parsePrediction("nan 0.5 1 2 3\n", "p.txt").ok());
}

}  // namespace
}  // namespace dymslam
