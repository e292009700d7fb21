// ObjectSurface / alignToSurface: a synthetic box seen by a stereo camera, its dense points
// with stereo depth noise; the box turns by known small angles and the alignment of the new
// view's points to the model fused from the first view recovers the turn.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "dymslam/core/lie.h"
#include "dymslam/segmentation/object_surface.h"
#include "common/dev_rig.h"

namespace dymslam {
namespace {

using test::devRig;

// The visible faces of a box (half sizes h, object frame centred on it) at T_camera_object:
// points on a grid of `step` (object frame) with a random offset, depth noise along the ray
// (sigma_disparity_px), each with the direction towards the camera (as the tracker's samples).
std::vector<SurfaceSample> viewBox(const StereoRig& rig, const Eigen::Vector3d& h, const SE3& T_co, double step,
                                   double sigma_disparity_px, std::mt19937* rng) {
  std::vector<SurfaceSample> out;
  std::uniform_real_distribution<double> jitter(-0.5 * step, 0.5 * step);
  std::normal_distribution<double> noise(0, 1);
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3d n_obj = Eigen::Vector3d::Zero();
      n_obj[axis] = sign;
      const Eigen::Vector3d n_cam = T_co.linear() * n_obj;
      const Eigen::Vector3d centre_cam = T_co * (h[axis] * n_obj);
      if (n_cam.dot(centre_cam) >= 0) continue;  // faces away: hidden (the box is convex)
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      for (double s = -h[a1] + 0.5 * step; s < h[a1]; s += step)
        for (double t = -h[a2] + 0.5 * step; t < h[a2]; t += step) {
          Eigen::Vector3d p = h[axis] * n_obj;
          p[a1] = std::clamp(s + jitter(*rng), -h[a1], h[a1]);
          p[a2] = std::clamp(t + jitter(*rng), -h[a2], h[a2]);
          Eigen::Vector3d pc = T_co * p;
          const double z = pc.z();
          if (z <= 0.1) continue;
          const double u = rig.fx * pc.x() / z + rig.cx, v = rig.fy * pc.y() / z + rig.cy;
          if (u < 0 || v < 0 || u >= rig.width || v >= rig.height) continue;
          // noisy disparity: the point moves along its ray
          const double d = rig.bf() / z + sigma_disparity_px * noise(*rng);
          pc *= (rig.bf() / d) / z;
          out.push_back({pc, -pc.normalized()});
        }
    }
  return out;
}

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

// The object turned by `turn_deg` about `axis` (object frame) and moved by `shift` between the
// model's view and the new one; the alignment of the new view starts at the old pose.
// The model is fused from five views at the old pose; all views have disparity noise sd (px).
// Checks the error against tol_deg / tol_m, and (within 3 sigma) against the result's own
// covariance.
void checkRecovered(const Eigen::Vector3d& h, const SE3& T_co0, const Eigen::Vector3d& axis, double turn_deg,
                    const Eigen::Vector3d& shift, double step, double sd, double tol_deg, double tol_m, unsigned seed) {
  const StereoRig rig = devRig();
  std::mt19937 rng(seed);
  // the voxel: 2 cm, or the depth noise at the object's distance where that is larger (finer
  // voxels make a thick shell of a noisy surface, whose voxel means are not on it, and the
  // covariance no longer holds)
  ObjectSurface model(std::max(0.02, rig.depthSigma(T_co0.translation().z(), sd)));
  for (int k = 0; k < 5; ++k) model.fuse(viewBox(rig, h, T_co0, step, sd, &rng), T_co0.inverse());
  SE3 motion = SE3::Identity();  // object frame: new <- old pose of the object points
  motion.linear() = Eigen::AngleAxisd(turn_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  SE3 T_co1 = T_co0 * motion;
  T_co1.translation() += shift;
  const std::vector<SurfaceSample> view = viewBox(rig, h, T_co1, step, sd, &rng);
  SurfaceAlignOptions opt;
  opt.sigma_disparity_px = sd;
  const SurfaceAlignResult r = alignToSurface(model, view, T_co0.inverse(), rig, opt);
  ASSERT_TRUE(r.ok);
  const SE3 truth = T_co1.inverse();
  EXPECT_LT(angleDeg(r.T_object_camera.linear() * truth.linear().transpose()), tol_deg) << "turn " << turn_deg;
  EXPECT_LT((r.T_object_camera.translation() - truth.translation()).norm(), tol_m) << "turn " << turn_deg;
  // the estimate is away from the start by the turn: it moved
  EXPECT_NEAR(angleDeg(r.T_object_camera.linear() * T_co0.linear()), turn_deg, tol_deg);
  // its information is positive definite where three faces are seen, and the error is within
  // its covariance (Mahalanobis distance of the 6-vector [w, v] of E = estimate * truth^-1
  // under 4.5: 99.8 % of chi-square with 6 degrees of freedom)
  ASSERT_GT(r.information.selfadjointView<Eigen::Upper>().eigenvalues().minCoeff(), 0.0);
  const SE3 E = r.T_object_camera * truth.inverse();
  Eigen::Matrix<double, 6, 1> e;
  e << so3Log(E.linear()), E.translation();
  EXPECT_LT(std::sqrt(e.dot(r.information * e)), 4.5) << "turn " << turn_deg;
}

TEST(ObjectSurface, FusedPlaneHasItsNormalFacingTheSamples) {
  // a 40 x 40 cm patch of the plane z = 1 at 1 cm, seen from the origin, in 5 cm voxels
  ObjectSurface s(0.05);
  std::vector<SurfaceSample> patch;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const Eigen::Vector3d p(-0.2 + 0.01 * i + 0.005, -0.2 + 0.01 * j + 0.005, 1.0);
      patch.push_back({p, -p.normalized()});
    }
  s.fuse(patch, SE3::Identity());
  EXPECT_EQ(s.size(), 8u * 8u + 0u * 1u);  // (z = 1 is a voxel boundary: all in one layer)
  Eigen::Vector3d q, n;
  ASSERT_TRUE(s.nearest(Eigen::Vector3d(0.03, 0.03, 1.02), -Eigen::Vector3d::UnitZ(), 0.0, &q, &n));
  EXPECT_NEAR(n.z(), -1.0, 1e-9);  // towards the side it was seen from
  EXPECT_NEAR(q.z(), 1.0, 1e-12);
  EXPECT_NEAR(q.x(), 0.025, 1e-12);  // the voxel's mean
  // from behind the plane it is not a match; two voxels away neither
  EXPECT_FALSE(s.nearest(Eigen::Vector3d(0.03, 0.03, 1.02), Eigen::Vector3d::UnitZ(), 0.0, &q, &n));
  EXPECT_FALSE(s.nearest(Eigen::Vector3d(0.03, 0.03, 1.12), -Eigen::Vector3d::UnitZ(), 0.0, &q, &n));
  SE3 X = SE3::Identity();
  X.translation() = Eigen::Vector3d(1, 0, 0);
  s.transform(X);
  ASSERT_TRUE(s.nearest(Eigen::Vector3d(1.03, 0.03, 1.0), -Eigen::Vector3d::UnitZ(), 0.0, &q, &n));
  EXPECT_NEAR(q.x(), 1.025, 1e-12);
  EXPECT_EQ(s.size(), 64u);
}

TEST(ObjectSurface, RenderedDepthIsTheNearestSurfaceOnItsPlane) {
  // two 40 x 40 cm patches seen from the origin: z = 1 (centred) and z = 1.5 (shifted right by
  // 30 cm, half hidden behind the first), in 2 cm voxels
  const StereoRig rig = devRig();
  ObjectSurface s(0.02);
  std::vector<SurfaceSample> samples;
  for (int i = 0; i < 80; ++i)
    for (int j = 0; j < 80; ++j) {
      const Eigen::Vector3d a(-0.2 + 0.005 * i, -0.2 + 0.005 * j, 1.0), b(0.1 + 0.005 * i, -0.2 + 0.005 * j, 1.5);
      samples.push_back({a, -a.normalized()});
      samples.push_back({b, -b.normalized()});
    }
  s.fuse(samples, SE3::Identity());
  const cv::Mat d = s.renderDepth(SE3::Identity(), rig);
  ASSERT_EQ(d.type(), CV_32F);
  const auto at = [&](double x, double z) {  // the pixel of (x, 0, z)
    return d.at<float>(static_cast<int>(rig.cy), static_cast<int>(std::lround(rig.fx * x / z + rig.cx)));
  };
  EXPECT_NEAR(at(0.0, 1.0), 1.0, 1e-3);
  EXPECT_NEAR(at(0.15, 1.0), 1.0, 1e-3);  // both there: the nearer one
  EXPECT_NEAR(at(0.35, 1.5), 1.5, 1e-3);  // only the far one
  EXPECT_EQ(at(-0.35, 1.0), 0.0f);        // none
  // at another pose: the patch 1 m further away
  SE3 T = SE3::Identity();
  T.translation().z() = 1.0;
  EXPECT_NEAR(s.renderDepth(T, rig).at<float>(static_cast<int>(rig.cy), static_cast<int>(rig.cx)), 2.0, 1e-3);
}

TEST(ObjectSurface, AlignmentRecoversSmallTurnsOfABoxToATenthOfADegree) {
  // a box 0.4 x 0.3 x 0.5 m at 2.5 m, seen on three faces; turns of 0.5, 1, 2 and 4 degrees
  // about a tilted axis with a 2 cm shift
  const Eigen::Vector3d h(0.2, 0.15, 0.25);
  SE3 T_co0 = SE3::Identity();
  T_co0.linear() = (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX())).toRotationMatrix();
  T_co0.translation() = Eigen::Vector3d(0.1, 0.05, 2.5);
  unsigned seed = 1;
  // Disparity noise 0.05 px. One view's error grows with the noise (about 0.25 deg at 0.1 px,
  // 1 deg at 0.3 px, unsmoothed, for this box: see the next test): 0.1 deg from one view
  // takes disparities this good; the window optimisation combines many views.
  for (double turn : {0.5, 1.0, 2.0, 4.0})
    checkRecovered(h, T_co0, Eigen::Vector3d(0.2, 1.0, 0.1), turn, Eigen::Vector3d(0.02, 0, -0.01), 0.01, 0.05, 0.1, 0.005, seed++);
}

TEST(ObjectSurface, AlignmentErrorMatchesItsCovarianceAtRawStereoNoise) {
  // 0.3 px, unsmoothed: one view fixes the turn to a few tenths of a degree, and the
  // covariance says so
  const Eigen::Vector3d h(0.2, 0.15, 0.25);
  SE3 T_co0 = SE3::Identity();
  T_co0.linear() = (Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX())).toRotationMatrix();
  T_co0.translation() = Eigen::Vector3d(-0.1, 0.1, 2.5);
  unsigned seed = 11;
  for (double turn : {1.0, 3.0})
    checkRecovered(h, T_co0, Eigen::Vector3d(0, 1, 0), turn, Eigen::Vector3d(0, 0, 0.02), 0.01, 0.3, 1.5, 0.1, seed++);
}

TEST(ObjectSurface, FaceOnBoxTurningHalfADegreeAtFourMetres) {
  // face-on: the front face and, once turned, a sliver of a side; the turn about the vertical
  // axis tilts the front plane, which the alignment measures
  const Eigen::Vector3d h(0.3, 0.2, 0.2);
  SE3 T_co0 = SE3::Identity();
  T_co0.translation() = Eigen::Vector3d(0, 0, 4.0);
  const StereoRig rig = devRig();
  std::mt19937 rng(7);
  ObjectSurface model(0.02);
  model.fuse(viewBox(rig, h, T_co0, 0.01, 0.3, &rng), T_co0.inverse());
  SE3 T_co = T_co0, T_oc_est = T_co0.inverse();
  for (int k = 1; k <= 6; ++k) {
    SE3 turn = SE3::Identity();
    turn.linear() = Eigen::AngleAxisd(0.5 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T_co = T_co * turn;
    const SurfaceAlignResult r = alignToSurface(model, viewBox(rig, h, T_co, 0.01, 0.3, &rng), T_oc_est, rig);
    ASSERT_TRUE(r.ok) << k;
    T_oc_est = r.T_object_camera;
    // At 4 m the dev rig's depth noise is 11 cm a point: one view fixes the front plane's turn
    // to about a degree, not to 0.1 deg. What the alignment must get right is its own
    // uncertainty: the turn so far (0.5 deg per frame) within 3 sigma of its covariance, and
    // that sigma small enough (1.5 deg) that the turn of six frames (3 deg) stands out of it.
    // (a plane fixes its two tilts and its distance: the covariance of those three)
    Eigen::Matrix3d info;
    const int idx[3] = {0, 1, 5};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) info(a, b) = r.information(idx[a], idx[b]);
    const double sigma_deg = std::sqrt(info.inverse()(1, 1)) * 180.0 / M_PI;
    EXPECT_LT(sigma_deg, 1.5) << "frame " << k;
    EXPECT_NEAR(angleDeg(T_oc_est.linear() * T_co0.linear()), 0.5 * k, 3 * sigma_deg + 0.05) << "frame " << k;
  }
}

TEST(ObjectSurface, TooFewCorrespondencesIsNotAnAlignment) {
  const StereoRig rig = devRig();
  ObjectSurface model(0.02);
  SE3 T_co = SE3::Identity();
  T_co.translation() = Eigen::Vector3d(0, 0, 2.5);
  std::mt19937 rng(3);
  model.fuse(viewBox(rig, Eigen::Vector3d(0.2, 0.2, 0.2), T_co, 0.02, 0.3, &rng), T_co.inverse());
  // the same box 1 m to the side: nothing of it near the model
  SE3 far = T_co;
  far.translation().x() += 1.0;
  const SurfaceAlignResult r = alignToSurface(model, viewBox(rig, Eigen::Vector3d(0.2, 0.2, 0.2), far, 0.02, 0.3, &rng),
                                              T_co.inverse(), rig);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(alignToSurface(ObjectSurface(0.02), {}, SE3::Identity(), rig).ok);
}

}  // namespace
}  // namespace dymslam
