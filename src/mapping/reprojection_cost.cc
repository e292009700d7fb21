#include "reprojection_cost.h"

#include <Eigen/Geometry>

namespace dymslam {
namespace mapping_internal {
namespace {

constexpr double kMinDepth = 1e-6;

using Mat37 = Eigen::Matrix<double, 3, 7, Eigen::RowMajor>;
using Mat33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// d(projection)/d(p_cam) for the left (rows 0, 1) and right (row 2) image.
Mat33 projectionJacobian(const PinholeStereo& c, const Eigen::Vector3d& pc) {
  const double iz = 1.0 / pc.z();
  const double iz2 = iz * iz;
  Mat33 J;
  J << c.fx * iz, 0, -c.fx * pc.x() * iz2,
       0, c.fy * iz, -c.fy * pc.y() * iz2,
       c.fx * iz, 0, -c.fx * pc.x() * iz2 + c.bf * iz2;
  return J;
}

}  // namespace

void transformPoint(const double* pose, const double* p_world, double* p_cam, double* d_pose,
                    double* d_point) {
  const Eigen::Map<const Eigen::Quaterniond> q(pose);
  const Eigen::Map<const Eigen::Vector3d> t(pose + 4);
  const Eigen::Map<const Eigen::Vector3d> p(p_world);
  const Eigen::Matrix3d R = q.toRotationMatrix();
  Eigen::Map<Eigen::Vector3d> pc(p_cam);
  pc = R * p + t;
  if (d_pose) {
    // R(q) p = p + 2w (v x p) + 2 v x (v x p) for q = (v, w) (the same polynomial as Eigen's).
    const Eigen::Vector3d v = q.vec();
    const double w = q.w();
    Eigen::Matrix3d px;
    px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
    Eigen::Map<Mat37> J(d_pose);
    J.block<3, 3>(0, 0) =
        -2.0 * w * px + 2.0 * (v.dot(p) * Eigen::Matrix3d::Identity() + v * p.transpose() - 2.0 * p * v.transpose());
    J.block<3, 1>(0, 3) = 2.0 * v.cross(p);
    J.block<3, 3>(0, 4).setIdentity();
  }
  if (d_point) {
    Eigen::Map<Mat33> Jp(d_point);
    Jp = R;
  }
}

StereoReprojectionCost::StereoReprojectionCost(const PinholeStereo& cam, const Eigen::Vector3d& measurement,
                                               double sigma, double disparity_weight)
    : cam_(cam), z_(measurement), inv_sigma_(1.0 / sigma), k_(disparity_weight) {}

bool StereoReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  Eigen::Vector3d pc;
  Mat37 d_pose;
  Mat33 d_point;
  const bool want_pose = jacobians && jacobians[0];
  const bool want_point = jacobians && jacobians[1];
  transformPoint(parameters[0], parameters[1], pc.data(), want_pose ? d_pose.data() : nullptr,
                 want_point ? d_point.data() : nullptr);
  if (pc.z() < kMinDepth) return false;
  const double iz = 1.0 / pc.z();
  const double u = cam_.fx * pc.x() * iz + cam_.cx;
  const double v = cam_.fy * pc.y() * iz + cam_.cy;
  residuals[0] = (u - z_[0]) * inv_sigma_;
  residuals[1] = (v - z_[1]) * inv_sigma_;
  residuals[2] = (u - cam_.bf * iz - z_[2]) * inv_sigma_;
  if (k_ > 0) residuals[2] = k_ * (residuals[0] - residuals[2]);
  if (!jacobians) return true;
  Mat33 Jp = projectionJacobian(cam_, pc) * inv_sigma_;
  if (k_ > 0) Jp.row(2) = k_ * (Jp.row(0) - Jp.row(2));
  if (want_pose) {
    Eigen::Map<Mat37> J(jacobians[0]);
    J = Jp * d_pose;
  }
  if (want_point) {
    Eigen::Map<Mat33> J(jacobians[1]);
    J = Jp * d_point;
  }
  return true;
}

MonoReprojectionCost::MonoReprojectionCost(const PinholeStereo& cam, const Eigen::Vector2d& measurement,
                                           double sigma)
    : cam_(cam), z_(measurement), inv_sigma_(1.0 / sigma) {}

bool MonoReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  Eigen::Vector3d pc;
  Mat37 d_pose;
  Mat33 d_point;
  const bool want_pose = jacobians && jacobians[0];
  const bool want_point = jacobians && jacobians[1];
  transformPoint(parameters[0], parameters[1], pc.data(), want_pose ? d_pose.data() : nullptr,
                 want_point ? d_point.data() : nullptr);
  if (pc.z() < kMinDepth) return false;
  const double iz = 1.0 / pc.z();
  residuals[0] = (cam_.fx * pc.x() * iz + cam_.cx - z_[0]) * inv_sigma_;
  residuals[1] = (cam_.fy * pc.y() * iz + cam_.cy - z_[1]) * inv_sigma_;
  if (!jacobians) return true;
  const Eigen::Matrix<double, 2, 3, Eigen::RowMajor> Jp =
      projectionJacobian(cam_, pc).topRows<2>() * inv_sigma_;
  if (want_pose) {
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
    J = Jp * d_pose;
  }
  if (want_point) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[1]);
    J = Jp * d_point;
  }
  return true;
}

}  // namespace mapping_internal
}  // namespace dymslam
