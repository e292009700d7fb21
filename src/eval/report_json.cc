#include <nlohmann/json.hpp>

#include "dymslam/eval/evaluate.h"

namespace dymslam {

namespace {
template <class T>
nlohmann::json opt(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
}  // namespace

std::string reportToJson(const EvalReport& r) {
  nlohmann::json j;
  j["gt_dir"] = r.gt_dir;
  j["run_dir"] = r.run_dir;
  j["gt_kind"] = r.gt_kind;
  j["time_tolerance_s"] = r.time_tolerance_s;
  const CameraResult& c = r.camera;
  nlohmann::json cam;
  cam["gt_frames"] = c.gt_frames;
  cam["est_poses"] = c.est_poses;
  cam["matched"] = c.matched;
  cam["gt_frames_without_estimate"] = c.gt_frames_without_estimate;
  cam["ate_rmse_m"] = opt(c.ate_rmse_m);
  cam["ate_rmse_unaligned_m"] = opt(c.ate_rmse_unaligned_m);
  cam["rot_rmse_deg"] = opt(c.rot_rmse_deg);
  cam["rot_rmse_aligned_deg"] = opt(c.rot_rmse_aligned_deg);
  cam["sim3_scale"] = opt(c.sim3_scale);
  cam["rpe_trans_rmse_m"] = opt(c.rpe_trans_rmse_m);
  cam["rpe_rot_rmse_deg"] = opt(c.rpe_rot_rmse_deg);
  cam["path_length_m"] = c.path_length_m;
  cam["ate_percent_of_path"] = opt(c.ate_percent_of_path);
  cam["t_rel_percent"] = opt(c.t_rel_percent);
  cam["r_rel_deg_per_100m"] = opt(c.r_rel_deg_per_100m);
  j["camera"] = cam;
  nlohmann::json objs = nlohmann::json::object();
  for (const auto& o : r.objects) {
    nlohmann::json x;
    x["est_id"] = opt(o.est_id);
    x["associated_by"] = o.associated_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.associated_by);
    x["frames_visible"] = o.frames_visible;
    x["frames_visible_min_px"] = o.frames_visible_min_px;
    x["frames_tracked_min_px"] = o.frames_tracked_min_px;
    x["tracked_fraction"] = opt(o.tracked_fraction);
    x["pose_pairs"] = o.pose_pairs;
    x["pos_rmse_m"] = opt(o.pos_rmse_m);
    x["rot_rmse_deg"] = opt(o.rot_rmse_deg);
    x["motion_trans_rmse_m"] = opt(o.motion_trans_rmse_m);
    x["motion_rot_rmse_deg"] = opt(o.motion_rot_rmse_deg);
    x["velocity_frames"] = o.velocity_frames;
    x["velocity_rmse_mps"] = opt(o.velocity_rmse_mps);
    x["angular_velocity_rmse_dps"] = opt(o.angular_velocity_rmse_dps);
    x["velocity_sigma_rms_mps"] = opt(o.velocity_sigma_rms_mps);
    x["angular_velocity_sigma_rms_dps"] = opt(o.angular_velocity_sigma_rms_dps);
    x["prediction_frames_0_5s"] = o.prediction_frames_0_5s;
    x["prediction_frames_1s"] = o.prediction_frames_1s;
    x["prediction_error_0_5s_m"] = opt(o.prediction_error_0_5s_m);
    x["prediction_error_1s_m"] = opt(o.prediction_error_1s_m);
    x["mask_iou_mean"] = opt(o.mask_iou_mean);
    x["mask_iou_frames"] = o.mask_iou.size();
    x["feature_precision"] = opt(o.feature_precision);
    x["feature_recall"] = opt(o.feature_recall);
    x["model_points"] = opt(o.model_points);
    x["model_gt_samples"] = o.model_gt_samples;
    x["model_completeness"] = opt(o.model_completeness);
    x["model_accuracy"] = opt(o.model_accuracy);
    objs[std::to_string(o.gt_id)] = x;
  }
  j["objects"] = objs;
  if (r.static_map) {
    const StaticMapResult& m = *r.static_map;
    nlohmann::json sm;
    sm["points"] = m.points;
    sm["gt_frames"] = m.gt_frames;
    sm["evaluated"] = opt(m.evaluated);
    sm["evaluated_static"] = opt(m.evaluated_static);
    sm["ghost_share"] = opt(m.ghost_share);
    sm["consistent_share"] = opt(m.consistent_share);
    sm["note"] = m.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.note);
    j["static_map"] = sm;
  } else {
    j["static_map"] = nullptr;
  }
  j["run_has_masks"] = r.run_has_masks;
  j["run_has_objects"] = r.run_has_objects;
  j["estimated_object_ids"] = r.estimated_ids;
  j["false_objects"] = r.false_objects;
  j["false_object_count"] = r.false_objects.size();
  j["feature_label_frames"] = r.feature_label_frames;
  j["static_features_as_object"] = opt(r.static_features_as_object);
  return j.dump(2) + "\n";
}

}  // namespace dymslam
