#include <cstdio>
#include <sstream>

#include "dymslam/eval/evaluate.h"

namespace dymslam {

namespace {
template <class T>
std::string fmt(const std::optional<T>& v, const char* f = "%.4f") {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, static_cast<double>(*v));
  return buf;
}
std::string row(const std::string& name, const std::string& value) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "  %-34s %s\n", name.c_str(), value.c_str());
  return buf;
}
}  // namespace

std::string formatReport(const EvalReport& r) {
  const CameraResult& c = r.camera;
  std::ostringstream s;
  s << "Ground truth: " << r.gt_dir << " (" << r.gt_kind << ")\nRun:          " << r.run_dir << "\n\nCamera ("
    << c.matched << " of " << c.gt_frames << " GT frames matched, " << c.est_poses
    << " estimated poses, tolerance " << fmt(std::optional<double>(r.time_tolerance_s), "%.4f") << " s)\n";
  s << row("ATE RMSE, SE(3)-aligned [m]", fmt(c.ate_rmse_m))
    << row("ATE RMSE, unaligned [m]", fmt(c.ate_rmse_unaligned_m))
    << row("rotation RMSE [deg]", fmt(c.rot_rmse_deg, "%.3f"))
    << row("rotation RMSE, SE(3)-aligned [deg]", fmt(c.rot_rmse_aligned_deg, "%.3f"))
    << row("Sim(3) scale", fmt(c.sim3_scale, "%.4f"))
    << row("RPE translation RMSE [m/frame]", fmt(c.rpe_trans_rmse_m))
    << row("RPE rotation RMSE [deg/frame]", fmt(c.rpe_rot_rmse_deg, "%.3f"))
    << row("path length [m]", fmt(std::optional<double>(c.path_length_m), "%.2f"))
    << row("ATE / path length [%]", fmt(c.ate_percent_of_path, "%.3f"))
    << row("KITTI t_rel [%]", fmt(c.t_rel_percent, "%.3f"))
    << row("KITTI r_rel [deg/100m]", fmt(c.r_rel_deg_per_100m, "%.3f"))
    << row("GT frames without estimate", std::to_string(c.gt_frames_without_estimate));
  if (!r.objects.empty()) {
    s << "\nObjects (run " << (r.run_has_masks ? "has" : "has no") << " masks, "
      << (r.run_has_objects ? "has" : "has no") << " object trajectories)\n";
    char buf[256];
    std::snprintf(buf, sizeof(buf), "  %5s %6s %7s %8s %9s %8s %9s %9s %8s\n", "gt_id", "est_id", "visible",
                  "tracked", "pos[m]", "rot[deg]", "mot_t[m]", "mot_r[deg]", "IoU");
    s << buf;
    for (const auto& o : r.objects) {
      std::snprintf(buf, sizeof(buf), "  %5d %6s %7d %8s %9s %8s %9s %9s %8s\n", o.gt_id,
                    o.est_id ? std::to_string(*o.est_id).c_str() : "-", o.frames_visible,
                    fmt(o.tracked_fraction, "%.3f").c_str(), fmt(o.pos_rmse_m).c_str(),
                    fmt(o.rot_rmse_deg, "%.3f").c_str(), fmt(o.motion_trans_rmse_m).c_str(),
                    fmt(o.motion_rot_rmse_deg, "%.3f").c_str(), fmt(o.mask_iou_mean, "%.3f").c_str());
      s << buf;
    }
    s << "  (tracked = fraction of frames with >= min visible pixels that have an estimate)\n";
    bool velocities = false;
    for (const auto& o : r.objects) velocities |= o.velocity_frames > 0 || o.prediction_frames_0_5s > 0;
    if (velocities) {
      s << "\nVelocity and prediction (velocity.txt, prediction.txt; the estimated origin's point of the GT object)\n";
      std::snprintf(buf, sizeof(buf), "  %5s %6s %7s %8s %8s %10s %10s %9s %9s\n", "gt_id", "est_id", "frames",
                    "v[m/s]", "sig_v", "w[deg/s]", "sig_w", "pred0.5[m]", "pred1[m]");
      s << buf;
      for (const auto& o : r.objects) {
        if (o.velocity_frames == 0 && o.prediction_frames_0_5s == 0) continue;
        std::snprintf(buf, sizeof(buf), "  %5d %6s %7d %8s %8s %10s %10s %9s %9s\n", o.gt_id,
                      o.est_id ? std::to_string(*o.est_id).c_str() : "-", o.velocity_frames,
                      fmt(o.velocity_rmse_mps).c_str(), fmt(o.velocity_sigma_rms_mps).c_str(),
                      fmt(o.angular_velocity_rmse_dps, "%.3f").c_str(),
                      fmt(o.angular_velocity_sigma_rms_dps, "%.3f").c_str(), fmt(o.prediction_error_0_5s_m).c_str(),
                      fmt(o.prediction_error_1s_m).c_str());
        s << buf;
      }
      s << "  (RMSE over frames; sig = RMS of sqrt(3) sigma, the error norm the file's sigma expects)\n";
    }
    if (r.feature_label_frames > 0) {
      s << "\nFeature labels (feature_labels.txt, " << r.feature_label_frames << " frames, against the GT masks)\n";
      std::snprintf(buf, sizeof(buf), "  %5s %6s %10s %8s\n", "gt_id", "est_id", "precision", "recall");
      s << buf;
      for (const auto& o : r.objects) {
        std::snprintf(buf, sizeof(buf), "  %5d %6s %10s %8s\n", o.gt_id, o.est_id ? std::to_string(*o.est_id).c_str() : "-",
                      fmt(o.feature_precision, "%.3f").c_str(), fmt(o.feature_recall, "%.3f").c_str());
        s << buf;
      }
      s << row("static features labelled an object", fmt(r.static_features_as_object, "%.4f"));
    }
    bool models = false;
    for (const auto& o : r.objects) models |= o.model_points.has_value();
    if (models) {
      s << "\nObject models (model.ply in the GT object frame via the offset X; within "
        << fmt(std::optional<double>(r.model_radius_m * 100), "%.1f") << " cm)\n";
      std::snprintf(buf, sizeof(buf), "  %5s %6s %8s %10s %12s %9s\n", "gt_id", "est_id", "points",
                    "gt_samples", "completeness", "accuracy");
      s << buf;
      for (const auto& o : r.objects) {
        if (!o.model_points) continue;
        std::snprintf(buf, sizeof(buf), "  %5d %6d %8zu %10zu %12s %9s\n", o.gt_id, *o.est_id,
                      *o.model_points, o.model_gt_samples, fmt(o.model_completeness, "%.3f").c_str(),
                      fmt(o.model_accuracy, "%.3f").c_str());
        s << buf;
      }
    }
  }
  if (r.static_map) {
    const StaticMapResult& m = *r.static_map;
    s << "\nStatic map (static_map.ply, " << m.gt_frames << " GT depth frames, no alignment)\n"
      << row("points", std::to_string(m.points))
      << row("evaluated (on a known GT pixel)", m.evaluated ? std::to_string(*m.evaluated) : "-")
      << row("ghost share", fmt(m.ghost_share))
      << row("evaluated on static background", m.evaluated_static ? std::to_string(*m.evaluated_static) : "-")
      << row("consistent share", fmt(m.consistent_share));
    if (!m.note.empty()) s << "  (" << m.note << ")\n";
  }
  s << "\nEstimated objects: " << r.estimated_ids.size()
    << ", false (no GT match): " << r.false_objects.size();
  if (!r.false_objects.empty()) {
    s << " [";
    for (size_t i = 0; i < r.false_objects.size(); ++i) s << (i ? " " : "") << r.false_objects[i];
    s << "]";
  }
  s << "\n";
  return s.str();
}

}  // namespace dymslam
