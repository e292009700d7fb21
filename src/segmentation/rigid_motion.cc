#include "dymslam/segmentation/rigid_motion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace dymslam {

bool projectStereoUvr(const StereoRig& rig, const Eigen::Vector3d& p, Eigen::Vector3d* uvr) {
  if (!(p.z() > 1e-3)) return false;
  const double iz = 1.0 / p.z();
  const double u = rig.fx * p.x() * iz + rig.cx;
  (*uvr) << u, rig.fy * p.y() * iz + rig.cy, u - rig.bf() * iz;
  return true;
}

bool alignPointSets(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, SE3* T) {
  const std::size_t n = src.size();
  if (n < 3 || dst.size() != n) return false;
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ms += src[i];
    md += dst[i];
  }
  ms /= static_cast<double>(n);
  md /= static_cast<double>(n);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero(), Cs = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    S += (dst[i] - md) * (src[i] - ms).transpose();
    Cs += (src[i] - ms) * (src[i] - ms).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd_c(Cs);
  if (svd_c.singularValues()(1) < 1e-12) return false;  // collinear
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  *T = SE3::Identity();
  T->linear() = R;
  T->translation() = md - R * ms;
  return true;
}

double stereoReprojectionError(const StereoRig& rig, const SE3& T, const Eigen::Vector3d& p, const Eigen::Vector3d& uvr) {
  Eigen::Vector3d pr;
  if (!projectStereoUvr(rig, T * p, &pr)) return 1e4;
  return (pr - uvr).norm();
}

double refineStereoMotion(const StereoRig& rig, const std::vector<Eigen::Vector3d>& src,
                          const std::vector<Eigen::Vector3d>& obs, double huber_px, int iterations, SE3* T,
                          double disparity_weight) {
  const double k = disparity_weight;
  const double bf = rig.bf();
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    for (std::size_t i = 0; i < src.size(); ++i) {
      const Eigen::Vector3d X = (*T) * src[i];
      Eigen::Vector3d pr;
      if (!projectStereoUvr(rig, X, &pr)) continue;
      Eigen::Vector3d e = pr - obs[i];
      if (k > 0) e.z() = k * (e.x() - e.z());  // k * (disparity - measured disparity)
      const double en = e.norm();
      const double w = en <= huber_px ? 1.0 : huber_px / en;
      const double iz = 1.0 / X.z(), iz2 = iz * iz;
      Eigen::Matrix3d Jp;  // d(u, v, ur) / dX
      Jp << rig.fx * iz, 0, -rig.fx * X.x() * iz2,
            0, rig.fy * iz, -rig.fy * X.y() * iz2,
            rig.fx * iz, 0, (-rig.fx * X.x() + bf) * iz2;
      Eigen::Matrix<double, 3, 6> J;  // left perturbation (nu, omega): dX = nu + omega x X
      J.leftCols<3>() = Jp;
      Eigen::Matrix3d sk;
      sk << 0, X.z(), -X.y(), -X.z(), 0, X.x(), X.y(), -X.x(), 0;  // -[X]x
      J.rightCols<3>() = Jp * sk;
      if (k > 0) J.row(2) = k * (J.row(0) - J.row(2));
      H += w * J.transpose() * J;
      g += w * J.transpose() * e;
      ++used;
    }
    if (used < 3) break;
    const Eigen::Matrix<double, 6, 1> d = H.ldlt().solve(-g);
    if (!d.allFinite()) break;
    SE3 D = SE3::Identity();
    const double ang = d.tail<3>().norm();
    if (ang > 1e-12) D.linear() = Eigen::AngleAxisd(ang, d.tail<3>() / ang).toRotationMatrix();
    D.translation() = d.head<3>();
    *T = D * (*T);
    if (d.norm() < 1e-9) break;
  }
  double se = 0;
  int n = 0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const double e = stereoReprojectionError(rig, *T, src[i], obs[i]);
    if (e <= 3 * huber_px) {
      se += e * e;
      ++n;
    }
  }
  return n ? std::sqrt(se / n) : std::numeric_limits<double>::infinity();
}

ModelParams motionToParams(const SE3& T) {
  ModelParams m(12);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m(c * 3 + r) = T.linear()(r, c);
  m.tail<3>() = T.translation();
  return m;
}

SE3 paramsToMotion(const ModelParams& m) {
  SE3 T = SE3::Identity();
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) T.linear()(r, c) = m(c * 3 + r);
  T.translation() = m.tail<3>();
  return T;
}

RigidMotionFamily::RigidMotionFamily(const StereoRig& rig, std::vector<Eigen::Vector3d> p_prev,
                                     std::vector<Eigen::Vector3d> p_cur, std::vector<Eigen::Vector3d> obs)
    : rig_(rig), p_prev_(std::move(p_prev)), p_cur_(std::move(p_cur)), obs_(std::move(obs)) {}

bool RigidMotionFamily::isDegenerate(const std::vector<int>& s) const {
  if (s.size() < 3) return true;
  for (const auto* P : {&p_prev_, &p_cur_}) {
    const Eigen::Vector3d a = (*P)[s[1]] - (*P)[s[0]], b = (*P)[s[2]] - (*P)[s[0]];
    if (0.5 * a.cross(b).norm() < min_triangle_area) return true;
  }
  // Side lengths must agree within the stereo depth uncertainty sigma_z = z^2 / bf * 1 px.
  const double ibf = 1.0 / rig_.bf();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const double lp = (p_prev_[s[i]] - p_prev_[s[j]]).norm(), lc = (p_cur_[s[i]] - p_cur_[s[j]]).norm();
    const double sz = std::max({p_prev_[s[i]].z(), p_prev_[s[j]].z(), p_cur_[s[i]].z(), p_cur_[s[j]].z()});
    if (std::abs(lp - lc) > rigidity_tolerance + 3 * sz * sz * ibf) return true;
  }
  return false;
}

bool RigidMotionFamily::fit(const std::vector<int>& points, ModelParams* model) const {
  std::vector<Eigen::Vector3d> a, b, o;
  a.reserve(points.size());
  b.reserve(points.size());
  for (int i : points) {
    a.push_back(p_prev_[i]);
    b.push_back(p_cur_[i]);
  }
  SE3 T;
  if (!alignPointSets(a, b, &T)) return false;
  if (refine_iterations > 0) {
    for (int i : points) o.push_back(obs_[i]);
    refineStereoMotion(rig_, a, o, huber_px, refine_iterations, &T);
  }
  if (!T.matrix().allFinite()) return false;
  *model = motionToParams(T);
  return true;
}

void RigidMotionFamily::residuals(const ModelParams& model, const std::vector<int>& points, double* out) const {
  const SE3 T = paramsToMotion(model);
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  const double bf = rig_.bf();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const int i = points[k];
    const Eigen::Vector3d X = R * p_prev_[i] + t;
    if (!(X.z() > 1e-3)) {
      out[k] = 1e4;
      continue;
    }
    const double iz = 1.0 / X.z();
    const double u = rig_.fx * X.x() * iz + rig_.cx;
    const double du = u - obs_[i].x(), dv = rig_.fy * X.y() * iz + rig_.cy - obs_[i].y();
    const double dr = u - bf * iz - obs_[i].z();
    out[k] = std::min(1e4, std::sqrt(du * du + dv * dv + dr * dr));
  }
}

std::vector<std::size_t> refineAndFit(const StereoRig& rig, const std::vector<Eigen::Vector3d>& src,
                                      const std::vector<Eigen::Vector3d>& obs, double huber_px, double fit_px,
                                      double disparity_weight, SE3* T) {
  refineStereoMotion(rig, src, obs, huber_px, 8, T, disparity_weight);
  std::vector<std::size_t> fit;
  for (std::size_t k = 0; k < src.size(); ++k)
    if (stereoReprojectionError(rig, *T, src[k], obs[k]) <= fit_px) fit.push_back(k);
  return fit;
}

}  // namespace dymslam
