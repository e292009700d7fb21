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
  std::optional<double> mask_iou_mean;
  std::vector<std::pair<int, double>> mask_iou;  // (frame, IoU)
  SE3 offset = SE3::Identity();                  // X with T_est ≈ T_gt X
  std::vector<Eigen::Vector3d> gt_pos, est_pos;  // est_pos = (T_est X^-1).t, for plots
};

struct EvalReport {
  std::string gt_dir, run_dir, gt_kind;  // gt_kind: "sequence" or "euroc"
  double time_tolerance_s = 0.0;
  bool run_has_masks = false, run_has_objects = false;
  CameraResult camera;
  std::vector<ObjectResult> objects;  // one per ground-truth object id
  std::vector<int> estimated_ids;     // all ids seen in the run (trajectories, masks)
  std::vector<int> false_objects;     // estimated ids associated with no GT object
};

// Camera metrics of an estimate against a ground truth (both world = first camera).
CameraResult evaluateCamera(const Trajectory& est, const Trajectory& gt, double tolerance);

// Object metrics; gt_masks_dir / run masks may be empty (mask metrics null,
// association by trajectories).
void evaluateObjects(const SequenceGroundTruth& gt, const RunOutput& run, const EvalOptions& opt,
                     double tolerance, EvalReport* report);

Result<EvalReport> evaluateRun(const std::string& gt_dir, const std::string& run_dir,
                               const EvalOptions& opt = {});

// JSON text (see the program's --help for the keys); null where not computable.
std::string reportToJson(const EvalReport& report);
// Human-readable table.
std::string formatReport(const EvalReport& report);
// Top-down (x-z) trajectories and an error-over-time panel, as a PNG.
Status writeReportPlot(const EvalReport& report, const std::string& path);

}  // namespace dymslam
