#include "dymslam/tracking/pose_solver.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace dymslam {
namespace {

constexpr double kChi2Stereo = 7.815;  // 95 %, 3 dof
constexpr double kChi2Mono = 5.991;    // 95 %, 2 dof
constexpr int kMinRansacIterations = 40;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

bool isInlier(const StereoRig& rig, const SE3& T, const PoseObservation& o, double sigma) {
  const double e = chi2Error(rig, T, o, sigma);
  return e < (o.stereo() ? kChi2Stereo : kChi2Mono);
}

}  // namespace

bool projectStereo(const StereoRig& rig, const Eigen::Vector3d& p, Eigen::Vector3d* uvr) {
  if (!(p.z() > 1e-6)) return false;
  const double iz = 1.0 / p.z();
  const double u = rig.fx * p.x() * iz + rig.cx;
  (*uvr) << u, rig.fy * p.y() * iz + rig.cy, u - rig.bf() * iz;
  return true;
}

bool stereoResidual(const StereoRig& rig, const SE3& T, const PoseObservation& obs, Eigen::Vector3d* r,
                    Eigen::Matrix<double, 3, 6>* J) {
  const Eigen::Vector3d p = T * obs.p_ref;
  Eigen::Vector3d proj;
  if (!projectStereo(rig, p, &proj)) return false;
  (*r) << obs.u - proj.x(), obs.v - proj.y(), obs.stereo() ? obs.ur - proj.z() : 0.0;
  if (J) {
    const double iz = 1.0 / p.z(), iz2 = iz * iz;
    Eigen::Matrix3d dproj_dp;
    dproj_dp << rig.fx * iz, 0, -rig.fx * p.x() * iz2,  //
        0, rig.fy * iz, -rig.fy * p.y() * iz2,            //
        rig.fx * iz, 0, -(rig.fx * p.x() - rig.bf()) * iz2;
    if (!obs.stereo()) dproj_dp.row(2).setZero();
    // p' = R(omega) p + nu  =>  dp/dnu = I, dp/domega = -[p]x
    Eigen::Matrix<double, 3, 6> dp_ddelta;
    dp_ddelta.leftCols<3>().setIdentity();
    dp_ddelta.rightCols<3>() = -skew(p);
    *J = -dproj_dp * dp_ddelta;  // residual = obs - proj
  }
  return true;
}

SE3 applyLeftPerturbation(const Eigen::Matrix<double, 6, 1>& delta, const SE3& T) {
  SE3 D = SE3::Identity();
  const Eigen::Vector3d w = delta.tail<3>();
  const double angle = w.norm();
  if (angle > 1e-12) D.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  D.translation() = delta.head<3>();
  SE3 out = D * T;
  out.linear() = nearestRotation(out.linear());
  return out;
}

double chi2Error(const StereoRig& rig, const SE3& T, const PoseObservation& obs, double sigma) {
  Eigen::Vector3d r;
  if (!stereoResidual(rig, T, obs, &r, nullptr)) return 1e30;
  return r.squaredNorm() / (sigma * sigma);
}

bool alignRigid(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, SE3* T) {
  const std::size_t n = a.size();
  if (n < 3 || b.size() != n) return false;
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= double(n);
  mb /= double(n);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  double spread = 0;
  for (std::size_t i = 0; i < n; ++i) {
    S += (b[i] - mb) * (a[i] - ma).transpose();
    spread += (a[i] - ma).squaredNorm();
  }
  if (spread < 1e-8) return false;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (sv(1) < 1e-9 * std::max(1.0, sv(0))) return false;  // collinear
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  T->setIdentity();
  T->linear() = R;
  T->translation() = mb - R * ma;
  return true;
}

PoseEstimate refinePose(const StereoRig& rig, const std::vector<PoseObservation>& obs, const SE3& T_init,
                        const PoseSolverOptions& opt) {
  PoseEstimate est;
  est.T_cam_ref = T_init;
  const std::size_t n = obs.size();
  est.inliers.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) est.inliers[i] = isInlier(rig, T_init, obs[i], opt.sigma_px);
  const double inv_s2 = 1.0 / (opt.sigma_px * opt.sigma_px);
  const double huber = opt.robust_scale;  // in sigmas
  SE3 T = T_init;
  for (int round = 0; round < opt.refine_rounds; ++round) {
    for (int it = 0; it < opt.refine_iterations; ++it) {
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      int used = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!est.inliers[i]) continue;
        Eigen::Vector3d r;
        Eigen::Matrix<double, 3, 6> J;
        if (!stereoResidual(rig, T, obs[i], &r, &J)) continue;
        const double e = std::sqrt(r.squaredNorm() * inv_s2);
        const double w = (e <= huber ? 1.0 : huber / e) * inv_s2;
        H.noalias() += w * J.transpose() * J;
        g.noalias() += w * J.transpose() * r;
        ++used;
      }
      if (used < 3) break;
      // Gauss-Newton step on r(delta) ~ r + J delta.
      const Eigen::Matrix<double, 6, 1> delta = H.ldlt().solve(-g);
      if (!delta.allFinite()) break;
      T = applyLeftPerturbation(delta, T);
      if (delta.squaredNorm() < 1e-12) break;  // converged (~1e-6 m / rad)
    }
    for (std::size_t i = 0; i < n; ++i) est.inliers[i] = isInlier(rig, T, obs[i], opt.sigma_px);
  }
  est.T_cam_ref = T;
  est.n_inliers = static_cast<int>(std::count(est.inliers.begin(), est.inliers.end(), 1));
  est.ok = est.n_inliers >= opt.min_inliers;
  return est;
}

PoseEstimate estimatePose(const StereoRig& rig, const std::vector<PoseObservation>& obs,
                          const PoseSolverOptions& opt, const SE3* prior) {
  PoseEstimate fail;
  fail.inliers.assign(obs.size(), 0);
  if (prior) fail.T_cam_ref = *prior;
  if (prior && opt.accept_prior_ratio <= 1.0 && !obs.empty()) {
    PoseEstimate from_prior = refinePose(rig, obs, *prior, opt);
    if (from_prior.ok && from_prior.n_inliers >= opt.accept_prior_ratio * static_cast<double>(obs.size()))
      return from_prior;
  }
  std::vector<int> sample_idx(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) sample_idx[i] = static_cast<int>(i);
  const cv::Matx33d K(rig.fx, 0, rig.cx, 0, rig.fy, rig.cy, 0, 0, 1);
  double total_weight = 0;
  for (const auto& o : obs) total_weight += o.weight;
  // Weighted inlier count; stops early (returns a lower bound) once `to_beat` is out of reach.
  auto score = [&](const SE3& T, double to_beat) {
    double s = 0, left = total_weight;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      left -= obs[i].weight;
      if (isInlier(rig, T, obs[i], opt.sigma_px)) s += obs[i].weight;
      else if (s + left <= to_beat) return s;
    }
    return s;
  };
  double best_score = -1;
  SE3 best_T = prior ? *prior : SE3::Identity();
  if (prior) best_score = score(*prior, -1.0);
  if (sample_idx.size() >= 3) {
    std::mt19937 rng(opt.seed);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(sample_idx.size()) - 1);
    int max_iterations = opt.ransac_iterations;
    for (int it = 0; it < max_iterations; ++it) {
      int s[3];
      s[0] = pick(rng);
      do s[1] = pick(rng); while (s[1] == s[0]);
      do s[2] = pick(rng); while (s[2] == s[0] || s[2] == s[1]);
      cv::Mat object(3, 3, CV_64F), image(3, 2, CV_64F);
      for (int k = 0; k < 3; ++k) {
        const PoseObservation& o = obs[sample_idx[s[k]]];
        for (int c = 0; c < 3; ++c) object.at<double>(k, c) = o.p_ref(c);
        image.at<double>(k, 0) = o.u;
        image.at<double>(k, 1) = o.v;
      }
      std::vector<cv::Mat> rvecs, tvecs;
      int n_sol = 0;
      try {
        n_sol = cv::solveP3P(object, image, K, cv::noArray(), rvecs, tvecs, cv::SOLVEPNP_AP3P);
      } catch (const cv::Exception&) {
        n_sol = 0;  // degenerate sample
      }
      for (int k = 0; k < n_sol; ++k) {
        cv::Mat Rm;
        cv::Rodrigues(rvecs[k], Rm);
        SE3 T = SE3::Identity();
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) T.linear()(r, c) = Rm.at<double>(r, c);
          T.translation()(r) = tvecs[k].at<double>(r);
        }
        if (!T.matrix().allFinite()) continue;
        // T(1,1) pre-test: one more random observation must agree before the full score.
        if (!isInlier(rig, T, obs[sample_idx[pick(rng)]], opt.sigma_px)) continue;
        const double sc = score(T, best_score);
        if (sc > best_score) {
          best_score = sc;
          best_T = T;
          // Adaptive stop (99.9 % confidence of an all-inlier sample), never before
          // kMinRansacIterations: moving objects make the inlier ratio estimate optimistic.
          const double w = std::min(0.999, best_score / std::max(1e-9, total_weight));
          const double kk = std::log(1e-3) / std::log(1.0 - w * w * w);
          max_iterations =
              std::max(std::min(opt.ransac_iterations, kMinRansacIterations), std::min(opt.ransac_iterations, static_cast<int>(kk) + 1));
        }
      }
    }
  }
  if (best_score < 0) return fail;
  PoseEstimate est = refinePose(rig, obs, best_T, opt);
  return est;
}

}  // namespace dymslam
