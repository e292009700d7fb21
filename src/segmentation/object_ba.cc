#include "dymslam/segmentation/object_ba.h"

#include <algorithm>
#include <map>
#include <unordered_map>

#include "dymslam/mapping/local_bundle_adjuster.h"

namespace dymslam {

void renameWindowKey(std::deque<ObjectWindowFrame>* window, long from, long to) {
  for (ObjectWindowFrame& f : *window)
    for (auto& o : f.obs)
      if (o.first == from) o.first = to;
}

ObjectBaStats adjustObjectWindow(const StereoRig& rig, std::deque<ObjectWindowFrame>* window, ObjectPoints* points,
                                 const ObjectBaOptions& opt) {
  ObjectBaStats st;
  if (window->size() < 3) return st;
  MapSnapshot snap;
  std::unordered_map<long, MapPointId> pid;
  std::map<std::int64_t, long> key_of;
  for (std::size_t k = 0; k < window->size(); ++k) {
    const ObjectWindowFrame& f = (*window)[k];
    Keyframe kf;
    kf.id = KeyframeId(static_cast<std::int64_t>(k));
    kf.frame_index = f.index;
    kf.seq = static_cast<std::int64_t>(k);
    kf.T_world_kf = f.T_object_camera;
    for (const auto& [key, uvr] : f.obs) {
      const auto it = points->find(key);
      if (it == points->end()) continue;
      auto [pit, fresh] = pid.emplace(key, MapPointId(static_cast<std::int64_t>(pid.size())));
      if (fresh) {
        MapPoint p;
        p.id = pit->second;
        p.p_world = it->second.p_obj;
        key_of[pit->second.value] = key;
        snap.points.emplace(p.id, p);
      }
      MapPoint& mp = snap.points.at(pit->second);
      if (!mp.observers.empty() && mp.observers.back() == kf.id) continue;  // one observation per frame
      mp.observers.push_back(kf.id);
      Observation o;
      o.point = pit->second;
      o.u_l = uvr.x();
      o.v = uvr.y();
      o.u_r = uvr.z();
      kf.observations.push_back(o);
      ++st.observations;
    }
    snap.keyframes.emplace(kf.id, std::move(kf));
  }
  if (st.observations < 12) return st;
  BaParams bp;
  bp.max_iterations = opt.max_iterations;
  bp.time_budget_ms = opt.time_budget_ms;
  bp.disparity_weight = opt.disparity_weight;
  bp.always_fix_oldest = true;
  std::vector<MotionPrior> priors;
  if (opt.prior_rot_rad > 0 && opt.prior_trans_m > 0)
    for (std::size_t k = 2; k < window->size(); ++k) {
      const ObjectWindowFrame &a = (*window)[k - 2], &b = (*window)[k - 1], &c = (*window)[k];
      if (b.index != a.index + 1 || c.index != b.index + 1) continue;
      MotionPrior mp;
      mp.a = KeyframeId(static_cast<std::int64_t>(k - 2));
      mp.b = KeyframeId(static_cast<std::int64_t>(k - 1));
      mp.c = KeyframeId(static_cast<std::int64_t>(k));
      mp.A_a = a.T_world_camera;
      mp.A_b = b.T_world_camera;
      mp.A_c = c.T_world_camera;
      mp.sigma_rot_rad = opt.prior_rot_rad;
      mp.sigma_trans_m = opt.prior_trans_m;
      priors.push_back(mp);
    }
  std::vector<RelativePosePrior> measured;
  if (opt.motion_rot_rad > 0 && opt.motion_trans_m > 0)
    for (std::size_t k = 1; k < window->size(); ++k) {
      const ObjectWindowFrame &a = (*window)[k - 1], &b = (*window)[k];
      if (!b.has_motion || b.index != a.index + 1) continue;
      RelativePosePrior rp;
      rp.a = KeyframeId(static_cast<std::int64_t>(k - 1));
      rp.b = KeyframeId(static_cast<std::int64_t>(k));
      rp.Z_ab = b.T_prev_this;
      rp.sigma_rot_rad = opt.motion_rot_rad;
      rp.sigma_trans_m = opt.motion_trans_m;
      measured.push_back(rp);
    }
  LocalBundleAdjuster ba(rig, bp);
  MapCommit commit;
  const BaResult r = ba.solve(snap, nullptr, &commit, &priors, &measured);
  st.ran = true;
  st.frames = static_cast<int>(window->size());
  st.points = r.points_optimised;
  st.outliers = r.outliers_removed;
  st.time_ms = r.time_ms;
  const std::int64_t newest = static_cast<std::int64_t>(window->size()) - 1;
  for (const auto& [id, T] : commit.poses) {
    if (id.value != newest) continue;
    const SE3 before = window->back().T_object_camera.inverse(), after = T.inverse();
    const double shift = (after.translation() - before.translation()).norm();
    const double turn = Eigen::AngleAxisd(after.linear() * before.linear().transpose()).angle();
    if (!after.matrix().allFinite() || after.translation().z() <= 0 || shift > opt.max_shift_m || turn > opt.max_turn_rad) {
      st.rejected = true;
      return st;
    }
  }
  for (const auto& [id, T] : commit.poses) (*window)[static_cast<std::size_t>(id.value)].T_object_camera = T;
  for (const auto& [id, p] : commit.points) (*points)[key_of.at(id.value)].p_obj = p;
  for (const auto& [kf, p] : commit.erase_observations) {
    auto& obs = (*window)[static_cast<std::size_t>(kf.value)].obs;
    const long key = key_of.at(p.value);
    obs.erase(std::remove_if(obs.begin(), obs.end(), [&](const auto& o) { return o.first == key; }), obs.end());
  }
  return st;
}

}  // namespace dymslam
