// Parameters of the stereo tracking front-end (visual odometry).
#pragma once

#include <cstdint>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/result.h"

namespace dymslam {

struct TrackerParams {
  // --- features (FAST corners bucketed on a grid, upright ORB descriptors) ---
  int n_features = 2000;       // target number of features per image (small objects need the density)
  int grid_cols = 16;          // bucketing grid
  int grid_rows = 9;
  int fast_threshold = 20;     // strong corners; weaker ones fill cells that lack strong ones
  int fast_min_threshold = 7;  // weakest corner FAST detects
  int border = 20;             // pixels kept free at the image border (>= ORB patch radius 15 + 1)
  // Moving objects get denser features: in the box of the features labelled with an object in
  // the frame before (grown by focus_margin_px), one more corner per focus_cell_px square
  // cell (0: off). An object is small against the grid's cells, so its share of the
  // features is small, and its motion is found from few of them.
  int focus_cell_px = 0;
  int focus_margin_px = 8;

  // --- stereo matching along rows ---
  double stereo_row_band = 2.0;      // |v_left - v_right| tolerance (px)
  int stereo_max_hamming = 60;       // descriptor distance threshold
  double stereo_ratio = 0.9;         // best / second best (0 disables)
  int stereo_sad_half_window = 5;    // SAD patch = (2w+1)^2
  int stereo_sad_search = 4;         // +- px around the descriptor match
  // Left features without a descriptor match: direct SAD search along the row (0: off),
  // accepted when the best cost is below this share of the best one more than 1 px away.
  double stereo_search_uniqueness = 0.7;
  double min_depth = 0.3;            // metres
  double max_depth = 40.0;           // metres

  // --- temporal association with the previous frame ---
  double temporal_radius = 16.0;     // search radius around the predicted position (px)
  // A matched feature is moved to where the previous frame's patch aligns (Lucas-Kanade in a
  // (2w+1)^2 window, w = temporal_klt_half_window; 0: off), when that is within
  // temporal_klt_max_shift_px of the detected corner: tracks follow sub-pixel motion.
  int temporal_klt_half_window = 0;
  double temporal_klt_max_shift_px = 1.0;
  int temporal_max_hamming = 60;
  double temporal_ratio = 0.85;      // best / second best (0 disables)
  double far_depth = 20.0;           // depth assumed for predicting features without depth
  // Track recovery: a feature with no match in the previous frame continues a track that
  // ended up to this many frames before (2 at least; 0: off), found around where the
  // predicted camera pose puts that track's last 3D point (within track_recovery_radius_px;
  // the temporal descriptor tests; tracks labelled with an object are not continued). Corners the detector misses in one frame (shading on a turning surface) break
  // tracks; multi-frame baselines and object maps need them whole.
  int track_recovery_frames = 0;
  double track_recovery_radius_px = 4.0;

  // --- local map (points of live and recently lost tracks) ---
  int map_keep_frames = 15;          // a point unseen for this many frames is dropped
  double map_search_radius = 6.0;    // projection search radius for recovering lost tracks (px)
  int map_max_hamming = 50;
  bool fuse_observations = true;     // refine map points from later inlier observations
  int max_outlier_streak = 3;        // map point dropped after this many consecutive outlier frames

  // --- pose estimation ---
  int ransac_iterations = 150;
  double ransac_sigma_px = 1.0;      // measurement sigma; inliers: chi2(3 dof) < 7.81 sigma^2
  double robust_scale = 2.0;         // Huber threshold (in sigmas) of the refinement
  int refine_rounds = 4;             // (Gauss-Newton, reclassify inliers) rounds
  int refine_iterations = 8;         // Gauss-Newton iterations per round
  int min_inliers = 15;              // fewer: the frame is kLost
  // After this many consecutive lost frames the tracker starts a new map at the predicted
  // pose (state kRelocalised, map_index + 1) as soon as a frame has enough stereo features.
  int new_map_after_lost = 5;
  double accept_prior_ratio = 0.7;   // skip RANSAC when the motion prediction explains this
                                     // fraction of the map matches (> 1: always RANSAC)
  std::uint32_t seed = 12345;        // RANSAC seed (per frame: seed + frame index)

  // --- keyframes ---
  double kf_min_tracked_ratio = 0.6; // keyframe when tracked map points < ratio * last keyframe's
  int kf_max_frames = 8;             // or when this many frames passed
  int kf_min_points = 80;            // or when fewer map points are tracked

  // Reads "Tracker.<name>" keys that are present in `node` (the root of a settings file);
  // reports every bad value at once. Unknown keys are ignored.
  Status load(const cv::FileNode& node);
  // Checks every value; the message names every bad one.
  Status check() const;
};

}  // namespace dymslam
