#include <filesystem>
#include <set>

#include "dymslam/core/logging.h"
#include "dymslam/eval/association.h"
#include "dymslam/eval/camera_metrics.h"
#include "dymslam/eval/evaluate.h"
#include "dymslam/eval/feature_label_metrics.h"
#include "dymslam/eval/object_association.h"
#include "dymslam/eval/object_metrics.h"
#include "dymslam/eval/velocity_metrics.h"

namespace dymslam {

namespace fs = std::filesystem;

namespace {

void merge(const MaskOverlap& a, MaskOverlap* into) {
  for (const auto& [k, n] : a.intersection) into->intersection[k] += n;
  for (const auto& [k, n] : a.gt_area) into->gt_area[k] += n;
  for (const auto& [k, n] : a.est_area) into->est_area[k] += n;
}

// Per-frame overlaps of the GT and run masks, for frames where both exist.
std::map<int, MaskOverlap> frameOverlaps(const std::string& gt_dir, const std::string& run_dir, int frames) {
  std::map<int, MaskOverlap> out;
  for (int f = 0; f < frames; ++f) {
    const std::string rp = maskPath(run_dir, f), gp = maskPath(gt_dir, f);
    if (!fs::exists(rp) || !fs::exists(gp)) continue;
    Result<cv::Mat> g = readLabelImage(gp), e = readLabelImage(rp);
    if (!g || !e) {
      LOG_WARN << "mask frame " << f << " skipped: " << (!g ? g.message() : e.message());
      continue;
    }
    if (g->size() != e->size()) {
      LOG_WARN << "mask frame " << f << " skipped: '" << rp << "' is " << e->cols << "x" << e->rows
               << ", ground truth is " << g->cols << "x" << g->rows;
      continue;
    }
    out[f].add(*g, *e);
  }
  return out;
}

void scoreObject(const std::vector<ObjectObservation>& obs, const Trajectory* est,
                 const std::vector<VelocityRow>* velocity, const std::vector<PredictionRow>* prediction,
                 const std::map<int, MaskOverlap>* masks, const EvalOptions& opt, double tol,
                 ObjectResult* o) {
  o->frames_visible = static_cast<int>(obs.size());
  for (const auto& ob : obs) o->frames_visible_min_px += ob.visible_pixels >= opt.min_visible_pixels;
  std::vector<ObjectPosePair> pairs;
  if (est) {
    std::vector<double> et, gtt;
    for (const auto& p : *est) et.push_back(p.t);
    for (const auto& ob : obs) gtt.push_back(ob.t);
    for (const auto& m : associateByTime(et, gtt, tol)) {
      pairs.push_back({obs[m.gt].frame, obs[m.gt].T_world_object, (*est)[m.est].T});
      o->frames_tracked_min_px += obs[m.gt].visible_pixels >= opt.min_visible_pixels;
    }
  }
  if (o->frames_visible_min_px > 0)
    o->tracked_fraction = static_cast<double>(o->frames_tracked_min_px) / o->frames_visible_min_px;
  o->pose_pairs = static_cast<int>(pairs.size());
  if (!pairs.empty()) {
    o->offset = solveObjectOffset(pairs);
    o->pos_rmse_m = rmse(objectPositionErrors(pairs, o->offset));
    o->rot_rmse_deg = rmse(objectRotationErrorsDeg(pairs, o->offset));
    const ObjectMotionError me = objectMotionError(pairs, o->offset);
    o->motion_trans_rmse_m = me.trans_rmse_m;
    o->motion_rot_rmse_deg = me.rot_rmse_deg;
    const SE3 Xinv = o->offset.inverse();
    for (const auto& p : pairs) o->est_pos.push_back((p.est * Xinv).translation());
    if (velocity || prediction) {
      const ObjectVelocityScore v = scoreObjectVelocity(obs, velocity ? *velocity : std::vector<VelocityRow>{},
                                                        prediction ? *prediction : std::vector<PredictionRow>{},
                                                        o->offset, tol, {0.5, 1.0});
      o->velocity_frames = v.velocity_frames;
      o->velocity_rmse_mps = v.velocity_rmse_mps;
      o->angular_velocity_rmse_dps = v.angular_velocity_rmse_dps;
      o->velocity_sigma_rms_mps = v.velocity_sigma_rms_mps;
      o->angular_velocity_sigma_rms_dps = v.angular_velocity_sigma_rms_dps;
      o->prediction_frames_0_5s = v.prediction_frames.at(0.5);
      o->prediction_frames_1s = v.prediction_frames.at(1.0);
      o->prediction_error_0_5s_m = v.prediction_rmse_m.at(0.5);
      o->prediction_error_1s_m = v.prediction_rmse_m.at(1.0);
    }
  }
  for (const auto& ob : obs) o->gt_pos.push_back(ob.T_world_object.translation());
  if (masks && !masks->empty()) {
    double sum = 0;
    for (const auto& ob : obs) {
      auto it = masks->find(ob.frame);
      if (it == masks->end()) continue;
      const MaskOverlap& m = it->second;
      const long ga = m.gt_area.count(o->gt_id) ? m.gt_area.at(o->gt_id) : 0;
      const long ea = o->est_id && m.est_area.count(*o->est_id) ? m.est_area.at(*o->est_id) : 0;
      if (ga + ea == 0) continue;
      const double iou = o->est_id ? m.iou(o->gt_id, *o->est_id) : 0.0;
      o->mask_iou.push_back({ob.frame, iou});
      sum += iou;
    }
    if (!o->mask_iou.empty()) o->mask_iou_mean = sum / o->mask_iou.size();
  }
}

// Feature labels against the GT masks of the frames both have (after the association).
void scoreFeatureLabels(const std::string& gt_masks_dir, const std::string& labels_path, EvalReport* report) {
  Result<std::map<int, std::vector<FeatureLabelRow>>> rows = readFeatureLabels(labels_path);
  if (!rows) {
    LOG_WARN << "feature labels not scored: " << rows.message();
    return;
  }
  FeatureLabelCounts counts;
  for (const auto& [f, r] : *rows) {
    const std::string gp = maskPath(gt_masks_dir, f);
    if (!fs::exists(gp)) continue;
    Result<cv::Mat> g = readLabelImage(gp);
    if (!g) {
      LOG_WARN << "feature labels of frame " << f << " skipped: " << g.message();
      continue;
    }
    counts.add(*g, r);
    ++report->feature_label_frames;
  }
  if (report->feature_label_frames == 0) return;
  report->static_features_as_object = counts.staticAsObject();
  for (ObjectResult& o : report->objects) {
    if (!o.est_id) continue;
    o.feature_precision = counts.precision(o.gt_id, *o.est_id);
    o.feature_recall = counts.recall(o.gt_id, *o.est_id);
  }
}

}  // namespace

void evaluateObjects(const SequenceGroundTruth& gt, const RunOutput& run, const EvalOptions& opt, double tol,
                     EvalReport* report) {
  report->run_has_masks = !run.masks_dir.empty();
  report->run_has_objects = !run.objects.empty();
  const bool use_masks = report->run_has_masks && !gt.masks_dir.empty();
  std::map<int, MaskOverlap> frames;
  MaskOverlap total;
  if (use_masks) {
    frames = frameOverlaps(gt.masks_dir, run.masks_dir, static_cast<int>(gt.camera.size()));
    for (const auto& [f, m] : frames) merge(m, &total);
  }
  std::set<int> ids;
  for (const auto& [id, t] : run.objects) ids.insert(id);
  for (const auto& [id, n] : total.est_area) ids.insert(id);
  report->estimated_ids.assign(ids.begin(), ids.end());

  const std::map<int, int> assign =
      use_masks ? greedyAssign(maskCandidates(total, opt.min_mask_iou))
                : greedyAssign(trajectoryCandidates(gt.objects, run.objects, tol, opt.max_assoc_dist_m));
  std::set<int> used;
  for (const auto& [gid, obs] : gt.objects) {
    ObjectResult o;
    o.gt_id = gid;
    auto a = assign.find(gid);
    const Trajectory* est = nullptr;
    const std::vector<VelocityRow>* velocity = nullptr;
    const std::vector<PredictionRow>* prediction = nullptr;
    if (a != assign.end()) {
      o.est_id = a->second;
      o.associated_by = use_masks ? "mask" : "trajectory";
      used.insert(a->second);
      auto t = run.objects.find(a->second);
      if (t != run.objects.end()) est = &t->second;
      if (auto v = run.velocities.find(a->second); v != run.velocities.end()) velocity = &v->second;
      if (auto p = run.predictions.find(a->second); p != run.predictions.end()) prediction = &p->second;
    }
    scoreObject(obs, est, velocity, prediction, use_masks ? &frames : nullptr, opt, tol, &o);
    report->objects.push_back(std::move(o));
  }
  for (int id : report->estimated_ids)
    if (!used.count(id)) report->false_objects.push_back(id);
  if (!run.feature_labels.empty() && !gt.masks_dir.empty()) scoreFeatureLabels(gt.masks_dir, run.feature_labels, report);
}

}  // namespace dymslam
