#include "dymslam/eval/object_metrics.h"

#include <cmath>

#include "dymslam/eval/camera_metrics.h"

namespace dymslam {

SE3 solveObjectOffset(const std::vector<ObjectPosePair>& pairs) {
  SE3 X = SE3::Identity();
  if (pairs.empty()) return X;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const auto& p : pairs) {
    M += p.gt.linear().transpose() * p.est.linear();
    t += p.gt.linear().transpose() * (p.est.translation() - p.gt.translation());
  }
  X.linear() = nearestRotation(M);
  X.translation() = t / static_cast<double>(pairs.size());
  return X;
}

std::vector<double> objectPositionErrors(const std::vector<ObjectPosePair>& pairs, const SE3& X) {
  std::vector<double> e;
  for (const auto& p : pairs) e.push_back((p.est.translation() - (p.gt * X).translation()).norm());
  return e;
}

std::vector<double> objectRotationErrorsDeg(const std::vector<ObjectPosePair>& pairs, const SE3& X) {
  std::vector<double> e;
  for (const auto& p : pairs)
    e.push_back(rotationAngle((p.gt.linear() * X.linear()).transpose() * p.est.linear()) * 180.0 / M_PI);
  return e;
}

ObjectMotionError objectMotionError(const std::vector<ObjectPosePair>& pairs, const SE3& X) {
  ObjectMotionError r;
  std::vector<double> et, er;
  const SE3 Xinv = X.inverse();
  for (size_t i = 1; i < pairs.size(); ++i) {
    if (pairs[i].frame != pairs[i - 1].frame + 1) continue;
    const SE3 Mg = pairs[i - 1].gt.inverse() * pairs[i].gt;
    const SE3 Me = X * (pairs[i - 1].est.inverse() * pairs[i].est) * Xinv;
    const SE3 E = Mg.inverse() * Me;
    et.push_back(E.translation().norm());
    er.push_back(rotationAngle(E.linear()) * 180.0 / M_PI);
  }
  r.pairs = static_cast<int>(et.size());
  if (r.pairs > 0) {
    r.trans_rmse_m = rmse(et);
    r.rot_rmse_deg = rmse(er);
  }
  return r;
}

}  // namespace dymslam
