#include "dymslam/eval/camera_metrics.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace dymslam {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

Eigen::Matrix3Xd positions(const std::vector<SE3>& poses) {
  Eigen::Matrix3Xd P(3, poses.size());
  for (size_t i = 0; i < poses.size(); ++i) P.col(i) = poses[i].translation();
  return P;
}

// True if the centred points span at least a plane.
bool nonDegenerate(const Eigen::Matrix3Xd& P) {
  if (P.cols() < 3) return false;
  const Eigen::Matrix3Xd C = P.colwise() - P.rowwise().mean();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C * C.transpose());
  const Eigen::Vector3d s = svd.singularValues();
  return s(0) > 1e-12 && s(1) > 1e-9 * s(0);
}

}  // namespace

double rmse(const std::vector<double>& errors) {
  if (errors.empty()) return 0.0;
  double s = 0;
  for (double e : errors) s += e * e;
  return std::sqrt(s / errors.size());
}

SE3 alignSE3(const std::vector<SE3>& gt, const std::vector<SE3>& est) {
  const Eigen::Matrix3Xd G = positions(gt), E = positions(est);
  SE3 S = SE3::Identity();
  if (gt.empty()) return S;
  if (nonDegenerate(E) && nonDegenerate(G)) {
    S.matrix() = Eigen::umeyama(E, G, false);
    return S;
  }
  // Degenerate positions: rotation from the orientations, then translation.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < gt.size(); ++i) M += gt[i].linear() * est[i].linear().transpose();
  S.linear() = nearestRotation(M);
  S.translation() = G.rowwise().mean() - S.linear() * E.rowwise().mean();
  return S;
}

std::optional<double> sim3Scale(const std::vector<SE3>& gt, const std::vector<SE3>& est) {
  const Eigen::Matrix3Xd G = positions(gt), E = positions(est);
  if (!nonDegenerate(E) || !nonDegenerate(G)) {
    // Collinear paths still determine the scale: ratio of spreads.
    if (gt.size() < 2) return std::nullopt;
    const double se = (E.colwise() - E.rowwise().mean()).norm();
    const double sg = (G.colwise() - G.rowwise().mean()).norm();
    if (se < 1e-12) return std::nullopt;
    return sg / se;
  }
  const Eigen::Matrix4d T = Eigen::umeyama(E, G, true);
  return std::cbrt(T.topLeftCorner<3, 3>().determinant());
}

std::vector<double> translationErrors(const std::vector<SE3>& gt, const std::vector<SE3>& est, const SE3& S) {
  std::vector<double> e(gt.size());
  for (size_t i = 0; i < gt.size(); ++i) e[i] = (gt[i].translation() - S * est[i].translation()).norm();
  return e;
}

std::vector<double> rotationErrorsDeg(const std::vector<SE3>& gt, const std::vector<SE3>& est, const SE3& S) {
  std::vector<double> e(gt.size());
  for (size_t i = 0; i < gt.size(); ++i)
    e[i] = rotationAngle(gt[i].linear().transpose() * S.linear() * est[i].linear()) * kRadToDeg;
  return e;
}

RelativeError relativePoseError(const std::vector<SE3>& gt, const std::vector<SE3>& est) {
  RelativeError r;
  std::vector<double> et, er;
  for (size_t i = 0; i + 1 < gt.size(); ++i) {
    const SE3 dg = gt[i].inverse() * gt[i + 1];
    const SE3 de = est[i].inverse() * est[i + 1];
    const SE3 E = dg.inverse() * de;
    et.push_back(E.translation().norm());
    er.push_back(rotationAngle(E.linear()) * kRadToDeg);
  }
  r.pairs = static_cast<int>(et.size());
  if (r.pairs > 0) {
    r.trans_rmse_m = rmse(et);
    r.rot_rmse_deg = rmse(er);
  }
  return r;
}

double pathLength(const std::vector<SE3>& poses) {
  double len = 0;
  for (size_t i = 1; i < poses.size(); ++i)
    len += (poses[i].translation() - poses[i - 1].translation()).norm();
  return len;
}

}  // namespace dymslam
