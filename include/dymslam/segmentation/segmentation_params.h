// Parameters of multi-motion segmentation and object tracking.
#pragma once

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/result.h"
#include "dymslam/segmentation/multi_model.h"

namespace dymslam {

struct SegmentationParams {
  // --- motion segmentation (engine settings for rigid motions; residuals in pixels) ---
  int max_points = 600;             // features clustered directly (others assigned by residual)
  int n_hypotheses = 300;           // M per round
  int locality_k = 20;              // samples: a seed feature and its nearest 3D neighbours
  double theta = 200;               // residual quantization levels
  int lambda = 1;                   // kept quantized residuals: q <= lambda
  double residual_cap_px = 200;     // residuals clamped here before quantizing
  int rounds = 3;                   // linkage / resampling rounds
  double inlier_threshold_px = 3.0; // stereo reprojection error (norm over u_l, v, u_r)
  int ransac_iterations = 60;
  int min_cluster_features = 6;     // smaller motion clusters are outliers
  double merge_inlier_ratio = 0.9;  // merge two clusters when one motion explains this share
  double split_radius_px = 50;      // moving clusters are split into connected parts: pixel radius
  double split_disparity_ratio = 0.5;  // and disparity difference <= 1 px + ratio * disparity
  int baseline_frames = 1;          // motions between the current frame and this many frames back
  // Second pass for slow objects: the features the first pass calls static (or leaves
  // out) are segmented again with correspondences along their tracks from this many
  // frames back (0: off); motions found there join the frame's clusters.
  int long_baseline_frames = 6;
  // Then the features still static (or out) are segmented again with correspondences this
  // many frames back (0: off): the tracks of a turning object are short, and few reach
  // long_baseline_frames back. Only slow motions are taken from it (apart from the ego-motion
  // by less than inlier_threshold_px per frame).
  int mid_baseline_frames = 0;
  double long_inlier_threshold_px = 3.0;  // inlier threshold of that pass
  int drift_frames = 0;              // multi-frame drift test window (0: off; 15 finds slow objects)
  int drift_min_samples = 6;        // track samples in the window needed for the test
  double drift_sigma_px = 0.5;      // drift test: noise per image coordinate (pixels; disparity sqrt 2 x)
  double drift_z = 5.0;             // significance of the track's world velocity (sigmas)
  double drift_cluster_ratio = 0.5; // a moving cluster with this share of drifting tracks keeps them all
  std::uint32_t seed = 4242;        // per frame: seed + frame index

  // --- object tracking ---
  int window_keyframes = 4;         // vote over the previous frame and this many keyframes
  double vote_decay = 0.6;          // weight of the k-th older snapshot: decay^k
  double min_vote_weight = 2.0;     // weighted track votes a known object needs
  int min_object_features = 6;      // smaller clusters never become objects
  int reacquire_min_features = 8;   // ... nor take up again an object not seen in the frame before
  int backfill_frames = 45;         // on first sight, poses of up to this many frames before (0: none; <= 60)
  int backfill_min_features = 5;    // ... back while this many of its points are tracked there and fit (>= 3)
  // going back, tracks that ended earlier, this near its points and moving with it, join the object (0: off)
  double backfill_grow_radius_px = 40;
  int gap_fill_frames = 15;         // a re-found object: poses interpolated over a gap of up to this many frames (0: none)
  double gap_fill_max_velocity_change_m = 0.05;  // ... if its velocity over the gap is within this of before (m/frame)
  int confirm_frames = 2;           // a new object must be seen in this many frames
  int confirm_window_frames = 6;    // ... each within this many of the one before (1: consecutive)
  // A confirmed object is reported once its points have moved this far (median, world) from
  // where its first pose put them (0: at once); its poses before are held back and reported
  // with it. One that has not within report_max_held_frames of its first pose is a static
  // region and never reported: one whose tracks break the static world (reflections, a
  // repeated texture) fits a motion of its own for a while, but goes nowhere.
  double report_min_motion_m = 0.05;
  double report_min_motion_px = 3.0;  // ... and in this image (stereo reprojection norm, px; 0: not tested)
  int report_max_held_frames = 15;
  int report_min_frames = 5;  // ... and once its poses span this many frames (back-filled ones included)
  int report_min_seen_frames = 3;  // ... and it has a pose of its own (not back-filled) in this many frames
  // ... and it is not a patch of a static surface: this share of its features lie within 3 cm
  // of the dominant plane of the static features around it (within 30 px in the image; at least
  // 10 on the plane). Texture that drifts with the view (soft, lit patterns on a floor) fits a
  // motion of its own there. Found so at two report attempts, it is never reported (0: off).
  double report_surface_share = 0.6;
  int report_surface_min_points = 10;  // ... tested in frames where it has this many points with depth (it waits for one)
  // An object about to be reported that moves with one already reported (its points, over
  // up to duplicate_window_frames, within duplicate_max_px of where that object's motion
  // takes them) and lies within duplicate_radius_m of it is a part of it: it joins it (0: off).
  double duplicate_max_px = 3.0;
  double duplicate_radius_m = 0.5;
  int duplicate_window_frames = 10;
  // Re-identification of a lost object by the predicted centroid of a new cluster.
  double reacquire_radius_m = 0.8;  // within this of the prediction
  double reacquire_growth_m = 0.05; // plus this much per frame since it was last seen
  double reacquire_min_descriptor_share = 0.2;  // after a long loss, this share of the cluster's
                                                // descriptors must match the object's points (0: off)
  // ... or this share, for a cluster whose distance and velocity score (see object_tracker.cc)
  // is at most reacquire_close_score: where a lost object is predicted, moving as it did
  double reacquire_close_score = 0.3;
  double reacquire_close_descriptor_share = 0.1;
  // Continuation: a new object about to be reported whose points lie (continue_min_share of
  // them) inside the space a reported object lost at most continue_max_gap_s ago occupies at
  // its last or predicted pose (its points' extent, grown by 2 sigma of the new points' stereo
  // depth) is that object seen from another side: it takes its id, its
  // poses are expressed in that object's frame and its points join that object's (0: off).
  double continue_max_gap_s = 4.0;
  double continue_min_share = 0.8;
  int relocalise_min_inliers = 5;   // descriptor 3D-3D RANSAC after a gap: inliers needed (the cluster
                                    // was already re-identified; nearby features are matched too)
  double object_huber_px = 2.0;     // object pose refinement kernel
  double object_fit_px = 4.0;       // a stored point fits the object's pose within this (pixels)
  double max_jump_m = 0.3;          // an object pose this far from the prediction is rejected (+ growth per gap frame)
  // Persistence: an object keeps the tracks labelled with it, and finds its stored points
  // again by projection, also in frames where no motion cluster of it is found (a slow or
  // stopped object), while at least persist_min_features of them fit its pose (0: off).
  int persist_min_features = 6;
  int persist_max_gap = 5;          // ... up to this many frames after it was last seen
  // An object seen in the frame before whose features are too few now is tracked by its
  // pixels (direct alignment over the region of its stored points seen in the last this many
  // frames, projected with its predicted pose), while they align and the static world does
  // not explain most of them: turning in place or stopped, its tracks break or fit the
  // ego-motion (0: off).
  int persist_pixel_age = 30;
  // Back-fill (backfill_frames) goes on back by the object's pixels where its tracks give out,
  // as persist_pixel_age tracks it forward. Off: it trades pose accuracy for frames (six seeds:
  // dev_loop's spinning object tracked 0.89 -> 0.99, dev_corridor's crossing object 0.96 -> 1.00,
  // but position RMSE +0.3 to +1.5 cm on three objects and 3 more other ids on dev_loop).
  bool backfill_by_pixels = false;
  // An object not seen, in the frames just after it was (at most this many), gets its
  // constant-velocity pose when it moved steadily before (0: off).
  int coast_frames = 2;
  double persist_min_motion_m = 0.05;  // ... unless it moved less over 15 frames without a cluster
  double persist_min_turn_deg = 20;    // and turned less
  double object_search_radius_px = 8;  // stored points searched by projection (0: off; x2.5 after a gap)
  // Growth: unlabelled features within grow_radius_px in the image (and grow_depth_m in
  // depth) of an object's features join it when their motion over the track's oldest
  // sample within grow_window_frames fits the object's by grow_margin_px better than the
  // ego-motion (0: off).
  double grow_radius_px = 20;
  double grow_depth_m = 0.2;
  double grow_margin_px = 1.0;
  int grow_window_frames = 8;
  double depth_gate_m = 0.5;        // an object's features within this of its median depth, or 3 robust sigmas (0: off)
  // ... and in one connected part in the image: features linked within this radius (px; with
  // disparities as split_disparity_ratio allows); parts below coherence_min_share of the main
  // part leave it (0: off)
  double coherence_radius_px = 40;
  double coherence_min_share = 0.5;
  int object_ba_window = 8;         // frames of each object's local bundle adjustment (< 3: off)
  int object_ba_iterations = 5;
  // Object pose refinement and window BA: stereo residual (u_l, v, k * disparity), see
  // refineStereoMotion (0: (u_l, v, u_r)).
  double disparity_weight = 5;
  double motion_prior_rot_deg = 2;   // window BA: sigma of the change of the object's rotation per frame (0: no prior)
  double motion_prior_trans_m = 0.02;  // and of its translation per frame (both needed)
  // Each object's motion from the frame before refined by direct alignment of its pixels
  // (object_photometric.h) after the feature-based pose; the window BA takes it as a measured
  // motion with these sigmas (0: not in the BA). Its pixels the static world explains better,
  // in the frame before or photometric_view_gap frames back (< 2: the frame before only),
  // leave. photometric_backfill: the poses recovered for the frames before first sight too.
  bool photometric_pose = true;
  double photometric_sigma_rot_deg = 0.6;
  double photometric_sigma_trans_m = 0.05;
  int photometric_view_gap = 3;
  bool photometric_backfill = true;
  double rotation_smoothing = 0;    // weight of the predicted rotation against the measured one (0: none)

  MultiModelParams engineParams(std::uint64_t frame_index) const;

  // Reads "Segmentation.<name>" keys present in `node` (a settings root); reports every
  // bad value at once. Unknown keys are ignored.
  Status load(const cv::FileNode& node);
  Status check() const;
};

}  // namespace dymslam
