#include "motion_prior_cost.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

namespace dymslam {
namespace mapping_internal {
namespace {

template <typename T>
using Rigid = Eigen::Transform<T, 3, Eigen::Isometry>;

template <typename T>
void residual(const Rigid<T>& E, double inv_rot, double inv_trans, T* r) {
  const Eigen::Matrix<T, 3, 3> R = E.linear();
  T R_col_major[9];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) R_col_major[3 * c + k] = R(k, c);
  T aa[3];
  ceres::RotationMatrixToAngleAxis(R_col_major, aa);
  for (int k = 0; k < 3; ++k) {
    r[k] = aa[k] * T(inv_rot);
    r[3 + k] = E.translation()[k] * T(inv_trans);
  }
}

template <typename T>
Rigid<T> fromBlock(const T* p) {
  const Eigen::Quaternion<T> q(p[3], p[0], p[1], p[2]);  // (w, x, y, z)
  Rigid<T> r = Rigid<T>::Identity();
  r.linear() = q.normalized().toRotationMatrix();
  r.translation() = Eigen::Matrix<T, 3, 1>(p[4], p[5], p[6]);
  return r;
}

struct MotionPrior {
  MotionPrior(const SE3& a, const SE3& b, const SE3& c, double sr, double st)
      : A{a, b, c}, inv_rot(1.0 / sr), inv_trans(1.0 / st) {}

  template <typename T>
  bool operator()(const T* pa, const T* pb, const T* pc, T* r) const {
    const Rigid<T> Ba = A[0].cast<T>() * fromBlock(pa);
    const Rigid<T> Bb = A[1].cast<T>() * fromBlock(pb);
    const Rigid<T> Bc = A[2].cast<T>() * fromBlock(pc);
    residual<T>((Ba.inverse() * Bb).inverse() * (Bb.inverse() * Bc), inv_rot, inv_trans, r);
    return true;
  }

  SE3 A[3];
  double inv_rot, inv_trans;
};

struct RelativePose {
  RelativePose(const SE3& z, double sr, double st) : Z(z), inv_rot(1.0 / sr), inv_trans(1.0 / st) {}

  template <typename T>
  bool operator()(const T* pa, const T* pb, T* r) const {
    residual<T>(fromBlock(pa).inverse() * Z.cast<T>() * fromBlock(pb), inv_rot, inv_trans, r);
    return true;
  }

  SE3 Z;
  double inv_rot, inv_trans;
};

}  // namespace

ceres::CostFunction* makeMotionPriorCost(const SE3& A_a, const SE3& A_b, const SE3& A_c, double sigma_rot_rad,
                                         double sigma_trans_m) {
  return new ceres::AutoDiffCostFunction<MotionPrior, 6, 7, 7, 7>(
      new MotionPrior(A_a, A_b, A_c, sigma_rot_rad, sigma_trans_m));
}

ceres::CostFunction* makeRelativePoseCost(const SE3& Z_ab, double sigma_rot_rad, double sigma_trans_m) {
  return new ceres::AutoDiffCostFunction<RelativePose, 6, 7, 7>(new RelativePose(Z_ab, sigma_rot_rad, sigma_trans_m));
}

}  // namespace mapping_internal
}  // namespace dymslam
