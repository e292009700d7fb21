// Object pose and motion metrics for one ground-truth object and its
// associated estimated object, on pose pairs of the same frames.
//
// The estimated object frame is an arbitrary frame rigidly attached to the
// object, so T_est(f) ≈ T_gt(f) * X for a constant offset X (object-frame
// change). solveObjectOffset finds X in least squares:
//   R_X = chordal mean of R_gt(f)^T R_est(f)      (nearest rotation of the sum),
//   t_X = mean of R_gt(f)^T (t_est(f) - t_gt(f))  (exact least squares, since
//         sum R^T R = N I).
// Then, per frame:
//   position error  = |t_est(f) - (T_gt(f) X).t|,
//   rotation error  = angle((R_gt(f) R_X)^T R_est(f)).
// Object motion (VDO-SLAM style, frame-to-frame, in the object frame), over
// pairs of consecutive frames (f-1, f) present in both:
//   M_gt  = inv(T_gt(f-1)) T_gt(f)
//   M_est = X inv(T_est(f-1)) T_est(f) inv(X)     (estimated motion, moved into
//           the ground-truth object frame)
//   E = inv(M_gt) M_est; translation error |E.t| (m), rotation error angle(E).
// Estimated poses are used as given, in the run's world (= first camera frame),
// without the camera alignment.
#pragma once

#include <optional>
#include <vector>

#include "dymslam/core/pose.h"

namespace dymslam {

struct ObjectPosePair {
  int frame = 0;
  SE3 gt = SE3::Identity();   // T_world_object (ground truth)
  SE3 est = SE3::Identity();  // T_world_object (estimate)
};

// X with est ≈ gt * X (identity for no pairs).
SE3 solveObjectOffset(const std::vector<ObjectPosePair>& pairs);

std::vector<double> objectPositionErrors(const std::vector<ObjectPosePair>& pairs, const SE3& X);
std::vector<double> objectRotationErrorsDeg(const std::vector<ObjectPosePair>& pairs, const SE3& X);

struct ObjectMotionError {
  std::optional<double> trans_rmse_m;
  std::optional<double> rot_rmse_deg;
  int pairs = 0;
};
// `pairs` sorted by frame; only consecutive frames (difference 1) are used.
ObjectMotionError objectMotionError(const std::vector<ObjectPosePair>& pairs, const SE3& X);

}  // namespace dymslam
