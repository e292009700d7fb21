// Local bundle adjustment (Ceres, analytic stereo/mono reprojection Jacobians)
// over a sliding window of keyframes of one map. Thread-free: solve() works on a
// snapshot without holding any lock; run() takes the window, solves and commits
// the result under the map's lock, so other threads may take snapshots meanwhile.
#pragma once

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/mapping/map.h"

namespace dymslam {

struct BaParams {
  int window_size = 7;             // newest keyframes that move
  int max_iterations = 10;         // per pass
  double time_budget_ms = 0;       // wall-clock limit of both passes together; 0: none
  double huber_stereo = std::sqrt(7.815);  // Huber delta on the whitened residual (3-DoF chi2, 95 %)
  double huber_mono = std::sqrt(5.991);    // 2-DoF
  double chi2_stereo = 7.815;      // observations above are outliers (removed after the solve)
  double chi2_mono = 5.991;
  double disparity_weight = 0;     // > 0: stereo residuals (u_l, v, k * disparity), see StereoReprojectionCost
  bool second_pass = true;         // re-solve without the outliers (as ORB-SLAM)
  bool always_fix_oldest = false;  // fix the oldest window keyframe even when outside keyframes are fixed
  double min_depth = 1e-3;         // observations of points closer than this (or behind) are outliers
  int num_threads = 1;
  bool dense_schur = false;        // DENSE_SCHUR even where SuiteSparse is there (default: SPARSE_SCHUR,
                                   // DENSE_SCHUR only as the fallback without SuiteSparse)
  // Names every bad value.
  Status check() const;
};

// Soft constant-motion prior over three consecutive keyframes a, b, c (equal time steps):
// the body poses B_k = A_k * T_kf_world(k) should move by the same body-frame motion
// from a to b as from b to c. With the object's frame as the map's world and
// A_k = T_world_camera(k), B_k is the object's world pose (a constant turn rate and speed
// along its own axes). Residual: the rotation (rad) / sigma_rot_rad and the translation (m) /
// sigma_trans_m of (B_a^-1 B_b)^-1 (B_b^-1 B_c).
struct MotionPrior {
  KeyframeId a, b, c;
  SE3 A_a = SE3::Identity(), A_b = SE3::Identity(), A_c = SE3::Identity();
  double sigma_rot_rad = 0.02;
  double sigma_trans_m = 0.02;
};

// A measured relative pose of keyframes a and b: Z_ab = T_kf_world(a) * T_kf_world(b)^-1 (for an
// object's window: its motion between the two frames, from direct image alignment). Residual:
// the rotation / sigma_rot_rad and translation / sigma_trans_m of T_a^-1 * Z_ab * T_b, in the
// map's world frame.
struct RelativePosePrior {
  KeyframeId a, b;
  SE3 Z_ab = SE3::Identity();
  double sigma_rot_rad = 0.01;
  double sigma_trans_m = 0.01;
};

struct BaResult {
  int iterations = 0;          // Ceres iterations, both passes
  double initial_cost = 0;     // Ceres cost (robustified) before the first pass
  double final_cost = 0;       // after the last pass (the second pass lacks the outliers)
  double time_ms = 0;          // wall-clock time of solve()
  int keyframes_optimised = 0;
  int keyframes_fixed = 0;
  int points_optimised = 0;
  int observations = 0;        // residuals of the first pass
  int outliers_removed = 0;    // observations marked outlier (erased by run())
  bool aborted = false;        // the abort flag cut the solve short
  bool sparse = false;         // SPARSE_SCHUR (SuiteSparse) was used, else DENSE_SCHUR
  std::string termination;     // Ceres' message of the last pass
};

class LocalBundleAdjuster {
 public:
  LocalBundleAdjuster(const StereoRig& rig, BaParams params);

  // Optimises `window` (as from Map::localWindow): every keyframe not in window.fixed
  // moves, except the oldest window keyframe when nothing else fixes the gauge (or
  // always_fix_oldest); every point with a stereo or >= 2 observations moves.
  // `abort` (may be null) is polled after every iteration: when set, the solve stops
  // with the state of the last accepted iteration. Fills `commit` (if not null) with the
  // new poses / points and the outlier observations to erase. `priors` (may be null) add
  // constant-motion terms between window keyframes (priors naming keyframes outside the
  // window, or with a sigma <= 0, are skipped); `relative` (may be null) measured relative
  // poses, skipped alike.
  BaResult solve(const MapSnapshot& window, const std::atomic<bool>* abort, MapCommit* commit,
                 const std::vector<MotionPrior>* priors = nullptr,
                 const std::vector<RelativePosePrior>* relative = nullptr) const;

  // localWindow(window_size) of `map`, solve, commit (under the map's lock). Edits to the
  // map between the two are kept, except the poses / positions the solve overwrites.
  BaResult run(Map& map, const std::atomic<bool>* abort = nullptr) const;

  const BaParams& params() const { return params_; }

 private:
  StereoRig rig_;
  BaParams params_;
};

}  // namespace dymslam
