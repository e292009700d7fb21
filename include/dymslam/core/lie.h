// Exponential and logarithm of rotations (SO(3), rotation vectors) and rigid transforms
// (SE(3), twists), for velocities and interpolation.
//
// A twist xi = (rho, w) has its linear part first. exp(xi) = [Exp(w), V(w) rho]: applied on the
// left of a pose, T(t) = exp(t xi) T(0) is the motion at constant world-frame twist xi, where
// w is the angular velocity (rad/s) and a point p moves at w x p + rho (m/s).
#pragma once

#include <Eigen/Core>

#include "dymslam/core/pose.h"

namespace dymslam {

using Twist = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d hat(const Eigen::Vector3d& w);  // hat(w) x = w.cross(x)

Eigen::Matrix3d so3Exp(const Eigen::Vector3d& w);
// Rotation vector of R, |w| in [0, pi] (R must be a rotation).
Eigen::Vector3d so3Log(const Eigen::Matrix3d& R);
// V(w) = I + (1 - cos a)/a^2 W + (a - sin a)/a^3 W^2 (a = |w|, W = hat(w)), the left Jacobian.
Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& w);

SE3 se3Exp(const Twist& xi);
Twist se3Log(const SE3& T);  // rotation angle in [0, pi]

}  // namespace dymslam
