#include "dymslam/segmentation/segmentation_params.h"

#include <cmath>
#include <string>
#include <vector>

#include "dymslam/core/param_reader.h"

namespace dymslam {

MultiModelParams SegmentationParams::engineParams(std::uint64_t frame_index) const {
  MultiModelParams p;
  p.max_points = max_points;
  p.n_hypotheses = n_hypotheses;
  p.locality_k = locality_k;
  p.theta = theta;
  p.lambda = lambda;
  p.residual_cap = residual_cap_px;
  p.rounds = rounds;
  p.inlier_threshold = inlier_threshold_px;
  p.ransac_iterations = ransac_iterations;
  p.min_cluster_size = min_cluster_features;
  p.merge_inlier_ratio = merge_inlier_ratio;
  p.seed = seed + static_cast<std::uint32_t>(frame_index);
  return p;
}

Status SegmentationParams::load(const cv::FileNode& node) {
  ParamReader r(node, "Segmentation.");
  r.readInt("max_points", &max_points);
  r.readInt("n_hypotheses", &n_hypotheses);
  r.readInt("locality_k", &locality_k);
  r.readDouble("theta", &theta);
  r.readInt("lambda", &lambda);
  r.readDouble("residual_cap_px", &residual_cap_px);
  r.readInt("rounds", &rounds);
  r.readDouble("inlier_threshold_px", &inlier_threshold_px);
  r.readInt("ransac_iterations", &ransac_iterations);
  r.readInt("min_cluster_features", &min_cluster_features);
  r.readDouble("merge_inlier_ratio", &merge_inlier_ratio);
  r.readDouble("split_radius_px", &split_radius_px);
  r.readDouble("split_disparity_ratio", &split_disparity_ratio);
  r.readInt("baseline_frames", &baseline_frames);
  r.readInt("long_baseline_frames", &long_baseline_frames);
  r.readInt("mid_baseline_frames", &mid_baseline_frames);
  r.readDouble("long_inlier_threshold_px", &long_inlier_threshold_px);
  r.readDouble("report_min_motion_m", &report_min_motion_m);
  r.readDouble("report_min_motion_px", &report_min_motion_px);
  r.readDouble("coherence_radius_px", &coherence_radius_px);
  r.readDouble("coherence_min_share", &coherence_min_share);
  r.readInt("report_max_held_frames", &report_max_held_frames);
  r.readInt("report_min_frames", &report_min_frames);
  r.readInt("report_min_seen_frames", &report_min_seen_frames);
  r.readDouble("report_surface_share", &report_surface_share);
  r.readInt("report_surface_min_points", &report_surface_min_points);
  r.readInt("persist_min_features", &persist_min_features);
  r.readInt("coast_frames", &coast_frames);
  r.readInt("persist_max_gap", &persist_max_gap);
  r.readInt("persist_pixel_age", &persist_pixel_age);
  r.readBool("backfill_by_pixels", &backfill_by_pixels);
  r.readDouble("persist_min_motion_m", &persist_min_motion_m);
  r.readDouble("persist_min_turn_deg", &persist_min_turn_deg);
  r.readInt("backfill_frames", &backfill_frames);
  r.readInt("backfill_min_features", &backfill_min_features);
  r.readDouble("backfill_grow_radius_px", &backfill_grow_radius_px);
  r.readInt("gap_fill_frames", &gap_fill_frames);
  r.readDouble("gap_fill_max_velocity_change_m", &gap_fill_max_velocity_change_m);
  r.readDouble("max_jump_m", &max_jump_m);
  r.readInt("object_ba_window", &object_ba_window);
  r.readDouble("depth_gate_m", &depth_gate_m);
  r.readInt("object_ba_iterations", &object_ba_iterations);
  r.readDouble("rotation_smoothing", &rotation_smoothing);
  r.readBool("photometric_pose", &photometric_pose);
  r.readInt("photometric_view_gap", &photometric_view_gap);
  r.readBool("photometric_backfill", &photometric_backfill);
  r.readDouble("photometric_sigma_rot_deg", &photometric_sigma_rot_deg);
  r.readDouble("photometric_sigma_trans_m", &photometric_sigma_trans_m);
  r.readDouble("disparity_weight", &disparity_weight);
  r.readDouble("motion_prior_rot_deg", &motion_prior_rot_deg);
  r.readDouble("motion_prior_trans_m", &motion_prior_trans_m);
  r.readDouble("object_search_radius_px", &object_search_radius_px);
  r.readDouble("grow_radius_px", &grow_radius_px);
  r.readDouble("grow_depth_m", &grow_depth_m);
  r.readDouble("grow_margin_px", &grow_margin_px);
  r.readInt("grow_window_frames", &grow_window_frames);
  r.readDouble("object_fit_px", &object_fit_px);
  r.readInt("drift_frames", &drift_frames);
  r.readInt("drift_min_samples", &drift_min_samples);
  r.readDouble("drift_sigma_px", &drift_sigma_px);
  r.readDouble("drift_z", &drift_z);
  r.readDouble("drift_cluster_ratio", &drift_cluster_ratio);
  r.readUint("seed", &seed);
  r.readInt("window_keyframes", &window_keyframes);
  r.readDouble("vote_decay", &vote_decay);
  r.readDouble("min_vote_weight", &min_vote_weight);
  r.readInt("min_object_features", &min_object_features);
  r.readInt("reacquire_min_features", &reacquire_min_features);
  r.readInt("confirm_frames", &confirm_frames);
  r.readInt("confirm_window_frames", &confirm_window_frames);
  r.readInt("relocalise_min_inliers", &relocalise_min_inliers);
  r.readDouble("reacquire_radius_m", &reacquire_radius_m);
  r.readDouble("duplicate_max_px", &duplicate_max_px);
  r.readDouble("duplicate_radius_m", &duplicate_radius_m);
  r.readInt("duplicate_window_frames", &duplicate_window_frames);
  r.readDouble("reacquire_growth_m", &reacquire_growth_m);
  r.readDouble("reacquire_min_descriptor_share", &reacquire_min_descriptor_share);
  r.readDouble("reacquire_close_score", &reacquire_close_score);
  r.readDouble("continue_max_gap_s", &continue_max_gap_s);
  r.readDouble("continue_min_share", &continue_min_share);
  r.readDouble("reacquire_close_descriptor_share", &reacquire_close_descriptor_share);
  r.readDouble("object_huber_px", &object_huber_px);
  if (!r.errors().empty()) return Error{joinMessages("bad segmentation settings: ", r.errors())};
  return check();
}

Status SegmentationParams::check() const {
  std::vector<std::string> e;
  auto need = [&](bool ok, const char* what) {
    if (!ok) e.push_back(what);
  };
  auto fin = [](double v) { return std::isfinite(v); };
  need(max_points >= 10 && max_points <= 5000, "Segmentation.max_points must be in [10, 5000]");
  need(n_hypotheses >= 10 && n_hypotheses <= 5000, "Segmentation.n_hypotheses must be in [10, 5000]");
  need(locality_k >= 0 && locality_k <= 500, "Segmentation.locality_k must be in [0, 500]");
  need(fin(theta) && theta >= 1 && theta <= 10000, "Segmentation.theta must be in [1, 10000]");
  need(lambda >= 0 && lambda <= 1000, "Segmentation.lambda must be in [0, 1000]");
  need(fin(residual_cap_px) && residual_cap_px >= 0, "Segmentation.residual_cap_px must be >= 0 (0: none)");
  need(rounds >= 1 && rounds <= 20, "Segmentation.rounds must be in [1, 20]");
  need(fin(inlier_threshold_px) && inlier_threshold_px > 0, "Segmentation.inlier_threshold_px must be > 0");
  need(ransac_iterations >= 1 && ransac_iterations <= 10000, "Segmentation.ransac_iterations must be in [1, 10000]");
  need(min_cluster_features >= 3, "Segmentation.min_cluster_features must be >= 3");
  need(fin(merge_inlier_ratio) && merge_inlier_ratio > 0 && merge_inlier_ratio <= 1,
       "Segmentation.merge_inlier_ratio must be in (0, 1]");
  need(fin(split_radius_px) && split_radius_px > 0, "Segmentation.split_radius_px must be > 0");
  need(fin(split_disparity_ratio) && split_disparity_ratio >= 0, "Segmentation.split_disparity_ratio must be >= 0");
  need(baseline_frames >= 1 && baseline_frames <= 30, "Segmentation.baseline_frames must be in [1, 30]");
  need(long_baseline_frames >= 0 && long_baseline_frames <= 30, "Segmentation.long_baseline_frames must be in [0, 30]");
  need(mid_baseline_frames >= 0 && mid_baseline_frames <= 30, "Segmentation.mid_baseline_frames must be in [0, 30]");
  need(fin(long_inlier_threshold_px) && long_inlier_threshold_px > 0, "Segmentation.long_inlier_threshold_px must be > 0");
  need(fin(report_min_motion_m) && report_min_motion_m >= 0, "Segmentation.report_min_motion_m must be >= 0");
  need(fin(report_min_motion_px) && report_min_motion_px >= 0, "Segmentation.report_min_motion_px must be >= 0");
  need(fin(coherence_radius_px) && coherence_radius_px >= 0, "Segmentation.coherence_radius_px must be >= 0");
  need(fin(coherence_min_share) && coherence_min_share >= 0 && coherence_min_share <= 1,
       "Segmentation.coherence_min_share must be in [0, 1]");
  need(report_min_frames >= 1 && report_min_frames <= 30, "Segmentation.report_min_frames must be in [1, 30]");
  need(fin(report_surface_share) && report_surface_share >= 0 && report_surface_share <= 1,
       "Segmentation.report_surface_share must be in [0, 1] (0: off)");
  need(report_surface_min_points >= 3 && report_surface_min_points <= 1000,
       "Segmentation.report_surface_min_points must be in [3, 1000]");
  need(report_min_seen_frames >= 1 && report_min_seen_frames <= 30, "Segmentation.report_min_seen_frames must be in [1, 30]");
  need(report_max_held_frames >= 1 && report_max_held_frames <= 300,
       "Segmentation.report_max_held_frames must be in [1, 300]");
  need(coast_frames >= 0 && coast_frames <= 10, "Segmentation.coast_frames must be in [0, 10]");
  need(persist_min_features >= 0, "Segmentation.persist_min_features must be >= 0 (0: off)");
  need(persist_max_gap >= 1 && persist_max_gap <= 100, "Segmentation.persist_max_gap must be in [1, 100]");
  need(persist_pixel_age >= 0 && persist_pixel_age <= 1000, "Segmentation.persist_pixel_age must be in [0, 1000]");
  need(fin(persist_min_motion_m) && persist_min_motion_m >= 0, "Segmentation.persist_min_motion_m must be >= 0");
  need(gap_fill_frames >= 0 && gap_fill_frames <= 100, "Segmentation.gap_fill_frames must be in [0, 100]");
  need(std::isfinite(gap_fill_max_velocity_change_m) && gap_fill_max_velocity_change_m >= 0,
       "Segmentation.gap_fill_max_velocity_change_m must be >= 0");
  need(backfill_frames >= 0 && backfill_frames <= 60, "Segmentation.backfill_frames must be in [0, 60]");
  need(backfill_min_features >= 3, "Segmentation.backfill_min_features must be >= 3");
  need(fin(backfill_grow_radius_px) && backfill_grow_radius_px >= 0, "Segmentation.backfill_grow_radius_px must be >= 0");
  need(fin(persist_min_turn_deg) && persist_min_turn_deg >= 0, "Segmentation.persist_min_turn_deg must be >= 0");
  need(fin(depth_gate_m) && depth_gate_m >= 0, "Segmentation.depth_gate_m must be >= 0 (0: off)");
  need(object_ba_window >= 0 && object_ba_window <= 50, "Segmentation.object_ba_window must be in [0, 50]");
  need(object_ba_iterations >= 1 && object_ba_iterations <= 100, "Segmentation.object_ba_iterations must be in [1, 100]");
  need(fin(disparity_weight) && disparity_weight >= 0 && disparity_weight <= 100, "Segmentation.disparity_weight must be in [0, 100]");
  need(fin(motion_prior_rot_deg) && motion_prior_rot_deg >= 0, "Segmentation.motion_prior_rot_deg must be >= 0 (0: none)");
  need(fin(motion_prior_trans_m) && motion_prior_trans_m >= 0, "Segmentation.motion_prior_trans_m must be >= 0 (0: none)");
  need(fin(photometric_sigma_rot_deg) && photometric_sigma_rot_deg >= 0, "Segmentation.photometric_sigma_rot_deg must be >= 0");
  need(fin(photometric_sigma_trans_m) && photometric_sigma_trans_m >= 0, "Segmentation.photometric_sigma_trans_m must be >= 0");
  need(photometric_view_gap >= 0 && photometric_view_gap <= 10, "Segmentation.photometric_view_gap must be in [0, 10]");
  need(fin(rotation_smoothing) && rotation_smoothing >= 0 && rotation_smoothing < 1,
       "Segmentation.rotation_smoothing must be in [0, 1)");
  need(fin(max_jump_m) && max_jump_m > 0, "Segmentation.max_jump_m must be > 0");
  need(fin(object_search_radius_px) && object_search_radius_px >= 0, "Segmentation.object_search_radius_px must be >= 0 (0: off)");
  need(fin(grow_radius_px) && grow_radius_px >= 0, "Segmentation.grow_radius_px must be >= 0 (0: off)");
  need(fin(grow_depth_m) && grow_depth_m > 0, "Segmentation.grow_depth_m must be > 0");
  need(fin(grow_margin_px) && grow_margin_px >= 0, "Segmentation.grow_margin_px must be >= 0");
  need(grow_window_frames >= 1 && grow_window_frames <= 30, "Segmentation.grow_window_frames must be in [1, 30]");
  need(fin(object_fit_px) && object_fit_px > 0, "Segmentation.object_fit_px must be > 0");
  need(drift_frames >= 0 && drift_frames <= 100, "Segmentation.drift_frames must be in [0, 100]");
  need(drift_min_samples >= 3 && drift_min_samples <= 100, "Segmentation.drift_min_samples must be in [3, 100]");
  need(fin(drift_sigma_px) && drift_sigma_px > 0, "Segmentation.drift_sigma_px must be > 0");
  need(fin(drift_z) && drift_z > 0, "Segmentation.drift_z must be > 0");
  need(fin(drift_cluster_ratio) && drift_cluster_ratio >= 0 && drift_cluster_ratio <= 1,
       "Segmentation.drift_cluster_ratio must be in [0, 1]");
  need(window_keyframes >= 0 && window_keyframes <= 50, "Segmentation.window_keyframes must be in [0, 50]");
  need(fin(vote_decay) && vote_decay > 0 && vote_decay <= 1, "Segmentation.vote_decay must be in (0, 1]");
  need(fin(min_vote_weight) && min_vote_weight >= 0, "Segmentation.min_vote_weight must be >= 0");
  need(min_object_features >= 3, "Segmentation.min_object_features must be >= 3");
  need(reacquire_min_features >= 3, "Segmentation.reacquire_min_features must be >= 3");
  need(relocalise_min_inliers >= 3, "Segmentation.relocalise_min_inliers must be >= 3");
  need(confirm_frames >= 1 && confirm_frames <= 30, "Segmentation.confirm_frames must be in [1, 30]");
  need(confirm_window_frames >= 1 && confirm_window_frames <= 30, "Segmentation.confirm_window_frames must be in [1, 30]");
  need(fin(reacquire_radius_m) && reacquire_radius_m >= 0, "Segmentation.reacquire_radius_m must be >= 0");
  need(fin(duplicate_max_px) && duplicate_max_px >= 0, "Segmentation.duplicate_max_px must be >= 0");
  need(fin(duplicate_radius_m) && duplicate_radius_m > 0, "Segmentation.duplicate_radius_m must be > 0");
  need(duplicate_window_frames >= 3 && duplicate_window_frames <= 16, "Segmentation.duplicate_window_frames must be in [3, 16]");
  need(fin(reacquire_min_descriptor_share) && reacquire_min_descriptor_share >= 0 && reacquire_min_descriptor_share <= 1,
       "Segmentation.reacquire_min_descriptor_share must be in [0, 1]");
  need(fin(continue_max_gap_s) && continue_max_gap_s >= 0 && continue_max_gap_s <= 60,
       "Segmentation.continue_max_gap_s must be in [0, 60]");
  need(fin(continue_min_share) && continue_min_share > 0 && continue_min_share <= 1,
       "Segmentation.continue_min_share must be in (0, 1]");
  need(fin(reacquire_close_score) && reacquire_close_score >= 0 && reacquire_close_score <= 1,
       "Segmentation.reacquire_close_score must be in [0, 1]");
  need(fin(reacquire_close_descriptor_share) && reacquire_close_descriptor_share >= 0 &&
           reacquire_close_descriptor_share <= reacquire_min_descriptor_share,
       "Segmentation.reacquire_close_descriptor_share must be in [0, reacquire_min_descriptor_share]");
  need(fin(reacquire_growth_m) && reacquire_growth_m >= 0, "Segmentation.reacquire_growth_m must be >= 0");
  need(fin(object_huber_px) && object_huber_px > 0, "Segmentation.object_huber_px must be > 0");
  if (!e.empty()) return Error{joinMessages("bad segmentation settings: ", e)};
  return Status::Ok();
}

}  // namespace dymslam
