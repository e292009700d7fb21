#include "dymslam/mapping/local_bundle_adjuster.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <memory>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>

#include "motion_prior_cost.h"
#include "reprojection_cost.h"

namespace dymslam {
namespace {

using mapping_internal::MonoReprojectionCost;
using mapping_internal::PinholeStereo;
using mapping_internal::StereoReprojectionCost;
using Clock = std::chrono::steady_clock;

constexpr int kMinFixedObservations = 10;  // fewer from fixed keyframes: the gauge is not fixed

class AbortCallback final : public ceres::IterationCallback {
 public:
  AbortCallback(const std::atomic<bool>* flag, bool* fired) : flag_(flag), fired_(fired) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (flag_ && flag_->load(std::memory_order_relaxed)) {
      *fired_ = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* flag_;
  bool* fired_;
};

struct Residual {
  int pose = 0;   // index into poses
  int point = 0;  // index into points
  KeyframeId kf;
  MapPointId pt;
  Observation obs;
  bool outlier = false;  // left out of the next pass; erased after the solve
  bool invalid = false;  // behind the camera at the start: an outlier for good
};

double elapsedMs(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

Status BaParams::check() const {
  std::vector<std::string> e;
  auto need = [&](bool ok, const char* what) {
    if (!ok) e.push_back(what);
  };
  need(window_size >= 1 && window_size <= 1000, "window_size must be in [1, 1000]");
  need(max_iterations >= 1 && max_iterations <= 1000, "max_iterations must be in [1, 1000]");
  need(std::isfinite(time_budget_ms) && time_budget_ms >= 0, "time_budget_ms must be >= 0 (0: no limit)");
  need(std::isfinite(huber_stereo) && huber_stereo > 0, "huber_stereo must be > 0");
  need(std::isfinite(huber_mono) && huber_mono > 0, "huber_mono must be > 0");
  need(std::isfinite(chi2_stereo) && chi2_stereo > 0, "chi2_stereo must be > 0");
  need(std::isfinite(chi2_mono) && chi2_mono > 0, "chi2_mono must be > 0");
  need(std::isfinite(min_depth) && min_depth > 0, "min_depth must be > 0");
  need(std::isfinite(disparity_weight) && disparity_weight >= 0, "disparity_weight must be >= 0 (0: u_r residual)");
  need(num_threads >= 1 && num_threads <= 64, "num_threads must be in [1, 64]");
  if (e.empty()) return Status::Ok();
  std::string m = "bad bundle adjustment settings: ";
  for (std::size_t i = 0; i < e.size(); ++i) m += (i ? "; " : "") + e[i];
  return Error{m};
}

LocalBundleAdjuster::LocalBundleAdjuster(const StereoRig& rig, BaParams params)
    : rig_(rig), params_(std::move(params)) {}

BaResult LocalBundleAdjuster::solve(const MapSnapshot& w, const std::atomic<bool>* abort, MapCommit* commit,
                                    const std::vector<MotionPrior>* priors,
                                    const std::vector<RelativePosePrior>* relative) const {
  const Clock::time_point t0 = Clock::now();
  BaResult r;
  const PinholeStereo cam{rig_.fx, rig_.fy, rig_.cx, rig_.cy, rig_.bf()};

  // ---- parameters: T_kf_world as [q | t] per keyframe, p_world per point ----
  std::vector<KeyframeId> kf_ids;
  std::vector<std::array<double, 7>> poses;
  std::unordered_map<KeyframeId, int> kf_index;
  KeyframeId oldest_window;
  for (const auto& [id, kf] : w.keyframes) {
    if (!w.isFixed(id) && !oldest_window.valid()) oldest_window = id;
    const SE3 T_kw = kf.T_world_kf.inverse();
    Eigen::Quaterniond q(T_kw.rotation());
    q.normalize();
    kf_index[id] = static_cast<int>(poses.size());
    kf_ids.push_back(id);
    poses.push_back({q.x(), q.y(), q.z(), q.w(), T_kw.translation().x(), T_kw.translation().y(),
                     T_kw.translation().z()});
  }
  if (!oldest_window.valid()) {
    r.termination = "no keyframe to optimise";
    r.time_ms = elapsedMs(t0);
    return r;
  }
  std::vector<MapPointId> pt_ids;
  std::vector<std::array<double, 3>> points;
  std::unordered_map<MapPointId, int> pt_index;
  for (const auto& [id, p] : w.points) {
    pt_index[id] = static_cast<int>(points.size());
    pt_ids.push_back(id);
    points.push_back({p.p_world.x(), p.p_world.y(), p.p_world.z()});
  }

  // ---- residuals; observations in front of the camera only ----
  std::vector<Residual> res;
  std::vector<int> pt_stereo(points.size(), 0), pt_valid(points.size(), 0);
  for (const auto& [id, kf] : w.keyframes) {
    const int pi = kf_index.at(id);
    for (const Observation& o : kf.observations) {
      auto it = pt_index.find(o.point);
      if (it == pt_index.end()) continue;
      Residual x{pi, it->second, id, o.point, o, false, false};
      Eigen::Vector3d pc;
      mapping_internal::transformPoint(poses[pi].data(), points[it->second].data(), pc.data(), nullptr, nullptr);
      if (!(pc.z() >= params_.min_depth) || !(o.sigma > 0)) {
        x.outlier = x.invalid = true;
      } else {
        ++pt_valid[it->second];
        if (o.stereo()) ++pt_stereo[it->second];
      }
      res.push_back(x);
    }
  }
  std::vector<bool> pt_used(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) pt_used[i] = pt_stereo[i] >= 1 || pt_valid[i] >= 2;
  // Observations of points left out neither move anything nor count as outliers.
  res.erase(std::remove_if(res.begin(), res.end(), [&](const Residual& x) { return !pt_used[x.point]; }),
            res.end());

  // ---- gauge ----
  std::vector<bool> fixed(poses.size(), false);
  int fixed_obs = 0;
  for (std::size_t i = 0; i < kf_ids.size(); ++i) fixed[i] = w.isFixed(kf_ids[i]);
  for (const Residual& x : res)
    if (!x.outlier && fixed[x.pose]) ++fixed_obs;
  if (params_.always_fix_oldest || fixed_obs < kMinFixedObservations) fixed[kf_index.at(oldest_window)] = true;

  const bool sparse = !params_.dense_schur && ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE);
  r.sparse = sparse;
  auto huber_stereo = std::make_unique<ceres::HuberLoss>(params_.huber_stereo);
  auto huber_mono = std::make_unique<ceres::HuberLoss>(params_.huber_mono);
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> manifold{
      ceres::EigenQuaternionManifold(), ceres::EuclideanManifold<3>()};

  bool abort_fired = false;
  AbortCallback callback(abort, &abort_fired);
  std::vector<bool> pose_used(poses.size(), false), point_used(points.size(), false);

  auto pass = [&](bool robust, bool first) {
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    int n = 0;
    for (const Residual& x : res) {
      if (x.outlier) continue;
      double* pose = poses[x.pose].data();
      double* point = points[x.point].data();
      if (x.obs.stereo()) {
        problem.AddResidualBlock(
            new StereoReprojectionCost(cam, Eigen::Vector3d(x.obs.u_l, x.obs.v, x.obs.u_r), x.obs.sigma,
                                       params_.disparity_weight),
            robust ? huber_stereo.get() : nullptr, pose, point);
      } else {
        problem.AddResidualBlock(new MonoReprojectionCost(cam, Eigen::Vector2d(x.obs.u_l, x.obs.v), x.obs.sigma),
                                 robust ? huber_mono.get() : nullptr, pose, point);
      }
      if (!pose_used[x.pose]) {
        pose_used[x.pose] = true;
        problem.SetManifold(pose, &manifold);
      }
      point_used[x.point] = true;
      ++n;
    }
    if (first) r.observations = n;
    if (n == 0) return false;
    if (priors) {
      for (const MotionPrior& mp : *priors) {
        const auto ia = kf_index.find(mp.a), ib = kf_index.find(mp.b), ic = kf_index.find(mp.c);
        if (ia == kf_index.end() || ib == kf_index.end() || ic == kf_index.end()) continue;
        if (!(mp.sigma_rot_rad > 0) || !(mp.sigma_trans_m > 0)) continue;
        const int idx[3] = {ia->second, ib->second, ic->second};
        problem.AddResidualBlock(
            mapping_internal::makeMotionPriorCost(mp.A_a, mp.A_b, mp.A_c, mp.sigma_rot_rad, mp.sigma_trans_m), nullptr,
            poses[idx[0]].data(), poses[idx[1]].data(), poses[idx[2]].data());
        for (int pi : idx) {
          if (!problem.HasManifold(poses[pi].data())) problem.SetManifold(poses[pi].data(), &manifold);
          pose_used[pi] = true;
        }
      }
    }
    if (relative) {
      for (const RelativePosePrior& rp : *relative) {
        const auto ia = kf_index.find(rp.a), ib = kf_index.find(rp.b);
        if (ia == kf_index.end() || ib == kf_index.end()) continue;
        if (!(rp.sigma_rot_rad > 0) || !(rp.sigma_trans_m > 0)) continue;
        problem.AddResidualBlock(mapping_internal::makeRelativePoseCost(rp.Z_ab, rp.sigma_rot_rad, rp.sigma_trans_m),
                                 nullptr, poses[ia->second].data(), poses[ib->second].data());
        for (int pi : {ia->second, ib->second}) {
          if (!problem.HasManifold(poses[pi].data())) problem.SetManifold(poses[pi].data(), &manifold);
          pose_used[pi] = true;
        }
      }
    }
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (!problem.HasParameterBlock(poses[i].data())) continue;
      if (!problem.HasManifold(poses[i].data())) problem.SetManifold(poses[i].data(), &manifold);
      if (fixed[i]) problem.SetParameterBlockConstant(poses[i].data());
      ordering->AddElementToGroup(poses[i].data(), 1);
    }
    for (std::size_t i = 0; i < points.size(); ++i)
      if (problem.HasParameterBlock(points[i].data())) ordering->AddElementToGroup(points[i].data(), 0);

    ceres::Solver::Options so;
    so.linear_solver_type = sparse ? ceres::SPARSE_SCHUR : ceres::DENSE_SCHUR;
    if (sparse) so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    so.linear_solver_ordering = ordering;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.max_num_iterations = params_.max_iterations;
    so.num_threads = params_.num_threads;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.update_state_every_iteration = true;  // an abort keeps the last accepted state
    so.callbacks.push_back(&callback);
    if (params_.time_budget_ms > 0) {
      const double left_ms = params_.time_budget_ms - elapsedMs(t0);
      if (left_ms <= 0) return false;
      so.max_solver_time_in_seconds = left_ms * 1e-3;
    }
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (first) r.initial_cost = summary.initial_cost;
    r.final_cost = summary.final_cost;
    r.iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
    r.termination = summary.message;
    return true;
  };

  // Marks the observations whose chi2 at the current state exceeds the threshold; the last
  // classification (final = true) also takes back earlier outliers that now fit.
  auto classify = [&](bool final) {
    int n_out = 0;
    for (Residual& x : res) {
      if (x.invalid || (x.outlier && !final)) continue;
      double e[3];
      const double* params[2] = {poses[x.pose].data(), points[x.point].data()};
      Eigen::Vector3d pc;
      mapping_internal::transformPoint(params[0], params[1], pc.data(), nullptr, nullptr);
      bool ok = pc.z() >= params_.min_depth;
      double chi2 = 0;
      if (ok && x.obs.stereo()) {
        StereoReprojectionCost c(cam, Eigen::Vector3d(x.obs.u_l, x.obs.v, x.obs.u_r), x.obs.sigma,
                                 params_.disparity_weight);
        ok = c.Evaluate(params, e, nullptr);
        chi2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        ok = ok && chi2 <= params_.chi2_stereo;
      } else if (ok) {
        MonoReprojectionCost c(cam, Eigen::Vector2d(x.obs.u_l, x.obs.v), x.obs.sigma);
        ok = c.Evaluate(params, e, nullptr);
        chi2 = e[0] * e[0] + e[1] * e[1];
        ok = ok && chi2 <= params_.chi2_mono;
      }
      x.outlier = !ok;
      if (!ok) ++n_out;
    }
    return n_out;
  };

  if (pass(true, true)) {
    const int n_out = classify(false);
    if (params_.second_pass && n_out > 0 && !abort_fired) pass(false, false);
    classify(true);
  }
  r.aborted = abort_fired;

  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!pose_used[i]) continue;
    if (fixed[i]) {
      ++r.keyframes_fixed;
      continue;
    }
    ++r.keyframes_optimised;
    if (commit) {
      const Eigen::Map<const Eigen::Quaterniond> q(poses[i].data());
      SE3 T_kw = SE3::Identity();
      T_kw.linear() = q.normalized().toRotationMatrix();
      T_kw.translation() = Eigen::Vector3d(poses[i][4], poses[i][5], poses[i][6]);
      commit->poses.emplace_back(kf_ids[i], T_kw.inverse());
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!point_used[i]) continue;
    ++r.points_optimised;
    if (commit) commit->points.emplace_back(pt_ids[i], Eigen::Vector3d(points[i][0], points[i][1], points[i][2]));
  }
  for (const Residual& x : res) {
    if (!x.outlier) continue;
    ++r.outliers_removed;
    if (commit) commit->erase_observations.emplace_back(x.kf, x.pt);
  }
  r.time_ms = elapsedMs(t0);
  return r;
}

BaResult LocalBundleAdjuster::run(Map& map, const std::atomic<bool>* abort) const {
  const MapSnapshot window = map.localWindow(params_.window_size);
  MapCommit commit;
  BaResult r = solve(window, abort, &commit);
  map.commit(commit);
  return r;
}

}  // namespace dymslam
