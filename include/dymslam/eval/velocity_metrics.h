// Velocity and prediction metrics of one estimated object (objects/<id>/velocity.txt and
// prediction.txt) against its ground-truth object.
//
// The estimated object frame is offset from the true one by a constant X (T_est ≈ T_gt X, see
// object_metrics.h), so the estimated origin is the point x = X.t of the true object frame; its
// true world position at time t is T_gt(t) x. The linear velocity is scored against the true
// velocity of that point, the prediction against its true position:
//   true twist at GT frame f, by a central difference in SE(3) (exact at constant twist):
//     xi(f) = log(T_gt(f+1) T_gt(f-1)^-1) / (t(f+1) - t(f-1)) = (rho, w)   (world frame)
//     true velocity of the point  v(f) = w x (T_gt(f) x) + rho, angular velocity w;
//     frames f-1 and f+1 must both have the object;
//   velocity error = |v_est - v(f)|, angular error = |w_est - w(f)| (deg/s), RMSE over the
//     velocity.txt lines matched to a GT frame by time that have finite values and a true twist;
//   true position at t + t_ahead: T_gt interpolated at constant twist between the two GT
//     frames around it (consecutive frames of the object; a GT time within 1 us is taken as
//     is), prediction error = |p_pred - T_gt(t + t_ahead) x|, RMSE per horizon over the
//     prediction.txt lines with finite values where that truth exists.
// The sigmas are summarised as the RMS of sqrt(3) sigma (the expected error norm for isotropic
// errors of that per-component sigma), for comparison with the RMSEs.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "dymslam/core/pose.h"
#include "dymslam/eval/run_output.h"
#include "dymslam/trajectory/ground_truth.h"

namespace dymslam {

struct ObjectVelocityScore {
  int velocity_frames = 0;
  std::optional<double> velocity_rmse_mps, angular_velocity_rmse_dps;
  std::optional<double> velocity_sigma_rms_mps, angular_velocity_sigma_rms_dps;  // sqrt(3) sigma, RMS
  std::map<double, int> prediction_frames;                    // t_ahead -> lines scored
  std::map<double, std::optional<double>> prediction_rmse_m;  // t_ahead -> RMSE
};

// `obs`: the GT object's observations sorted by frame; X: T_est ≈ T_gt X; tolerance (s) for
// matching times to GT frames. `horizons`: the t_ahead values to score (others are ignored).
ObjectVelocityScore scoreObjectVelocity(const std::vector<ObjectObservation>& obs,
                                        const std::vector<VelocityRow>& velocity,
                                        const std::vector<PredictionRow>& prediction, const SE3& X,
                                        double tolerance, const std::vector<double>& horizons = {0.5, 1.0});

// The true world-frame twist (rho, w) of the object at obs[k] by the central difference above;
// nullopt at the ends or where a neighbouring frame is missing.
std::optional<Eigen::Matrix<double, 6, 1>> centralTwist(const std::vector<ObjectObservation>& obs, std::size_t k);

// T_gt at time t: an observation within `tolerance`, else interpolated at constant twist between
// consecutive frames around t; nullopt where there is none.
std::optional<SE3> poseAtTime(const std::vector<ObjectObservation>& obs, double t, double tolerance);

}  // namespace dymslam
