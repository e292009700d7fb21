// dymslam_eval GROUND_TRUTH_DIR RUN_OUTPUT_DIR [--json FILE] [--plot FILE.png]
// Scores a DymSLAM run output directory against ground truth.
#include <CLI/CLI.hpp>

#include "../common/cli_args.h"
#include <cstdio>
#include <iostream>

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/logging.h"
#include "dymslam/eval/evaluate.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Evaluate a DymSLAM run against ground truth.\n\n"
      "GROUND_TRUTH_DIR: a dev sequence (poses.txt, times.txt, optional objects.txt and masks/) or a\n"
      "EuRoC sequence (mav0/state_groundtruth_estimate0/data.csv + mav0/cam0/sensor.yaml).\n"
      "RUN_OUTPUT_DIR: camera_tum.txt (required), objects/<id>/{trajectory_tum,velocity,prediction}.txt,\n"
      "masks/%06d.png, static_map.ply, objects/<id>/model.ply and feature_labels.txt\n"
      "(optional; missing parts give null metrics).\n\n"
      "Camera metrics: ATE RMSE (SE(3)-aligned and unaligned), rotation RMSE, RPE per frame, path\n"
      "length, KITTI t_rel/r_rel (paths >= 100 m). Object metrics per GT object: associated estimated\n"
      "id (mask IoU, else trajectory distance), tracked fraction (frames with >= min-visible-px),\n"
      "position/rotation RMSE after the constant object-frame offset, frame-to-frame motion error,\n"
      "mean mask IoU. JSON keys: camera.ate_rmse_m, camera.rot_rmse_deg, camera.ate_rmse_unaligned_m,\n"
      "camera.rpe_trans_rmse_m, camera.rpe_rot_rmse_deg, camera.path_length_m,\n"
      "camera.ate_percent_of_path, camera.t_rel_percent, camera.r_rel_deg_per_100m,\n"
      "objects.<gt_id>.{est_id, tracked_fraction, pos_rmse_m, rot_rmse_deg, motion_trans_rmse_m,\n"
      "motion_rot_rmse_deg, mask_iou_mean, frames_visible}, false_objects.\n"
      "Feature labels (run has feature_labels.txt, GT has masks/): objects.<gt_id>.feature_precision\n"
      "(of the stereo features labelled with the associated id, the share on the GT object) and\n"
      "feature_recall (of the object's stereo features, the share labelled with it); GT boundary pixels\n"
      "(255) left out; static_features_as_object: share of GT-static features labelled an object.\n"
      "Velocity (run has objects/<id>/velocity.txt, prediction.txt): the estimated origin is the point\n"
      "X.t of the GT object frame (T_est = T_gt X); objects.<gt_id>.velocity_rmse_mps (its velocity\n"
      "against the GT one, from the central SE(3) difference of the GT poses), angular_velocity_rmse_dps,\n"
      "velocity_frames, velocity_sigma_rms_mps and angular_velocity_sigma_rms_dps (RMS of sqrt(3) sigma),\n"
      "prediction_error_0_5s_m and prediction_error_1s_m (RMSE of |predicted - true position| at\n"
      "t + 0.5 s / 1 s, GT interpolated at constant twist; prediction_frames_0_5s/_1s lines scored).\n\n"
      "Dense metrics (run has static_map.ply / objects/<id>/model.ply; GT has depth/%06d.png 16-bit mm,\n"
      "masks/, calib.txt):\n"
      "static_map.{points, evaluated, ghost_share, consistent_share, evaluated_static, gt_frames, note}\n"
      "(null without static_map.ply): map in the run's world (no alignment) projected into every 10th\n"
      "GT frame; ghost = disparity > true disparity + 1 px in at least half of the frames where it lands on\n"
      "a known pixel (share of evaluated points); consistent = within 1 px where it lands on static\n"
      "background (share of evaluated_static).\n"
      "objects.<gt_id>.{model_points, model_gt_samples, model_completeness, model_accuracy}: the\n"
      "associated object's model mapped into the GT object frame with the offset X (T_est = T_gt X),\n"
      "against GT surface samples (every 5th frame's GT depth inside the GT mask, 1 cm voxels);\n"
      "completeness = share of GT samples with a model point within 3 cm, accuracy = share of model\n"
      "points within 3 cm of a GT sample (null where not computable)."};
  std::string gt_dir, run_dir, json_path, plot_path;
  dymslam::EvalOptions opt;
  bool quiet = false;
  app.add_option("GROUND_TRUTH_DIR", gt_dir, "ground-truth directory")->required();
  app.add_option("RUN_OUTPUT_DIR", run_dir, "run output directory")->required();
  app.add_option("--json", json_path, "write the metrics as JSON to FILE");
  app.add_option("--plot", plot_path, "write a PNG plot (top-down trajectories, error over time)");
  app.add_option("--tolerance", opt.time_tolerance_s,
                 "timestamp association tolerance in s (default: half the GT frame period)");
  app.add_option("--min-visible-px", opt.min_visible_pixels,
                 "visible pixels for a GT object frame to count in tracked_fraction")
      ->capture_default_str();
  app.add_option("--min-iou", opt.min_mask_iou, "run-level mask IoU needed to associate objects")
      ->capture_default_str();
  app.add_option("--max-assoc-dist", opt.max_assoc_dist_m,
                 "max mean distance [m] for trajectory-based object association (no masks)")
      ->capture_default_str();
  app.add_option("--static-map-every", opt.static_map_every, "static map: use every n-th GT frame")
      ->capture_default_str();
  app.add_option("--model-every", opt.object_model_every, "object models: GT surface from every n-th frame")
      ->capture_default_str();
  app.add_option("--model-radius", opt.model_radius_m, "object models: completeness/accuracy distance [m]")
      ->capture_default_str();
  app.add_flag("-q,--quiet", quiet, "do not print the table");
  if (const int rc = dymslam::cli::parse(app, argc, argv); rc >= 0) return rc;

  dymslam::Result<dymslam::EvalReport> report = dymslam::evaluateRun(gt_dir, run_dir, opt);
  if (!report) {
    std::fprintf(stderr, "dymslam_eval: error: %s\n", report.message().c_str());
    return 1;
  }
  if (!quiet) std::cout << dymslam::formatReport(*report);
  int rc = 0;
  if (!json_path.empty()) {
    dymslam::Status s = dymslam::writeFileAtomic(json_path, dymslam::reportToJson(*report));
    if (!s) std::fprintf(stderr, "dymslam_eval: error: %s\n", s.message().c_str()), rc = 1;
  }
  if (!plot_path.empty()) {
    dymslam::Status s = dymslam::writeReportPlot(*report, plot_path);
    if (!s) std::fprintf(stderr, "dymslam_eval: error: %s\n", s.message().c_str()), rc = 1;
  }
  return rc;
}
