#include "dymslam/tracking/tracker_params.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "dymslam/core/param_reader.h"

namespace dymslam {

Status TrackerParams::load(const cv::FileNode& node) {
  ParamReader r(node, "Tracker.");
  r.readInt("n_features", &n_features);
  r.readInt("grid_cols", &grid_cols);
  r.readInt("grid_rows", &grid_rows);
  r.readInt("fast_threshold", &fast_threshold);
  r.readInt("fast_min_threshold", &fast_min_threshold);
  r.readInt("border", &border);
  r.readInt("focus_cell_px", &focus_cell_px);
  r.readInt("focus_margin_px", &focus_margin_px);
  r.readDouble("stereo_row_band", &stereo_row_band);
  r.readInt("stereo_max_hamming", &stereo_max_hamming);
  r.readDouble("stereo_ratio", &stereo_ratio);
  r.readDouble("stereo_search_uniqueness", &stereo_search_uniqueness);
  r.readInt("stereo_sad_half_window", &stereo_sad_half_window);
  r.readInt("stereo_sad_search", &stereo_sad_search);
  r.readDouble("min_depth", &min_depth);
  r.readDouble("max_depth", &max_depth);
  r.readDouble("temporal_radius", &temporal_radius);
  r.readInt("temporal_klt_half_window", &temporal_klt_half_window);
  r.readDouble("temporal_klt_max_shift_px", &temporal_klt_max_shift_px);
  r.readInt("temporal_max_hamming", &temporal_max_hamming);
  r.readDouble("temporal_ratio", &temporal_ratio);
  r.readInt("track_recovery_frames", &track_recovery_frames);
  r.readDouble("track_recovery_radius_px", &track_recovery_radius_px);
  r.readDouble("far_depth", &far_depth);
  r.readInt("map_keep_frames", &map_keep_frames);
  r.readDouble("map_search_radius", &map_search_radius);
  r.readInt("map_max_hamming", &map_max_hamming);
  r.readBool("fuse_observations", &fuse_observations);
  r.readInt("max_outlier_streak", &max_outlier_streak);
  r.readInt("ransac_iterations", &ransac_iterations);
  r.readDouble("ransac_sigma_px", &ransac_sigma_px);
  r.readDouble("robust_scale", &robust_scale);
  r.readInt("refine_rounds", &refine_rounds);
  r.readInt("refine_iterations", &refine_iterations);
  r.readInt("min_inliers", &min_inliers);
  r.readInt("new_map_after_lost", &new_map_after_lost);
  r.readDouble("accept_prior_ratio", &accept_prior_ratio);
  r.readUint("seed", &seed);
  r.readDouble("kf_min_tracked_ratio", &kf_min_tracked_ratio);
  r.readInt("kf_max_frames", &kf_max_frames);
  r.readInt("kf_min_points", &kf_min_points);
  if (!r.errors().empty()) return Error{joinMessages("bad tracker settings: ", r.errors())};
  Status s = check();
  return s;
}

Status TrackerParams::check() const {
  std::vector<std::string> e;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) e.push_back(what);
  };
  auto finite = [](double v) { return std::isfinite(v); };
  need(n_features >= 10 && n_features <= 100000, "Tracker.n_features must be in [10, 100000] (got " + std::to_string(n_features) + ")");
  need(grid_cols >= 1 && grid_cols <= 200, "Tracker.grid_cols must be in [1, 200]");
  need(grid_rows >= 1 && grid_rows <= 200, "Tracker.grid_rows must be in [1, 200]");
  need(focus_cell_px == 0 || (focus_cell_px >= 4 && focus_cell_px <= 64), "Tracker.focus_cell_px must be 0 or in [4, 64]");
  need(focus_margin_px >= 0 && focus_margin_px <= 100, "Tracker.focus_margin_px must be in [0, 100]");
  need(fast_threshold >= 1 && fast_threshold <= 255, "Tracker.fast_threshold must be in [1, 255]");
  need(fast_min_threshold >= 1 && fast_min_threshold <= fast_threshold,
       "Tracker.fast_min_threshold must be in [1, fast_threshold]");
  need(border >= 16 && border <= 200, "Tracker.border must be in [16, 200] (ORB patch radius)");
  need(finite(stereo_row_band) && stereo_row_band >= 0 && stereo_row_band <= 10, "Tracker.stereo_row_band must be in [0, 10]");
  need(stereo_max_hamming >= 0 && stereo_max_hamming <= 256, "Tracker.stereo_max_hamming must be in [0, 256]");
  need(finite(stereo_ratio) && stereo_ratio >= 0 && stereo_ratio <= 1, "Tracker.stereo_ratio must be in [0, 1]");
  need(finite(stereo_search_uniqueness) && stereo_search_uniqueness >= 0 && stereo_search_uniqueness < 1,
       "Tracker.stereo_search_uniqueness must be in [0, 1) (0: no direct search)");
  need(stereo_sad_half_window >= 1 && stereo_sad_half_window <= 15, "Tracker.stereo_sad_half_window must be in [1, 15]");
  need(stereo_sad_search >= 1 && stereo_sad_search <= 30, "Tracker.stereo_sad_search must be in [1, 30]");
  need(finite(min_depth) && min_depth > 0, "Tracker.min_depth must be > 0");
  need(finite(max_depth) && max_depth > min_depth, "Tracker.max_depth must be > min_depth");
  need(temporal_klt_half_window >= 0 && temporal_klt_half_window <= 15, "Tracker.temporal_klt_half_window must be in [0, 15]");
  need(temporal_klt_max_shift_px > 0 && temporal_klt_max_shift_px <= 3, "Tracker.temporal_klt_max_shift_px must be in (0, 3]");
  need(finite(temporal_radius) && temporal_radius > 0 && temporal_radius <= 500, "Tracker.temporal_radius must be in (0, 500]");
  need(temporal_max_hamming >= 0 && temporal_max_hamming <= 256, "Tracker.temporal_max_hamming must be in [0, 256]");
  need(finite(temporal_ratio) && temporal_ratio >= 0 && temporal_ratio <= 1, "Tracker.temporal_ratio must be in [0, 1]");
  need(track_recovery_frames >= 0 && track_recovery_frames <= 10, "Tracker.track_recovery_frames must be in [0, 10]");
  need(finite(track_recovery_radius_px) && track_recovery_radius_px > 0 && track_recovery_radius_px <= 64,
       "Tracker.track_recovery_radius_px must be in (0, 64]");
  need(finite(far_depth) && far_depth > 0, "Tracker.far_depth must be > 0");
  need(map_keep_frames >= 0 && map_keep_frames <= 1000, "Tracker.map_keep_frames must be in [0, 1000]");
  need(finite(map_search_radius) && map_search_radius >= 0, "Tracker.map_search_radius must be >= 0");
  need(map_max_hamming >= 0 && map_max_hamming <= 256, "Tracker.map_max_hamming must be in [0, 256]");
  need(max_outlier_streak >= 1, "Tracker.max_outlier_streak must be >= 1");
  need(ransac_iterations >= 1 && ransac_iterations <= 100000, "Tracker.ransac_iterations must be in [1, 100000]");
  need(finite(ransac_sigma_px) && ransac_sigma_px > 0, "Tracker.ransac_sigma_px must be > 0");
  need(finite(robust_scale) && robust_scale > 0, "Tracker.robust_scale must be > 0");
  need(refine_rounds >= 1 && refine_rounds <= 20, "Tracker.refine_rounds must be in [1, 20]");
  need(refine_iterations >= 1 && refine_iterations <= 100, "Tracker.refine_iterations must be in [1, 100]");
  need(min_inliers >= 3, "Tracker.min_inliers must be >= 3");
  need(new_map_after_lost >= 1, "Tracker.new_map_after_lost must be >= 1");
  need(finite(accept_prior_ratio) && accept_prior_ratio >= 0, "Tracker.accept_prior_ratio must be >= 0");
  need(finite(kf_min_tracked_ratio) && kf_min_tracked_ratio >= 0 && kf_min_tracked_ratio <= 1,
       "Tracker.kf_min_tracked_ratio must be in [0, 1]");
  need(kf_max_frames >= 1, "Tracker.kf_max_frames must be >= 1");
  need(kf_min_points >= 0, "Tracker.kf_min_points must be >= 0");
  if (!e.empty()) return Error{joinMessages("bad tracker settings: ", e)};
  return Status::Ok();
}

}  // namespace dymslam
