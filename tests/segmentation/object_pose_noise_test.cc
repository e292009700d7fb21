// Object poses under the front-end's noise: a keypoint is found again about a pixel away
// from frame to frame (u_l, v, and u_r with it) while the disparity measured at it is good to
// a fraction of a pixel. Small distant objects: their rotation hangs on the disparities.
#include <cmath>
#include <deque>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dymslam/segmentation/object_ba.h"
#include "dymslam/segmentation/rigid_motion.h"
#include "synthetic_motion.h"

namespace dymslam {
namespace {

constexpr double kKeypointPx = 1.0, kDisparityPx = 0.15;

// (u_l, v, u_r) of camera point pc with the front-end's noise.
Eigen::Vector3d measure(const StereoRig& rig, const Eigen::Vector3d& pc, std::mt19937& rng) {
  std::normal_distribution<double> kp(0, kKeypointPx), dn(0, kDisparityPx);
  const double u = rig.fx * pc.x() / pc.z() + rig.cx + kp(rng), v = rig.fy * pc.y() / pc.z() + rig.cy + kp(rng);
  return Eigen::Vector3d(u, v, u - (rig.bf() / pc.z() + dn(rng)));
}

Eigen::Vector3d triangulate(const StereoRig& rig, const Eigen::Vector3d& uvr) {
  const double z = rig.bf() / (uvr.x() - uvr.z());
  return Eigen::Vector3d((uvr.x() - rig.cx) * z / rig.fx, (uvr.y() - rig.cy) * z / rig.fy, z);
}

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

// 25 points on a 0.4 m object 3 m away turning 3 deg about the vertical: its frame-to-frame
// motion from the previous frame's triangulated points to this frame's measurements.
TEST(RefineStereoMotion, DisparityWeightLowersTheRotationErrorUnderFrontEndNoise) {
  const StereoRig rig = test::devRig();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  double err_plain = 0, err_weighted = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    SE3 M = SE3::Identity();
    M.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d centre(0.3, 0.1, 3.0);
    M.translation() = centre - M.linear() * centre + Eigen::Vector3d(0.02, 0, 0.01);
    std::vector<Eigen::Vector3d> src, obs;
    for (int i = 0; i < 25; ++i) {
      const Eigen::Vector3d p = centre + Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
      src.push_back(triangulate(rig, measure(rig, p, rng)));
      obs.push_back(measure(rig, M * p, rng));
    }
    SE3 a, b;
    std::vector<Eigen::Vector3d> dst;
    for (const auto& o : obs) dst.push_back(triangulate(rig, o));
    ASSERT_TRUE(alignPointSets(src, dst, &a));
    b = a;
    refineStereoMotion(rig, src, obs, 3.0, 10, &a, 0.0);
    refineStereoMotion(rig, src, obs, 3.0, 10, &b, 5.0);  // the default Segmentation.disparity_weight
    err_plain += angleDeg(M.linear().transpose() * a.linear());
    err_weighted += angleDeg(M.linear().transpose() * b.linear());
  }
  err_plain /= trials;
  err_weighted /= trials;
  std::printf("mean rotation error: (u_l, v, u_r) %.2f deg, (u_l, v, 5 d) %.2f deg\n", err_plain, err_weighted);
  EXPECT_LT(err_weighted, 0.95 * err_plain);
}

// Window BA of an object turning at a constant rate (3 deg per frame) 3 m away, seen by a
// moving camera, its window poses starting with 2 deg of yaw noise: the mean rotation and
// position error of the newest frame's object pose over 30 windows.
struct WindowErrors {
  double rot_deg = 0, pos_m = 0;
};

// measured: every frame also carries its motion from the frame before (has_motion) as direct
// alignment measures it, with 0.3 deg of noise about a random axis.
WindowErrors windowErrors(const ObjectBaOptions& o, bool measured = false) {
  const StereoRig rig = test::devRig();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::normal_distribution<double> jitter(0, 0.035), motion_noise(0, 0.3 * M_PI / 180.0);
  std::mt19937 motion_rng(13);  // its own draws: the rest of the scene is the same either way
  WindowErrors e;
  const int trials = 30;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector3d> truth;
    for (int i = 0; i < 25; ++i) truth.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    std::deque<ObjectWindowFrame> window;
    std::vector<SE3> T_wo;
    SE3 T_co_before = SE3::Identity();
    for (int k = 0; k < 8; ++k) {
      const SE3 T_wc = test::makePose(0.01 * k, Eigen::Vector3d(0.05 * k, 0, 0.1 * k));
      T_wo.push_back(test::makePose(0.05 * k, Eigen::Vector3d(0.3 + 0.04 * k, 0.1, 3.0 + 0.1 * k)));
      ObjectWindowFrame f;
      f.index = static_cast<std::uint64_t>(k);
      f.T_world_camera = T_wc;
      SE3 T_oc = T_wo.back().inverse() * T_wc;
      if (k > 0) T_oc.linear() = Eigen::AngleAxisd(jitter(rng), Eigen::Vector3d::UnitY()).toRotationMatrix() * T_oc.linear();
      f.T_object_camera = T_oc;
      const SE3 T_co = T_wc.inverse() * T_wo.back();
      for (int i = 0; i < 25; ++i) f.obs.emplace_back(i, measure(rig, T_co * truth[i], rng));
      if (measured && k > 0) {
        f.has_motion = true;
        f.T_prev_this = T_co_before * T_co.inverse();
        const Eigen::Vector3d axis = Eigen::Vector3d(u(motion_rng), u(motion_rng), u(motion_rng)).normalized();
        f.T_prev_this.linear() = Eigen::AngleAxisd(motion_noise(motion_rng), axis).toRotationMatrix() * f.T_prev_this.linear();
      }
      T_co_before = T_co;
      window.push_back(f);
    }
    ObjectPoints pts;
    for (int i = 0; i < 25; ++i) {
      ObjectPoint p;
      p.p_obj = window[0].T_object_camera * triangulate(rig, window[0].obs[i].second);
      pts.emplace(i, p);
    }
    EXPECT_TRUE(adjustObjectWindow(rig, &window, &pts, o).ran);
    const SE3 est = window.back().T_world_camera * window.back().T_object_camera.inverse();
    e.rot_deg += angleDeg(T_wo.back().linear().transpose() * est.linear()) / trials;
    e.pos_m += (T_wo.back().translation() - est.translation()).norm() / trials;
  }
  return e;
}

TEST(ObjectBa, DisparityWeightAndMotionPriorSteadyTheNewestPose) {
  ObjectBaOptions plain;
  plain.max_iterations = 10;
  ObjectBaOptions weighted = plain;
  weighted.disparity_weight = 5;
  ObjectBaOptions prior = weighted;
  prior.prior_rot_rad = 2.0 * M_PI / 180.0;
  prior.prior_trans_m = 0.02;
  const WindowErrors a = windowErrors(plain), b = windowErrors(weighted), c = windowErrors(prior);
  std::printf("newest pose: (u_l, v, u_r) %.2f deg %.1f cm; (u_l, v, 5 d) %.2f deg %.1f cm; with the prior %.2f deg %.1f cm\n",
              a.rot_deg, 100 * a.pos_m, b.rot_deg, 100 * b.pos_m, c.rot_deg, 100 * c.pos_m);
  EXPECT_LT(b.pos_m, 0.5 * a.pos_m);
  EXPECT_LT(b.rot_deg, a.rot_deg);
  EXPECT_LT(c.rot_deg, b.rot_deg);
}


TEST(ObjectBa, MeasuredMotionsHoldTheTurn) {
  // The frame-to-frame motions of direct image alignment (0.3 deg noise each; the newest pose
  // is seven of them from the fixed oldest frame) steady the rotation the feature points leave
  // loose; with no sigma they are not used.
  ObjectBaOptions prior;
  prior.max_iterations = 10;
  prior.disparity_weight = 5;
  prior.prior_rot_rad = 2.0 * M_PI / 180.0;
  prior.prior_trans_m = 0.02;
  ObjectBaOptions measured = prior;
  measured.motion_rot_rad = 0.6 * M_PI / 180.0;
  measured.motion_trans_m = 0.05;
  const WindowErrors a = windowErrors(prior, true), b = windowErrors(measured, true), c = windowErrors(prior);
  std::printf("newest pose: prior only %.2f deg %.1f cm; with measured motions %.2f deg %.1f cm\n", a.rot_deg,
              100 * a.pos_m, b.rot_deg, 100 * b.pos_m);
  EXPECT_DOUBLE_EQ(a.rot_deg, c.rot_deg);  // has_motion without a sigma changes nothing
  EXPECT_LT(b.rot_deg, 0.8 * a.rot_deg);
  EXPECT_LT(b.pos_m, 1.2 * a.pos_m);
}

}  // namespace
}  // namespace dymslam
