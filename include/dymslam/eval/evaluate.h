// Evaluation of a run output directory against a ground-truth directory
// (dev sequence layout or EuRoC). See camera_metrics.h and object_metrics.h
// for the metric definitions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dymslam/core/result.h"
#include "dymslam/eval/run_output.h"
#include "dymslam/trajectory/ground_truth.h"

namespace dymslam {

struct EvalOptions {
  double time_tolerance_s = 0.0;  // <= 0: half the median GT frame period
  int min_visible_pixels = 500;   // frames that count for tracked_fraction
  double min_mask_iou = 0.05;     // run-level IoU needed to associate by masks
  double max_assoc_dist_m = 2.0;  // trajectory association (no masks) gate
  // Dense metrics (dev-sequence GT with depth/, masks/, calib.txt).
  int static_map_every = 10;     // static map projected into every n-th GT frame
  double ghost_tol_px = 1.0;     // disparity tolerance of ghost / consistent
  int object_model_every = 5;    // GT object surface from every n-th frame
  double object_voxel_m = 0.01;  // GT object surface voxel size
  double model_radius_m = 0.03;  // completeness / accuracy distance
};

struct CameraResult {
  int gt_frames = 0, est_poses = 0, matched = 0;
  int gt_frames_without_estimate = 0;
  std::optional<double> ate_rmse_m, ate_rmse_unaligned_m;
  std::optional<double> rot_rmse_deg, rot_rmse_aligned_deg;
  std::optional<double> sim3_scale;
  std::optional<double> rpe_trans_rmse_m, rpe_rot_rmse_deg;
  double path_length_m = 0.0;
  std::optional<double> ate_percent_of_path;
  std::optional<double> t_rel_percent, r_rel_deg_per_100m;
  SE3 alignment = SE3::Identity();  // gt ≈ alignment * est
  // Per matched pose, for plots.
  std::vector<double> t;
  std::vector<Eigen::Vector3d> gt_pos, est_pos_aligned;
  std::vector<double> ate_error_m;
};

struct ObjectResult {
  int gt_id = 0;
  std::optional<int> est_id;
  std::string associated_by;      // "mask", "trajectory" or "" (not associated)
  int frames_visible = 0;         // lines in objects.txt
  int frames_visible_min_px = 0;  // ... with visible_pixels >= min_visible_pixels
  int frames_tracked_min_px = 0;  // ... of those with an estimated pose
  std::optional<double> tracked_fraction;
  int pose_pairs = 0;
  std::optional<double> pos_rmse_m, rot_rmse_deg;
  std::optional<double> motion_trans_rmse_m, motion_rot_rmse_deg;
  // Velocity (objects/<est_id>/velocity.txt) and prediction (prediction.txt) of the estimated
  // origin against the true motion of the same physical point; see velocity_metrics.h.
  int velocity_frames = 0;
  std::optional<double> velocity_rmse_mps, angular_velocity_rmse_dps;
  std::optional<double> velocity_sigma_rms_mps, angular_velocity_sigma_rms_dps;
  int prediction_frames_0_5s = 0, prediction_frames_1s = 0;
  std::optional<double> prediction_error_0_5s_m, prediction_error_1s_m;
  std::optional<double> mask_iou_mean;
  std::vector<std::pair<int, double>> mask_iou;  // (frame, IoU)
  // Feature labels (feature_labels.txt) against the GT masks: of the features labelled with
  // the associated id, the share on the object; of the object's stereo features, the share
  // labelled with it.
  std::optional<double> feature_precision, feature_recall;
  SE3 offset = SE3::Identity();                  // X with T_est ≈ T_gt X
  std::vector<Eigen::Vector3d> gt_pos, est_pos;  // est_pos = (T_est X^-1).t, for plots
  // Dense object model (objects/<est_id>/model.ply) against GT surface samples, both in the
  // GT object frame (p_gt = X * p_model); null where not computable.
  std::optional<std::size_t> model_points;
  std::size_t model_gt_samples = 0;
  std::optional<double> model_completeness;  // GT samples with a model point within the radius
  std::optional<double> model_accuracy;      // model points with a GT sample within the radius
};

// Static map (static_map.ply) against the GT depth; see map_metrics.h.
struct StaticMapResult {
  std::size_t points = 0;
  int gt_frames = 0;  // GT depth frames used
  std::optional<std::size_t> evaluated, evaluated_static;
  std::optional<double> ghost_share, consistent_share;
  std::string note;  // why the shares are null, when they are
};

struct EvalReport {
  std::string gt_dir, run_dir, gt_kind;  // gt_kind: "sequence" or "euroc"
  double time_tolerance_s = 0.0;
  double model_radius_m = 0.0;  // EvalOptions::model_radius_m used for the object models
  bool run_has_masks = false, run_has_objects = false;
  CameraResult camera;
  std::vector<ObjectResult> objects;          // one per ground-truth object id
  std::vector<int> estimated_ids;             // all ids seen in the run (trajectories, masks)
  std::vector<int> false_objects;             // estimated ids associated with no GT object
  int feature_label_frames = 0;               // frames of feature_labels.txt scored
  std::optional<double> static_features_as_object;  // share of GT-static features labelled an object
  std::optional<StaticMapResult> static_map;  // nullopt: the run has no static_map.ply
};

// Camera metrics of an estimate against a ground truth (both world = first camera).
CameraResult evaluateCamera(const Trajectory& est, const Trajectory& gt, double tolerance);

// Object metrics; gt_masks_dir / run masks may be empty (mask metrics null,
// association by trajectories).
void evaluateObjects(const SequenceGroundTruth& gt, const RunOutput& run, const EvalOptions& opt,
                     double tolerance, EvalReport* report);

// Static map and object-model metrics (after evaluateObjects: uses the associations and the
// offsets X). An unreadable PLY or GT depth/mask file is an error that names it.
Status evaluateDense(const std::string& gt_dir, const SequenceGroundTruth& gt, const RunOutput& run,
                     const EvalOptions& opt, EvalReport* report);

Result<EvalReport> evaluateRun(const std::string& gt_dir, const std::string& run_dir,
                               const EvalOptions& opt = {});

// JSON text (see the program's --help for the keys); null where not computable.
std::string reportToJson(const EvalReport& report);
// Human-readable table.
std::string formatReport(const EvalReport& report);
// Top-down (x-z) trajectories and an error-over-time panel, as a PNG.
Status writeReportPlot(const EvalReport& report, const std::string& path);

}  // namespace dymslam
