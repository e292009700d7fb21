// Direct alignment of an object's pixels (object_photometric.h) on a ray-cast stereo scene: a
// textured box turning about its vertical axis on a static textured pedestal, in front of a
// static textured wall, seen by a still camera.
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "common/dev_rig.h"
#include "common/box_scene.h"
#include "common/ray_cast.h"
#include "dymslam/segmentation/object_photometric.h"

namespace dymslam {
namespace {

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

// The box on its pedestal, turned about its vertical axis, 2 m ahead.
struct Scene : test::BoxScene {
  Scene() { pedestal = std::make_pair(Eigen::Vector3d(-0.25, 0.2, 1.75), Eigen::Vector3d(0.25, 0.7, 2.25)); }
  SE3 boxPose(double yaw_deg) const {  // T_camera_object (the camera is the world)
    SE3 T = SE3::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0, 0, 2.0);
    return T;
  }
};

struct Case {
  cv::Mat prev, cur, cur_right;
  std::vector<cv::Point2f> points;
  std::vector<float> disparities;
  SE3 truth;  // T_prev_cur with the object
};

// The box turned `turn_deg` between the two frames; its "features": 20 of its pixels in the
// current image (with their true disparities), reaching down to its bottom edge.
Case makeCase(const Scene& s, double turn_deg) {
  Case c;
  const SE3 T_prev = s.boxPose(30.0), T_cur = s.boxPose(30.0 + turn_deg);
  cv::Mat mask;
  c.prev = s.render(T_prev, 0);
  c.cur = s.render(T_cur, 0, &mask);
  c.cur_right = s.render(T_cur, s.rig.baseline);
  c.truth = T_prev * T_cur.inverse();
  std::mt19937 rng(3);
  const SE3 T_oc = T_cur.inverse();
  while (c.points.size() < 20) {
    const int u = std::uniform_int_distribution<int>(0, s.rig.width - 1)(rng);
    const int v = std::uniform_int_distribution<int>(0, s.rig.height - 1)(rng);
    if (!mask.at<std::uint8_t>(v, u)) continue;
    const Eigen::Vector3d d((u - s.rig.cx) / s.rig.fx, (v - s.rig.cy) / s.rig.fy, 1.0);
    const auto t = test::hitBox(T_oc.translation(), T_oc.linear() * d, -s.half, s.half);
    if (!t) continue;
    c.points.emplace_back(static_cast<float>(u), static_cast<float>(v));
    c.disparities.push_back(static_cast<float>(s.rig.bf() / (*t * d.z())));
  }
  return c;
}

TEST(ObjectPhotometric, RecoversTheTurnOfATexturedBox) {
  const Scene s;
  const Case c = makeCase(s, 3.0);
  // start: the static world's motion (no turn at all)
  const ObjectAlignResult r = alignObjectPhotometric(c.prev, c.cur, c.cur_right, s.rig, c.points, c.disparities,
                                                     SE3::Identity(), SE3::Identity());
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.pixels, 1000);  // samples (every 2nd pixel)
  const double err = angleDeg(c.truth.linear().transpose() * r.T_prev_cur.linear());
  std::printf("turn 3 deg: rotation error %.3f deg, %d pixels, %d dropped as static\n", err, r.pixels, r.dropped_static);
  EXPECT_LT(err, 0.3);
  EXPECT_LT((c.truth.translation() - r.T_prev_cur.translation()).norm(), 0.01);
}

TEST(ObjectPhotometric, StaticPixelsAtTheObjectsDepthLeave) {
  // The features' box takes in the top of the pedestal, at the box's depth: kept, its pixels
  // pull the turn towards the static world's motion.
  const Scene s;
  const Case c = makeCase(s, 3.0);
  ObjectAlignOptions keep_all;
  keep_all.static_margin = 1e9;
  keep_all.margin_px = 20;
  ObjectAlignOptions drop = keep_all;
  drop.static_margin = ObjectAlignOptions{}.static_margin;
  const ObjectAlignResult a = alignObjectPhotometric(c.prev, c.cur, c.cur_right, s.rig, c.points, c.disparities,
                                                     SE3::Identity(), SE3::Identity(), keep_all);
  const ObjectAlignResult b = alignObjectPhotometric(c.prev, c.cur, c.cur_right, s.rig, c.points, c.disparities,
                                                     SE3::Identity(), SE3::Identity(), drop);
  const double err_a = angleDeg(c.truth.linear().transpose() * a.T_prev_cur.linear());
  const double err_b = angleDeg(c.truth.linear().transpose() * b.T_prev_cur.linear());
  std::printf("static pixels kept: %.3f deg; dropped (%d): %.3f deg\n", err_a, b.dropped_static, err_b);
  EXPECT_EQ(a.dropped_static, 0);
  EXPECT_GT(b.dropped_static, 100);
  EXPECT_LT(err_b, 0.5 * err_a);
}

TEST(ObjectPhotometric, TooFewPointsOrBadImagesKeepTheStart) {
  const Scene s;
  const Case c = makeCase(s, 3.0);
  SE3 start = SE3::Identity();
  start.translation() = Eigen::Vector3d(0.01, 0, 0);
  const std::vector<cv::Point2f> two(c.points.begin(), c.points.begin() + 2);
  const std::vector<float> two_d(c.disparities.begin(), c.disparities.begin() + 2);
  ObjectAlignResult r = alignObjectPhotometric(c.prev, c.cur, c.cur_right, s.rig, two, two_d, SE3::Identity(), start);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.T_prev_cur.isApprox(start));
  r = alignObjectPhotometric(c.prev, c.cur, cv::Mat(), s.rig, c.points, c.disparities, SE3::Identity(), start);
  EXPECT_FALSE(r.ok);
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{c.cur, c.cur, c.cur}, colour);
  r = alignObjectPhotometric(c.prev, colour, c.cur_right, s.rig, c.points, c.disparities, SE3::Identity(), start);
  EXPECT_FALSE(r.ok);
}

}  // namespace
}  // namespace dymslam
