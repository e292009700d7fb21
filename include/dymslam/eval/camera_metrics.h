// Camera trajectory metrics on associated pose pairs (gt[i], est[i]), both
// T_world_camera with world = the first camera frame.
//
// Definitions (all RMSE = sqrt(mean(e^2))):
//  - alignment S (SE(3)): Umeyama on the camera positions without scale,
//    gt ≈ S * est (positions); when the positions are degenerate (fewer than 3
//    or collinear) the rotation is the chordal mean of R_gt R_est^T instead.
//  - ate_rmse_m: |t_gt - (S*T_est).t| RMSE (SE(3)-aligned ATE);
//    ate_rmse_unaligned_m: |t_gt - t_est| RMSE.
//  - rotation errors: RMS angle of R_gt^T R_est. The evaluation reports this
//    unaligned value as rot_rmse_deg (both worlds are the first camera frame)
//    and the one after the alignment, R_gt^T R_S R_est, as rot_rmse_aligned_deg.
//  - sim3_scale: the scale of a Sim(3) Umeyama alignment (information only).
//  - RPE between consecutive associated poses: E = inv(inv(G_i) G_j) inv(E_i) E_j;
//    rpe_trans_rmse_m = RMSE |E.t|, rpe_rot_rmse_deg = RMS angle(E).
//  - path_length_m: ground-truth path length over the associated poses;
//    ate_percent_of_path = 100 * ate_rmse_m / path_length_m.
//  - KITTI devkit t_rel (%) / r_rel (deg/100 m): segments of 100..800 m
//    starting every 10th pose; per segment E as for RPE between its ends,
//    t_err = |E.t| / len, r_err = angle(E) / len; mean over all segments.
//    Null when the path is shorter than the shortest segment.
#pragma once

#include <optional>
#include <vector>

#include "dymslam/core/pose.h"

namespace dymslam {

double rmse(const std::vector<double>& errors);

// S with gt ≈ S * est (see above). Requires gt.size() == est.size() >= 1.
SE3 alignSE3(const std::vector<SE3>& gt, const std::vector<SE3>& est);
// Scale of the Sim(3) Umeyama alignment of est positions to gt positions
// (nullopt when the positions are degenerate).
std::optional<double> sim3Scale(const std::vector<SE3>& gt, const std::vector<SE3>& est);

// Per-pose translation error |t_gt - (S*T_est).t| and rotation error (deg).
std::vector<double> translationErrors(const std::vector<SE3>& gt, const std::vector<SE3>& est,
                                      const SE3& S = SE3::Identity());
std::vector<double> rotationErrorsDeg(const std::vector<SE3>& gt, const std::vector<SE3>& est,
                                      const SE3& S = SE3::Identity());

struct RelativeError {
  std::optional<double> trans_rmse_m;
  std::optional<double> rot_rmse_deg;
  int pairs = 0;
};
RelativeError relativePoseError(const std::vector<SE3>& gt, const std::vector<SE3>& est);

double pathLength(const std::vector<SE3>& poses);

struct KittiRelativeError {
  std::optional<double> t_rel_percent;
  std::optional<double> r_rel_deg_per_100m;
  int segments = 0;
};
KittiRelativeError kittiRelativeError(const std::vector<SE3>& gt, const std::vector<SE3>& est, int step = 10);

}  // namespace dymslam
