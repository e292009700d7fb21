// Dense 4D-reconstruction metrics of a run: static_map.ply and objects/<id>/model.ply.
#include "dymslam/core/ply_io.h"
#include "dymslam/eval/dense_metrics.h"
#include "dymslam/eval/evaluate.h"

namespace dymslam {

namespace {

Status scoreModel(const std::string& model_path, const SequenceGroundTruth& gt, const EvalOptions& opt,
                  GtDenseFrames* frames, ObjectResult* o) {
  Result<ColoredCloud> model = readPly(model_path);
  if (!model) return Error{model.message()};
  o->model_points = model->size();
  if (!frames || o->pose_pairs == 0 || model->size() == 0)
    return Status::Ok();  // no GT surface or no offset X
  auto obs = gt.objects.find(o->gt_id);
  if (obs == gt.objects.end()) return Status::Ok();
  Result<std::vector<Eigen::Vector3f>> samples =
      gtObjectSamples(obs->second, o->gt_id, gt.camera, frames, opt.object_model_every, opt.object_voxel_m);
  if (!samples) return Error{samples.message()};
  o->model_gt_samples = samples->size();
  if (samples->empty()) return Status::Ok();
  // T_est ≈ T_gt X: a model point p (estimated object frame) is X p in the GT object frame.
  const Eigen::Matrix3f R = o->offset.linear().cast<float>();
  const Eigen::Vector3f t = o->offset.translation().cast<float>();
  std::vector<Eigen::Vector3f> in_gt;
  in_gt.reserve(model->size());
  for (const Eigen::Vector3f& p : model->xyz) in_gt.push_back(R * p + t);
  const CoverageStats c = modelCoverage(*samples, in_gt, opt.model_radius_m);
  o->model_completeness = c.completeness();
  o->model_accuracy = c.accuracy();
  return Status::Ok();
}

}  // namespace

Status evaluateDense(const std::string& gt_dir, const SequenceGroundTruth& gt, const RunOutput& run,
                     const EvalOptions& opt, EvalReport* report) {
  report->model_radius_m = opt.model_radius_m;
  bool any_model = false;
  for (const auto& o : report->objects) any_model |= o.est_id && run.object_models.count(*o.est_id);
  if (run.static_map_ply.empty() && !any_model) return Status::Ok();

  const bool dense_gt = report->gt_kind == "sequence" && hasGtDense(gt_dir);
  std::optional<GtDenseFrames> frames;
  if (dense_gt) {
    Result<StereoRig> rig = loadGtDenseRig(gt_dir);
    if (!rig) return Error{rig.message()};
    frames.emplace(gt_dir, *rig);
  }
  if (!run.static_map_ply.empty()) {
    Result<ColoredCloud> map = readPly(run.static_map_ply);
    if (!map) return Error{map.message()};
    StaticMapResult s;
    s.points = map->size();
    if (!frames) {
      s.note = "ground truth has no depth/, masks/ and calib.txt";
    } else {
      Result<StaticMapEval> e =
          evaluateStaticMapAgainstGt(map->xyz, gt.camera, &*frames, opt.static_map_every, opt.ghost_tol_px);
      if (!e) return Error{e.message()};
      s.gt_frames = e->frames;
      s.evaluated = e->stats.evaluated;
      s.evaluated_static = e->stats.evaluated_static;
      if (e->stats.evaluated) s.ghost_share = e->stats.ghost_share();
      if (e->stats.evaluated_static) s.consistent_share = e->stats.consistent_share();
      if (e->frames == 0)
        s.note = "no ground-truth depth frame found";
      else if (!e->stats.evaluated)
        s.note = "no map point projects onto a known ground-truth pixel";
    }
    report->static_map = s;
  }
  for (auto& o : report->objects) {
    if (!o.est_id) continue;
    auto m = run.object_models.find(*o.est_id);
    if (m == run.object_models.end()) continue;
    Status s = scoreModel(m->second, gt, opt, frames ? &*frames : nullptr, &o);
    if (!s) return s;
  }
  return Status::Ok();
}

}  // namespace dymslam
