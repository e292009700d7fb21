#include "dymslam/output/object_velocity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace dymslam {

namespace {

constexpr double kTimeEps = 1e-9;
using Rows = Eigen::Matrix<double, 3, 6>;
using Coef = Eigen::Matrix<double, 6, 1>;

// The origin's position at tau: rows(tau) * coef.
//   linear: coef = (a, v),   p = a + tau v
//   twist:  coef = (a, rho), p = Exp(tau w) a + tau V(tau w) rho
Rows modelRows(VelocityModel m, const Eigen::Vector3d& w, double tau) {
  Rows A;
  if (m == VelocityModel::kConstantTwist) {
    A << so3Exp(tau * w), tau * so3LeftJacobian(tau * w);
  } else {
    A << Eigen::Matrix3d::Identity(), tau * Eigen::Matrix3d::Identity();
  }
  return A;
}

// d(velocity of the origin now) / d(coef)
Rows velocityRows(VelocityModel m, const Eigen::Vector3d& w) {
  Rows J;
  J << (m == VelocityModel::kConstantTwist ? hat(w) : Eigen::Matrix3d::Zero()), Eigen::Matrix3d::Identity();
  return J;
}

}  // namespace

Eigen::Vector3d ObjectVelocity::predict(double dt) const {
  if (!valid) return Eigen::Vector3d::Constant(NAN);
  return modelRows(model, w, dt) * coef;
}

ObjectVelocity fitObjectVelocity(const std::vector<StampedPose>& poses, const ObjectVelocityParams& params) {
  ObjectVelocity out;
  if (poses.empty()) return out;
  const StampedPose& now = poses.back();
  std::size_t first = poses.size() - 1;
  while (first > 0 && poses[first - 1].t >= now.t - params.window_s - kTimeEps) --first;
  const int n = static_cast<int>(poses.size() - first);
  out.poses = n;
  if (n < kMinVelocityPoses) return out;

  std::vector<double> tau(n);
  double tau_mean = 0;
  for (int i = 0; i < n; ++i) tau_mean += tau[i] = poses[first + i].t - now.t;
  tau_mean /= n;
  double sxx = 0;
  for (double x : tau) sxx += (x - tau_mean) * (x - tau_mean);
  if (!(sxx > 0)) return out;

  // 1. angular velocity: slope of the rotation vectors from now to each pose
  const Eigen::Matrix3d Rn_t = now.T.linear().transpose();
  std::vector<Eigen::Vector3d> phi(n);
  Eigen::Vector3d phi_mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) phi_mean += phi[i] = so3Log(poses[first + i].T.linear() * Rn_t);
  phi_mean /= n;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) w += (tau[i] - tau_mean) * (phi[i] - phi_mean);
  w /= sxx;
  const Eigen::Vector3d b = phi_mean - w * tau_mean;
  double rss_w = 0;
  for (int i = 0; i < n; ++i) rss_w += (phi[i] - b - w * tau[i]).squaredNorm();
  out.w = w;
  out.sigma_w = std::sqrt(rss_w / (3.0 * (n - 2)) / sxx);

  // 2. the origin's path given w
  struct PositionFit {
    VelocityModel model;
    Coef x;
    Eigen::Matrix<double, 6, 6> N_inv;
    double rss = 0;
    Eigen::Vector3d v;
  };
  auto fitPosition = [&](VelocityModel m, const Eigen::Vector3d& wm) {
    PositionFit f;
    f.model = m;
    std::vector<Rows> A(n);
    Eigen::Matrix<double, 6, 6> N = Eigen::Matrix<double, 6, 6>::Zero();
    Coef g = Coef::Zero();
    for (int i = 0; i < n; ++i) {
      A[i] = modelRows(m, wm, tau[i]);
      N += A[i].transpose() * A[i];
      g += A[i].transpose() * poses[first + i].T.translation();
    }
    f.N_inv = N.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
    f.x = f.N_inv * g;
    for (int i = 0; i < n; ++i) f.rss += (poses[first + i].T.translation() - A[i] * f.x).squaredNorm();
    f.v = velocityRows(m, wm) * f.x;
    return f;
  };
  std::optional<PositionFit> best;
  for (VelocityModel m : {VelocityModel::kConstantTwist, VelocityModel::kLinear}) {
    if (params.model != VelocityModel::kAuto && params.model != m) continue;
    PositionFit f = fitPosition(m, w);
    if (!best || f.rss < best->rss) best = std::move(f);
  }
  const PositionFit& f = *best;
  const Rows J = velocityRows(f.model, w);
  Eigen::Matrix3d cov_v = f.rss / (3.0 * n - 6.0) * J * f.N_inv * J.transpose();
  if (f.model == VelocityModel::kConstantTwist) {
    // plus the error of w carried into v (the curvature of the fitted arc): dv/dw numerically
    const double eps = 1e-6;
    Eigen::Matrix3d Jw;
    for (int k = 0; k < 3; ++k) Jw.col(k) = (fitPosition(f.model, w + eps * Eigen::Vector3d::Unit(k)).v - f.v) / eps;
    cov_v += out.sigma_w * out.sigma_w * Jw * Jw.transpose();
  }
  out.model = f.model;
  out.coef = f.x;
  out.position = f.x.head<3>();
  out.v = f.v;
  out.sigma_v = std::sqrt(std::max(0.0, cov_v.trace() / 3.0));
  out.valid = out.v.allFinite() && out.w.allFinite() && std::isfinite(out.sigma_v) && std::isfinite(out.sigma_w);
  return out;
}

ObjectVelocity ObjectVelocityTracker::add(double t, const SE3& T) {
  while (!window_.empty() && window_.back().t >= t - kTimeEps) window_.pop_back();
  // keep only what the window needs
  std::size_t drop = 0;
  while (drop < window_.size() && window_[drop].t < t - params_.window_s - kTimeEps) ++drop;
  window_.erase(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(drop));
  window_.push_back({t, T});
  return fitObjectVelocity(window_, params_);
}

std::string formatVelocityLine(double t, const ObjectVelocity& v) {
  char buf[256];
  if (!v.valid) {
    std::snprintf(buf, sizeof buf, "%.9f nan nan nan nan nan nan nan nan", t);
  } else {
    std::snprintf(buf, sizeof buf, "%.9f %.6g %.6g %.6g %.6g %.6g %.6g %.4g %.4g", t, v.v.x(), v.v.y(), v.v.z(),
                  v.w.x(), v.w.y(), v.w.z(), v.sigma_v, v.sigma_w);
  }
  return buf;
}

std::string formatPredictionLines(double t, const ObjectVelocity& v) {
  std::string out;
  char buf[160];
  for (double dt : kPredictionHorizons) {
    const Eigen::Vector3d p = v.predict(dt);
    if (!out.empty()) out += '\n';
    if (v.valid)
      std::snprintf(buf, sizeof buf, "%.9f %.1f %.9g %.9g %.9g", t, dt, p.x(), p.y(), p.z());
    else
      std::snprintf(buf, sizeof buf, "%.9f %.1f nan nan nan", t, dt);
    out += buf;
  }
  return out;
}

}  // namespace dymslam
