#include <algorithm>

#include "dymslam/eval/association.h"
#include "dymslam/eval/camera_metrics.h"
#include "dymslam/eval/evaluate.h"

namespace dymslam {

CameraResult evaluateCamera(const Trajectory& est, const Trajectory& gt, double tolerance) {
  CameraResult r;
  r.gt_frames = static_cast<int>(gt.size());
  r.est_poses = static_cast<int>(est.size());
  std::vector<double> et, gtt;
  for (const auto& p : est) et.push_back(p.t);
  for (const auto& p : gt) gtt.push_back(p.t);
  const auto matches = associateByTime(et, gtt, tolerance);
  r.matched = static_cast<int>(matches.size());
  r.gt_frames_without_estimate = r.gt_frames - r.matched;
  if (matches.empty()) return r;
  std::vector<SE3> G, E;
  for (const auto& m : matches) {
    G.push_back(gt[m.gt].T);
    E.push_back(est[m.est].T);
    r.t.push_back(gt[m.gt].t);
  }
  r.alignment = alignSE3(G, E);
  r.ate_error_m = translationErrors(G, E, r.alignment);
  r.ate_rmse_m = rmse(r.ate_error_m);
  r.ate_rmse_unaligned_m = rmse(translationErrors(G, E));
  // Both trajectories share the world frame (the first camera), so the rotation
  // error needs no alignment; the aligned value is skewed on short or straight
  // paths, where positions fix the alignment's rotation poorly.
  r.rot_rmse_deg = rmse(rotationErrorsDeg(G, E));
  r.rot_rmse_aligned_deg = rmse(rotationErrorsDeg(G, E, r.alignment));
  r.sim3_scale = sim3Scale(G, E);
  const RelativeError rpe = relativePoseError(G, E);
  r.rpe_trans_rmse_m = rpe.trans_rmse_m;
  r.rpe_rot_rmse_deg = rpe.rot_rmse_deg;
  r.path_length_m = pathLength(G);
  if (r.path_length_m > 0) r.ate_percent_of_path = 100.0 * *r.ate_rmse_m / r.path_length_m;
  const KittiRelativeError k = kittiRelativeError(G, E);
  r.t_rel_percent = k.t_rel_percent;
  r.r_rel_deg_per_100m = k.r_rel_deg_per_100m;
  for (size_t i = 0; i < G.size(); ++i) {
    r.gt_pos.push_back(G[i].translation());
    r.est_pos_aligned.push_back(r.alignment * E[i].translation());
  }
  return r;
}

}  // namespace dymslam
