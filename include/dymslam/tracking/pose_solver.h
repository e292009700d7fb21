// Camera pose from 3D points and stereo observations: 3-point RANSAC (
// P3P) and robust Gauss-Newton on stereo reprojection residuals (u_l, v, u_r).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam {

struct PoseObservation {
  Eigen::Vector3d p_ref;     // 3D point in the reference frame (world)
  double u = 0, v = 0;       // left pixel
  double ur = -1;            // right column; < 0: monocular observation
  double weight = 1;         // RANSAC scoring weight (e.g. point reliability)
  bool stereo() const { return ur >= 0; }
};

struct PoseSolverOptions {
  int ransac_iterations = 150;
  double sigma_px = 1.0;
  double robust_scale = 2.0;  // Huber threshold, in sigmas
  int refine_rounds = 4;
  int refine_iterations = 8;
  int min_inliers = 15;
  std::uint32_t seed = 1;
  // With a prior: refine from it first and skip RANSAC when at least this fraction of the
  // observations end up inliers (> 1 disables the shortcut).
  double accept_prior_ratio = 0.7;
};

struct PoseEstimate {
  bool ok = false;
  SE3 T_cam_ref = SE3::Identity();
  std::vector<char> inliers;  // per observation
  int n_inliers = 0;
};

// Stereo projection of a camera-frame point: (u, v, u_right). False if behind the camera.
bool projectStereo(const StereoRig& rig, const Eigen::Vector3d& p_cam, Eigen::Vector3d* uvr);

// Residual r = observation - projection (2 rows for mono, 3 for stereo; the third row
// is zero for mono) and its Jacobian with respect to the left perturbation
// delta = (nu, omega): T <- [R(omega) | nu] * T, where R(omega) = exp([omega]x).
bool stereoResidual(const StereoRig& rig, const SE3& T_cam_ref, const PoseObservation& obs,
                    Eigen::Vector3d* residual, Eigen::Matrix<double, 3, 6>* jacobian);

// Applies the left perturbation above.
SE3 applyLeftPerturbation(const Eigen::Matrix<double, 6, 1>& delta, const SE3& T);

// Squared error normalised by sigma^2 (chi2); 3 dof for stereo, 2 for mono.
double chi2Error(const StereoRig& rig, const SE3& T_cam_ref, const PoseObservation& obs, double sigma_px);

// Rigid transform T with b_i ~ T * a_i (least squares, no scale); false if degenerate.
bool alignRigid(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, SE3* T);

// RANSAC over P3P samples (3D point -> left pixel), scored by weighted
// chi2 inliers over all observations; `prior` (if given) is tried as a hypothesis
// too. Then robust refinement. ok = false with fewer than min_inliers inliers.
// A prior that explains accept_prior_ratio of the observations is refined and returned
// without sampling.
PoseEstimate estimatePose(const StereoRig& rig, const std::vector<PoseObservation>& obs,
                          const PoseSolverOptions& options, const SE3* prior);

// Robust refinement from T_init: rounds of Huber Gauss-Newton on the current
// inliers, then reclassification of all observations by the chi2 thresholds.
PoseEstimate refinePose(const StereoRig& rig, const std::vector<PoseObservation>& obs,
                        const SE3& T_init, const PoseSolverOptions& options);

}  // namespace dymslam
