#include "dymslam/core/lie.h"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace dymslam {

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return W;
}

Eigen::Matrix3d so3Exp(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity() + hat(w);
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d so3Log(const Eigen::Matrix3d& R) {
  // Through the quaternion (Eigen's AngleAxis of it is accurate near 0 and pi).
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double a = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (a > M_PI) {  // the same rotation the short way round
    a = 2 * M_PI - a;
    axis = -axis;
  }
  return a * axis;
}

Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& w) {
  const double a = w.norm();
  const Eigen::Matrix3d W = hat(w);
  if (a < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(a)) / (a * a) * W + (a - std::sin(a)) / (a * a * a) * W * W;
}

SE3 se3Exp(const Twist& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), w = xi.tail<3>();
  SE3 T = SE3::Identity();
  T.linear() = so3Exp(w);
  T.translation() = so3LeftJacobian(w) * rho;
  return T;
}

Twist se3Log(const SE3& T) {
  Twist xi;
  const Eigen::Vector3d w = so3Log(T.linear());
  xi.tail<3>() = w;
  xi.head<3>() = so3LeftJacobian(w).partialPivLu().solve(T.translation());
  return xi;
}

}  // namespace dymslam
