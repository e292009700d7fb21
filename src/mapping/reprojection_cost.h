// Stereo / monocular reprojection residuals with analytic Jacobians (internal to
// dymslam_mapping; includes Ceres).
//
// Parameter blocks: pose = [qx qy qz qw tx ty tz] of T_kf_world (camera <- world;
// Eigen quaternion storage order, to be used with
// ProductManifold<EigenQuaternionManifold, EuclideanManifold<3>>), point = p_world.
// Residual = (projection - measurement) / sigma. The Jacobians are w.r.t. the
// 7-dim ambient pose (Ceres applies the manifold's PlusJacobian); the rotation
// part differentiates Eigen's q.toRotationMatrix() polynomial exactly, so it is
// also correct for a quaternion off the unit sphere.
#pragma once

#include <Eigen/Core>
#include <ceres/sized_cost_function.h>

namespace dymslam {
namespace mapping_internal {

struct PinholeStereo {
  double fx = 0, fy = 0, cx = 0, cy = 0, bf = 0;
};

// Camera point of `pose` and `p_world`, its derivative w.r.t. the 7 pose parameters
// (3x7, row-major) and w.r.t. the point (3x3 = R); jacobians may be null.
void transformPoint(const double* pose, const double* p_world, double* p_cam, double* d_pose,
                    double* d_point);

class StereoReprojectionCost final : public ceres::SizedCostFunction<3, 7, 3> {
 public:
  // measurement = (u_l, v, u_r). disparity_weight k > 0: the third residual is
  // k * (disparity - measured disparity) / sigma instead of the u_r error.
  StereoReprojectionCost(const PinholeStereo& cam, const Eigen::Vector3d& measurement, double sigma,
                         double disparity_weight = 0);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  PinholeStereo cam_;
  Eigen::Vector3d z_;
  double inv_sigma_;
  double k_;
};

class MonoReprojectionCost final : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  // measurement = (u_l, v)
  MonoReprojectionCost(const PinholeStereo& cam, const Eigen::Vector2d& measurement, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  PinholeStereo cam_;
  Eigen::Vector2d z_;
  double inv_sigma_;
};

}  // namespace mapping_internal
}  // namespace dymslam
