// Constant-motion prior between three consecutive keyframes, and a measured relative pose (internal to dymslam_mapping;
// includes Ceres). See MotionPrior in local_bundle_adjuster.h.
#pragma once

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "dymslam/core/pose.h"

namespace dymslam {
namespace mapping_internal {

// Residual (6) = [log(R_E) / sigma_rot, t_E / sigma_trans] of E = (B_a^-1 B_b)^-1 (B_b^-1 B_c),
// B_k = A_k * T_k with T_k = T_kf_world of the three pose blocks ([qx qy qz qw tx ty tz]).
ceres::CostFunction* makeMotionPriorCost(const SE3& A_a, const SE3& A_b, const SE3& A_c, double sigma_rot_rad,
                                         double sigma_trans_m);

// Residual (6) = [log(R_E) / sigma_rot, t_E / sigma_trans] of E = T_a^-1 * Z_ab * T_b for the
// pose blocks T_a, T_b (T_kf_world) and a measured Z_ab = T_a * T_b^-1: E is in the world
// (map) frame, so a turn about a point far from the cameras does not read as a shift.
ceres::CostFunction* makeRelativePoseCost(const SE3& Z_ab, double sigma_rot_rad, double sigma_trans_m);

}  // namespace mapping_internal
}  // namespace dymslam
