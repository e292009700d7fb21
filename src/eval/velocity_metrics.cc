#include "dymslam/eval/velocity_metrics.h"

#include <algorithm>
#include <cmath>

#include "dymslam/core/lie.h"
#include "dymslam/eval/association.h"
#include "dymslam/eval/camera_metrics.h"

namespace dymslam {

namespace {
constexpr double kSnapS = 1e-6;  // a prediction time this close to a GT time takes its pose
}

std::optional<Twist> centralTwist(const std::vector<ObjectObservation>& obs, std::size_t k) {
  if (k == 0 || k + 1 >= obs.size()) return std::nullopt;
  const ObjectObservation &a = obs[k - 1], &b = obs[k + 1];
  if (a.frame + 1 != obs[k].frame || obs[k].frame + 1 != b.frame || !(b.t > a.t)) return std::nullopt;
  return Twist(se3Log(b.T_world_object * a.T_world_object.inverse()) / (b.t - a.t));
}

std::optional<SE3> poseAtTime(const std::vector<ObjectObservation>& obs, double t, double tolerance) {
  if (obs.empty()) return std::nullopt;
  // first observation after t
  const auto it = std::upper_bound(obs.begin(), obs.end(), t,
                                   [](double x, const ObjectObservation& o) { return x < o.t; });
  if (it != obs.end() && it->t - t <= tolerance) return it->T_world_object;
  if (it != obs.begin() && t - std::prev(it)->t <= tolerance) return std::prev(it)->T_world_object;
  if (it == obs.begin() || it == obs.end()) return std::nullopt;
  const ObjectObservation &a = *std::prev(it), &b = *it;
  if (a.frame + 1 != b.frame || !(b.t > a.t)) return std::nullopt;
  const double s = (t - a.t) / (b.t - a.t);
  return SE3(se3Exp(s * se3Log(b.T_world_object * a.T_world_object.inverse())) * a.T_world_object);
}

ObjectVelocityScore scoreObjectVelocity(const std::vector<ObjectObservation>& obs,
                                        const std::vector<VelocityRow>& velocity,
                                        const std::vector<PredictionRow>& prediction, const SE3& X,
                                        double tolerance, const std::vector<double>& horizons) {
  ObjectVelocityScore r;
  const Eigen::Vector3d x = X.translation();  // the estimated origin in the true object frame
  {
    std::vector<double> et, gt;
    for (const VelocityRow& v : velocity) et.push_back(v.t);
    for (const ObjectObservation& o : obs) gt.push_back(o.t);
    std::vector<double> ev, ew, sv, sw;
    for (const TimeMatch& m : associateByTime(et, gt, tolerance)) {
      const VelocityRow& row = velocity[m.est];
      if (!row.v.allFinite() || !row.w.allFinite()) continue;
      const std::optional<Twist> xi = centralTwist(obs, m.gt);
      if (!xi) continue;
      const Eigen::Vector3d w = xi->tail<3>();
      const Eigen::Vector3d v = w.cross(obs[m.gt].T_world_object * x) + xi->head<3>();
      ev.push_back((row.v - v).norm());
      ew.push_back((row.w - w).norm() * 180.0 / M_PI);
      if (std::isfinite(row.sigma_v)) sv.push_back(std::sqrt(3.0) * row.sigma_v);
      if (std::isfinite(row.sigma_w)) sw.push_back(std::sqrt(3.0) * row.sigma_w * 180.0 / M_PI);
    }
    r.velocity_frames = static_cast<int>(ev.size());
    if (!ev.empty()) {
      r.velocity_rmse_mps = rmse(ev);
      r.angular_velocity_rmse_dps = rmse(ew);
    }
    if (!sv.empty()) r.velocity_sigma_rms_mps = rmse(sv);
    if (!sw.empty()) r.angular_velocity_sigma_rms_dps = rmse(sw);
  }
  for (double h : horizons) {
    std::vector<double> e;
    for (const PredictionRow& p : prediction) {
      if (std::abs(p.t_ahead - h) > 1e-6 || !p.p.allFinite()) continue;
      const std::optional<SE3> T = poseAtTime(obs, p.t + p.t_ahead, kSnapS);
      if (!T) continue;
      e.push_back((p.p - *T * x).norm());
    }
    r.prediction_frames[h] = static_cast<int>(e.size());
    r.prediction_rmse_m[h] = e.empty() ? std::nullopt : std::optional<double>(rmse(e));
  }
  return r;
}

}  // namespace dymslam
