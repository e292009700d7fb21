// ObjectTracker: the per-object pose machinery (prediction, refinement against the
// stored points, recognition after a gap, growth, depth gate, window BA). See
// object_tracker.h; update() is in object_tracker.cc.
#include <algorithm>
#include <cmath>

#include "dymslam/segmentation/object_ba.h"
#include "dymslam/segmentation/object_matching.h"
#include "dymslam/segmentation/object_tracker.h"
#include "dymslam/segmentation/object_photometric.h"
#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {
namespace {

// Refines T (camera <- object) on the matches of stored points to stereo features (when there
// are at least min_matches) and returns the matches that fit it within fit_px.
std::vector<ObjectPointMatch> refineOnMatches(const ObjectPoints& points, const TrackedFrame& frame,
                                              const StereoRig& rig, const std::vector<ObjectPointMatch>& m,
                                              double huber_px, double fit_px, std::size_t min_matches, double disparity_weight,
                                              SE3* T) {
  if (m.size() < min_matches) return {};
  std::vector<Eigen::Vector3d> src, obs;
  for (const ObjectPointMatch& mm : m) {
    const Feature& f = frame.features[mm.feature];
    src.push_back(points.at(mm.key).p_obj);
    obs.emplace_back(f.kp.pt.x, f.kp.pt.y, f.u_right);
  }
  std::vector<ObjectPointMatch> fit;
  for (std::size_t k : refineAndFit(rig, src, obs, huber_px, fit_px, disparity_weight, T)) fit.push_back(m[k]);
  return fit;
}

// Features in the image box of `feats` grown by margin_px, within margin_m of their depth
// range, that no other object holds (claimed, except `feats` themselves); `feats` first.
std::vector<int> featuresAround(const TrackedFrame& frame, const std::vector<int>& feats,
                                const std::vector<char>& claimed, double margin_px, double margin_m) {
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9, z0 = 1e9, z1 = -1e9;
  std::vector<char> in(frame.features.size(), 0);
  for (int i : feats) {
    const Feature& f = frame.features[i];
    in[i] = 1;
    if (!f.hasDepth()) continue;
    u0 = std::min(u0, static_cast<double>(f.kp.pt.x));
    u1 = std::max(u1, static_cast<double>(f.kp.pt.x));
    v0 = std::min(v0, static_cast<double>(f.kp.pt.y));
    v1 = std::max(v1, static_cast<double>(f.kp.pt.y));
    z0 = std::min(z0, static_cast<double>(f.depth));
    z1 = std::max(z1, static_cast<double>(f.depth));
  }
  std::vector<int> out = feats;
  if (u1 < u0) return out;
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    if (in[i] || claimed[i] || !f.hasDepth()) continue;
    if (f.kp.pt.x < u0 - margin_px || f.kp.pt.x > u1 + margin_px || f.kp.pt.y < v0 - margin_px ||
        f.kp.pt.y > v1 + margin_px || f.depth < z0 - margin_m || f.depth > z1 + margin_m)
      continue;
    out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3d> ObjectTracker::featureSeeds(const TrackedFrame& frame, const std::vector<int>& feats) {
  std::vector<Eigen::Vector3d> seeds;
  for (int j : feats) {
    const Feature& g = frame.features[j];
    if (g.hasDepth()) seeds.emplace_back(g.kp.pt.x, g.kp.pt.y, g.depth);
  }
  return seeds;
}

std::vector<Eigen::Vector3d> ObjectTracker::pointSeeds(const ObjectState& obj, const SE3& T_co, std::uint64_t frame_index,
                                                       const StereoRig& rig) const {
  std::vector<Eigen::Vector3d> seeds;
  for (const auto& [key, p] : obj.points) {
    if (frame_index > p.last_seen + static_cast<std::uint64_t>(params_.persist_pixel_age)) continue;
    const Eigen::Vector3d c = T_co * p.p_obj;
    if (c.z() <= 0.1) continue;
    const double u = rig.fx * c.x() / c.z() + rig.cx, v = rig.fy * c.y() / c.z() + rig.cy;
    if (u < 0 || v < 0 || u > rig.width - 1 || v > rig.height - 1) continue;
    seeds.emplace_back(u, v, c.z());
  }
  return seeds;
}

// Features next to the seeds (image radius, depth) that are not labelled with another
// object and whose frame-to-frame 3D-3D motion fits the object's motion at least as well
// as the camera's ego-motion join it.
void ObjectTracker::growFeatures(const TrackedFrame& frame, const StereoRig& rig, const ObjectState& obj,
                                 const std::vector<char>& claimed, const std::vector<int>& labels,
                                 const std::vector<Eigen::Vector3d>& seeds, std::vector<int>* feats) const {
  if (seeds.empty()) return;
  const double r2 = params_.grow_radius_px * params_.grow_radius_px;
  std::vector<int> add;
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    if (claimed[i] || labels[i] > 0 || !f.hasDepth() || f.u_right < 0 || f.track_id < 0) continue;
    bool near = false;
    for (const Eigen::Vector3d& g : seeds) {
      const double du = f.kp.pt.x - g.x(), dv = f.kp.pt.y - g.y();
      if (du * du + dv * dv <= r2 && std::abs(f.depth - g.z()) <= params_.grow_depth_m) {
        near = true;
        break;
      }
    }
    if (!near) continue;
    // The oldest sample of the track within the window whose camera and object poses are
    // known: a long baseline separates a slow object from the background.
    const auto th = track_history_.find(f.track_id);
    if (th == track_history_.end()) continue;
    for (const auto& [idx, p_then] : th->second) {
      if (idx >= frame.index) break;
      if (idx + params_.grow_window_frames < th->second.back().first) continue;  // within the window of its last sample
      const auto cam = camera_poses_.find(idx);
      const auto oit = std::find_if(obj.T_co_history.begin(), obj.T_co_history.end(),
                                    [idx = idx](const auto& e) { return e.first == idx; });
      if (cam == camera_poses_.end() || oit == obj.T_co_history.end()) continue;
      const SE3 M_obj = obj.T_co * oit->second.inverse();
      const SE3 M_ego = frame.T_world_camera.inverse() * cam->second;
      const Eigen::Vector3d obs(f.kp.pt.x, f.kp.pt.y, f.u_right);
      const double r_obj = stereoReprojectionError(rig, M_obj, p_then, obs);
      if (r_obj <= params_.object_huber_px && r_obj + params_.grow_margin_px <= stereoReprojectionError(rig, M_ego, p_then, obs))
        add.push_back(static_cast<int>(i));
      break;
    }
  }
  feats->insert(feats->end(), add.begin(), add.end());
}

void ObjectTracker::recordTracks(const TrackedFrame& frame) {
  // the samples growth and the back-fill look at
  const std::uint64_t keep = static_cast<std::uint64_t>(std::max(params_.grow_window_frames, params_.backfill_frames));
  for (const Feature& f : frame.features) {
    if (f.track_id < 0 || !f.hasDepth()) continue;
    auto& h = track_history_[f.track_id];
    h.emplace_back(frame.index, f.p_cur);
    while (!h.empty() && h.front().first + keep < frame.index) h.pop_front();
  }
  if (frame.index % 16 == 0)
    for (auto it = track_history_.begin(); it != track_history_.end();)
      it = it->second.empty() || it->second.back().first + keep < frame.index
               ? track_history_.erase(it)
               : std::next(it);
}

// Features far in depth from the object's median (a corner on its silhouette can take the
// background's disparity) leave it: |z - median| > max(depth_gate_m, 3 * 1.4826 * MAD).
void ObjectTracker::gateDepth(const TrackedFrame& frame, std::vector<int>* feats) const {
  if (params_.depth_gate_m <= 0) return;
  std::vector<double> z;
  for (int i : *feats)
    if (frame.features[i].hasDepth()) z.push_back(frame.features[i].depth);
  if (z.size() < 5) return;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double med = z[z.size() / 2];
  for (double& v : z) v = std::abs(v - med);
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double gate = std::max(params_.depth_gate_m, 3 * 1.4826 * z[z.size() / 2]);
  feats->erase(std::remove_if(feats->begin(), feats->end(),
                              [&](int i) {
                                const Feature& f = frame.features[i];
                                return f.hasDepth() && std::abs(f.depth - med) > gate;
                              }),
               feats->end());
}

void ObjectTracker::gateConnected(const TrackedFrame& frame, const std::vector<char>& from_cluster,
                                  std::vector<int>* feats) const {
  const int n = static_cast<int>(feats->size());
  if (params_.coherence_radius_px <= 0 || n < 2) return;
  // Components linked by image distance and agreeing disparity (as the segmenter splits clusters).
  const double r2 = params_.coherence_radius_px * params_.coherence_radius_px;
  std::vector<int> comp(n, -1), size, own;
  for (int s = 0; s < n; ++s) {
    if (comp[s] >= 0) continue;
    const int id = static_cast<int>(size.size());
    size.push_back(0);
    own.push_back(0);
    std::vector<int> stack = {s};
    comp[s] = id;
    while (!stack.empty()) {
      const Feature& a = frame.features[(*feats)[stack.back()]];
      ++size[id];
      own[id] += from_cluster[(*feats)[stack.back()]];
      stack.pop_back();
      for (int b = 0; b < n; ++b) {
        if (comp[b] >= 0) continue;
        const Feature& fb = frame.features[(*feats)[b]];
        const double du = a.kp.pt.x - fb.kp.pt.x, dv = a.kp.pt.y - fb.kp.pt.y;
        if (du * du + dv * dv > r2) continue;
        if (a.hasDepth() && fb.hasDepth()) {
          const double da = a.kp.pt.x - a.u_right, db = fb.kp.pt.x - fb.u_right;
          if (std::abs(da - db) > 1.0 + params_.split_disparity_ratio * std::max(da, db)) continue;
        }
        comp[b] = id;
        stack.push_back(b);
      }
    }
  }
  if (size.size() < 2) return;
  // the main part: the most motion-cluster features, then the most features
  int main = 0;
  for (int c = 1; c < static_cast<int>(size.size()); ++c)
    if (own[c] > own[main] || (own[c] == own[main] && size[c] > size[main])) main = c;
  std::vector<int> keep;
  for (int j = 0; j < n; ++j)
    if (comp[j] == main || size[comp[j]] >= params_.coherence_min_share * size[main]) keep.push_back((*feats)[j]);
  *feats = std::move(keep);
}

// This frame joins the object's window (observations of its stored points), which is then
// bundle-adjusted; the object's pose is the adjusted newest frame.
std::vector<long> ObjectTracker::adjustWindow(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats,
                                              const StereoRig& rig) {
  ObjectWindowFrame wf;
  wf.index = frame.index;
  wf.T_object_camera = obj->T_co.inverse();
  wf.T_world_camera = frame.T_world_camera;
  if (obj->photo_motion && obj->photo_motion->first == frame.index) {
    wf.has_motion = true;
    wf.T_prev_this = obj->photo_motion->second;
  }
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (f.track_id < 0 || !f.hasDepth() || f.u_right < 0 || !obj->points.count(f.track_id)) continue;
    wf.obs.emplace_back(f.track_id, Eigen::Vector3d(f.kp.pt.x, f.kp.pt.y, f.u_right));
  }
  if (!obj->window.empty() && frame.index > obj->window.back().index + static_cast<std::uint64_t>(params_.persist_max_gap))
    obj->window.clear();  // seen again after long: the old frames no longer anchor it
  const auto wf_obs = wf.obs;
  obj->window.push_back(std::move(wf));
  while (static_cast<int>(obj->window.size()) > params_.object_ba_window) obj->window.pop_front();
  // No time budget: the result must not depend on the machine load (runs are deterministic).
  // A diverged solve (> max_jump_m or 20 deg for the newest frame) keeps the tracked pose.
  ObjectBaOptions opt;
  opt.max_iterations = params_.object_ba_iterations;
  opt.max_shift_m = params_.max_jump_m;
  opt.max_turn_rad = 0.35;
  opt.prior_rot_rad = params_.motion_prior_rot_deg * M_PI / 180.0;
  opt.prior_trans_m = params_.motion_prior_trans_m;
  opt.disparity_weight = params_.disparity_weight;
  opt.motion_rot_rad = params_.photometric_sigma_rot_deg * M_PI / 180.0;
  opt.motion_trans_m = params_.photometric_sigma_trans_m;
  const ObjectBaStats st = adjustObjectWindow(rig, &obj->window, &obj->points, opt);
  if (!st.ran || st.rejected) return {};
  obj->T_co = obj->window.back().T_object_camera.inverse();
  obj->T_wo = frame.T_world_camera * obj->T_co;
  // A point whose newest observation the solve rejected does not move with the object.
  std::vector<long> dropped;
  for (const auto& [key, uvr] : wf_obs)
    if (std::none_of(obj->window.back().obs.begin(), obj->window.back().obs.end(), [&](const auto& o) { return o.first == key; }))
      dropped.push_back(key);
  for (long key : dropped) {
    obj->points.erase(key);
    for (ObjectWindowFrame& f : obj->window)
      f.obs.erase(std::remove_if(f.obs.begin(), f.obs.end(), [&](const auto& o) { return o.first == key; }), f.obs.end());
  }
  return dropped;
}

// Constant velocity: the last frame-to-frame world motion (rotation about the object's
// origin, translation from the averaged velocity), applied over the frames since it was seen.
SE3 ObjectTracker::predictWorldPose(const ObjectState& obj, std::uint64_t frame_index) const {
  const double gap = static_cast<double>(std::min<std::uint64_t>(frame_index - std::min(frame_index, obj.last_seen), 30));
  SE3 T = obj.T_wo;
  T.translation() += obj.v_world * gap;
  if (gap <= 1.0) T.linear() = obj.w_rot * obj.T_wo.linear();  // a rotation rate is not extrapolated over gaps
  return T;
}

// World velocity (per frame) of a cluster's centroid: where its motion puts the centroid
// baseline_frames back, in that frame's world pose (nullopt: that camera pose unknown).
std::optional<Eigen::Vector3d> ObjectTracker::clusterVelocity(const TrackedFrame& frame, const MotionCluster& mc) const {
  const std::uint64_t L = static_cast<std::uint64_t>(std::max(1, mc.baseline_frames));
  const auto it = camera_poses_.find(frame.index - std::min<std::uint64_t>(L, frame.index));
  if (L > frame.index || it == camera_poses_.end()) return std::nullopt;
  const Eigen::Vector3d c = featureCentroid(frame, mc.features);
  const Eigen::Vector3d then = it->second * (mc.T_cur_prev.inverse() * c);
  return Eigen::Vector3d((frame.T_world_camera * c - then) / static_cast<double>(L));
}

std::optional<SE3> ObjectTracker::clusterWorldMotion(const TrackedFrame& frame, const MotionCluster& mc) const {
  const std::uint64_t L = static_cast<std::uint64_t>(std::max(1, mc.baseline_frames));
  const auto it = L > frame.index ? camera_poses_.end() : camera_poses_.find(frame.index - L);
  if (it == camera_poses_.end()) return std::nullopt;
  return SE3(frame.T_world_camera * mc.T_cur_prev * it->second.inverse());  // world(t-L) -> world(t)
}

double ObjectTracker::disagreementPx(const TrackedFrame& frame, const StereoRig& rig, const std::vector<int>& feats,
                                     const SE3& Wa, double La, const SE3& Wb, double Lb) const {
  const double H = std::max(La, Lb);
  const SE3 T_cw = frame.T_world_camera.inverse(), Wa_inv = Wa.inverse(), Wb_inv = Wb.inverse();
  std::vector<double> e;
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || !f.p_cur.allFinite()) continue;
    const Eigen::Vector3d x = frame.T_world_camera * f.p_cur;
    // per-frame velocities of x under both motions; their difference over the longer baseline
    const Eigen::Vector3d va = (x - Wa_inv * x) / La, vb = (x - Wb_inv * x) / Lb;
    Eigen::Vector3d p, q;
    if (!projectStereoUvr(rig, T_cw * x, &p) || !projectStereoUvr(rig, T_cw * (x - H * (va - vb)), &q)) continue;
    e.push_back((p - q).head<2>().norm());
  }
  if (e.empty()) return -1;
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

double ObjectTracker::motionDisagreementPx(const TrackedFrame& frame, const StereoRig& rig, const MotionCluster& a,
                                           const MotionCluster& b) const {
  const std::optional<SE3> Wa = clusterWorldMotion(frame, a), Wb = clusterWorldMotion(frame, b);
  if (!Wa || !Wb) return -1;
  return disagreementPx(frame, rig, a.features, *Wa, std::max(1, a.baseline_frames), *Wb, std::max(1, b.baseline_frames));
}

double ObjectTracker::objectMotionDisagreementPx(const TrackedFrame& frame, const StereoRig& rig, const MotionCluster& mc,
                                                 const ObjectState& obj, double* static_distance) const {
  const std::optional<SE3> Wc = clusterWorldMotion(frame, mc);
  if (!Wc || obj.c_history.size() < 2) return -1;
  // the object's own world motion over its last poses (up to the cluster's baseline)
  const std::size_t n = obj.c_history.size();
  const auto& [i1, T1] = obj.c_history[n - 1];
  // (over 3 frames at least: one frame's motion is noisy)
  const std::size_t back = std::min<std::size_t>(n - 1, static_cast<std::size_t>(std::max(3, mc.baseline_frames)));
  const auto& [i0, T0] = obj.c_history[n - 1 - back];
  if (i1 <= i0) return -1;
  const double d_obj = disagreementPx(frame, rig, mc.features, *Wc, std::max(1, mc.baseline_frames), T1 * T0.inverse(),
                                      static_cast<double>(i1 - i0));
  if (static_distance) *static_distance = disagreementPx(frame, rig, mc.features, *Wc, std::max(1, mc.baseline_frames),
                                                         SE3::Identity(), 1.0);
  return d_obj;
}

void ObjectTracker::initPose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats) {
  // The object frame's origin: the per-axis median of its first points (a few points of
  // the background in the first cluster do not move it off the object).
  std::vector<double> xs[3];
  for (int i : feats)
    if (frame.features[i].hasDepth())
      for (int a = 0; a < 3; ++a) xs[a].push_back(frame.features[i].p_cur[a]);
  Eigen::Vector3d c = featureCentroid(frame, feats);
  for (int a = 0; a < 3 && !xs[a].empty(); ++a) {
    std::nth_element(xs[a].begin(), xs[a].begin() + xs[a].size() / 2, xs[a].end());
    c[a] = xs[a][xs[a].size() / 2];
  }
  obj->T_co = SE3::Identity();
  obj->T_co.translation() = c;
  obj->T_wo = frame.T_world_camera * obj->T_co;
}

void ObjectTracker::storePoints(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats) {
  const SE3 T_oc = obj->T_co.inverse();
  const bool with_desc = frame.descriptors.rows == static_cast<int>(frame.features.size()) && frame.descriptors.cols == 32;
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || f.track_id < 0) continue;
    const Eigen::Vector3d p = T_oc * f.p_cur;
    ObjectPoint& s = obj->points[f.track_id];
    s.n = std::min(s.n + 1, 20);
    s.p_obj = s.n == 1 ? p : Eigen::Vector3d(s.p_obj + (p - s.p_obj) / s.n);
    s.last_seen = frame.index;
    if (with_desc) {
      std::copy(frame.descriptors.ptr<std::uint8_t>(i), frame.descriptors.ptr<std::uint8_t>(i) + 32, s.desc.begin());
      s.has_desc = true;
    }
  }
  if (obj->points.size() > 3000) {  // forget long-unseen points
    for (auto it = obj->points.begin(); it != obj->points.end();)
      it = frame.index - it->second.last_seen > 60 ? obj->points.erase(it) : std::next(it);
  }
}

std::vector<int> ObjectTracker::updatePose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats,
                                           const SE3& M, const StereoRig& rig, bool consecutive,
                                           const std::vector<char>& claimed) {
  const std::uint64_t gap = frame.index > obj->last_seen ? frame.index - obj->last_seen : 1;
  SE3 T_pred;
  if (consecutive) {
    T_pred = M * obj->T_co;
  } else {  // constant-velocity guess of the world pose, in the current camera
    T_pred = frame.T_world_camera.inverse() * predictWorldPose(*obj, frame.index);
  }
  // Matches: the features' own tracks, then stored points found by projection.
  std::vector<ObjectPointMatch> m;
  std::vector<char> used(frame.features.size(), 0);
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || f.u_right < 0 || used[i]) continue;
    if (obj->points.count(f.track_id)) {
      m.push_back({i, f.track_id});
      used[i] = 1;
    }
  }
  if (params_.object_search_radius_px > 0) {
    std::vector<char> busy = claimed;
    for (int i : feats) busy[i] = 0;  // the object's own cluster features are free for it
    for (std::size_t i = 0; i < used.size(); ++i) busy[i] = busy[i] || used[i];
    ObjectPoints rest;
    for (const auto& [key, p] : obj->points) {
      bool matched = false;
      for (const auto& mm : m) matched = matched || mm.key == key;
      if (!matched) rest.emplace(key, p);
    }
    const double radius = params_.object_search_radius_px * (consecutive ? 1.0 : 2.5);
    for (const ObjectPointMatch& pm : matchByProjection(rest, T_pred, frame, rig, busy, radius, 40, 0.8, 30)) m.push_back(pm);
  }
  SE3 T = T_pred;
  std::vector<int> fit;
  std::vector<ObjectPointMatch> fit_m =
      refineOnMatches(obj->points, frame, rig, m, params_.object_huber_px, params_.object_fit_px, 6,
                      params_.disparity_weight, &T);
  // after a gap (wider search, no track continuity) more support is needed
  const std::size_t need = consecutive ? 6 : 10;
  bool refined = fit_m.size() >= need && fit_m.size() >= 0.4 * m.size();
  if (!refined && !consecutive && !feats.empty()) {  // back in view: recognise it by its descriptors
    SE3 Tr;
    const std::vector<int> near = featuresAround(frame, feats, claimed, 30, 0.5);
    if (relocaliseObject(obj->points, frame, near, rig, 50, 0.9, params_.object_fit_px,
                         params_.relocalise_min_inliers, params_.seed + static_cast<std::uint32_t>(frame.index), &Tr,
                         &fit_m)) {
      // more of its points are found by projection from the recognised pose
      std::vector<char> busy = claimed;
      for (int i : near) busy[i] = 0;
      for (const ObjectPointMatch& mm : fit_m) busy[mm.feature] = 1;
      ObjectPoints rest = obj->points;
      for (const ObjectPointMatch& mm : fit_m) rest.erase(mm.key);
      std::vector<ObjectPointMatch> all = fit_m;
      for (const ObjectPointMatch& pm : matchByProjection(rest, Tr, frame, rig, busy, params_.object_search_radius_px, 40, 0.8, 30))
        all.push_back(pm);
      SE3 T2 = Tr;
      std::vector<ObjectPointMatch> fit2 =
          refineOnMatches(obj->points, frame, rig, all, params_.object_huber_px, params_.object_fit_px, 3,
                          params_.disparity_weight, &T2);
      if (fit2.size() >= fit_m.size()) {
        Tr = T2;
        fit_m = std::move(fit2);
      }
      T = Tr;
      refined = true;
    }
  }
  // The object's own constant-velocity prediction (a cluster's motion, which T_pred follows,
  // can be wrong: a few features, some of them background).
  const SE3 T_cv = frame.T_world_camera.inverse() * predictWorldPose(*obj, frame.index);
  const double limit = params_.max_jump_m + params_.reacquire_growth_m * static_cast<double>(std::min<std::uint64_t>(gap - 1, 30));
  if (refined)  // a pose far from both predictions is a wrong match, not a jump of the object
    refined = (T.translation() - T_pred.translation()).norm() <= limit || (T.translation() - T_cv.translation()).norm() <= limit;
  if (!refined) fit_m.clear();
  for (const ObjectPointMatch& mm : fit_m) {
    fit.push_back(mm.feature);
    const long tid = frame.features[mm.feature].track_id;
    if (tid >= 0 && tid != mm.key && !obj->points.count(tid) && obj->points.count(mm.key)) {  // the point continues on the new track
      obj->points[tid] = obj->points.at(mm.key);
      obj->points.erase(mm.key);
      renameWindowKey(&obj->window, mm.key, tid);
    }
  }
  if (!refined) {
    T = T_pred;
    if (!consecutive) {  // no stored points seen again: lay the new points onto the model
      std::vector<Eigen::Vector3d> pts;
      for (int i : feats)
        if (frame.features[i].hasDepth()) pts.push_back(frame.features[i].p_cur);
      Eigen::Vector3d shift;
      if (static_cast<std::size_t>(std::max(0, alignToModel(obj->points, T, pts, 1.0, 0.05, &shift))) >=
          std::max<std::size_t>(3, pts.size() / 3)) {
        T.translation() -= shift;  // the model moves onto the points: p + shift ~ model => model - shift ~ p
      } else {
        const Eigen::Vector3d c_obj = obj->T_wo.inverse() * obj->c_world;
        T.translation() += featureCentroid(frame, feats) - T * c_obj;
      }
    }
  }
  // Whatever the source (a cluster's motion included), a pose far from the constant-velocity
  // prediction of the world pose is not believed.
  if (!T.matrix().allFinite() || (T.translation() - T_cv.translation()).norm() > limit + (refined ? 0.0 : 0.5 * limit)) {
    T = T_cv;
    fit.clear();
  }
  obj->T_co = T;
  obj->T_wo = frame.T_world_camera * T;
  return fit;
}

const ObjectTracker::Images* ObjectTracker::imagesAt(std::uint64_t index) const {
  const auto it = images_.find(index);
  return it == images_.end() || it->second.left.empty() ? nullptr : &it->second;
}

void ObjectTracker::refinePhotometric(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats,
                                      const SE3& T_co_prev, const StereoRig& rig) const {
  std::vector<cv::Point2f> pts;
  std::vector<float> disp;
  stereoPoints(frame, feats, &pts, &disp);
  if (pts.size() < 5) return;
  const std::optional<ObjectAlignResult> r = alignPixels(*obj, frame, pts, disp, T_co_prev, T_co_prev * obj->T_co.inverse(), rig);
  if (!r || !r->ok) return;
  const SE3 T_co = r->T_prev_cur.inverse() * T_co_prev;
  if ((T_co.translation() - obj->T_co.translation()).norm() > params_.max_jump_m) return;
  obj->T_co = T_co;
  obj->T_wo = frame.T_world_camera * T_co;
  obj->photo_motion = std::make_pair(frame.index, r->T_prev_cur);
}

bool ObjectTracker::trackByPixels(ObjectState* obj, const TrackedFrame& frame, const SE3& T_co_pred, const SE3& T_co_prev,
                                  const StereoRig& rig) const {
  std::vector<cv::Point2f> pts;
  std::vector<float> disp;
  seedPoints(pointSeeds(*obj, T_co_pred, frame.index, rig), rig.bf(), &pts, &disp);
  if (static_cast<int>(pts.size()) < params_.persist_min_features) return false;
  const auto cam_prev = camera_poses_.find(prev_index_);
  if (cam_prev == camera_poses_.end()) return false;
  const SE3 T_rest = cam_prev->second.inverse() * frame.T_world_camera;  // at rest: it moves as the static world
  const std::optional<ObjectAlignResult> r =
      alignPixels(*obj, frame, pts, disp, T_co_prev, T_co_prev * T_co_pred.inverse(), rig, {T_rest});
  if (!r || !alignmentHoldsObject(*r)) return false;
  const SE3 T_co = r->T_prev_cur.inverse() * T_co_prev;
  if ((T_co.translation() - T_co_pred.translation()).norm() > params_.max_jump_m) return false;
  obj->T_co = T_co;
  obj->T_wo = frame.T_world_camera * T_co;
  obj->photo_motion = std::make_pair(frame.index, r->T_prev_cur);
  return true;
}

std::optional<ObjectAlignResult> ObjectTracker::alignPixels(const ObjectState& obj, const TrackedFrame& frame,
                                                            const std::vector<cv::Point2f>& pts,
                                                            const std::vector<float>& disp, const SE3& T_co_prev,
                                                            const SE3& T_start, const StereoRig& rig,
                                                            const std::vector<SE3>& other_starts) const {
  const auto cam_prev = camera_poses_.find(prev_index_);
  const Images* prev = imagesAt(prev_index_);
  if (cam_prev == camera_poses_.end() || !prev) return std::nullopt;
  const SE3 T_static = cam_prev->second.inverse() * frame.T_world_camera;
  // an earlier view, where the object's motion and the static world's are further apart
  std::vector<AlignView> views;
  if (params_.photometric_view_gap >= 2 && frame.index >= static_cast<std::uint64_t>(params_.photometric_view_gap)) {
    const std::uint64_t k = frame.index - static_cast<std::uint64_t>(params_.photometric_view_gap);
    const auto cam_k = camera_poses_.find(k);
    const auto obj_k = std::find_if(obj.T_co_history.begin(), obj.T_co_history.end(), [&](const auto& e) { return e.first == k; });
    const Images* at_k = imagesAt(k);
    if (cam_k != camera_poses_.end() && obj_k != obj.T_co_history.end() && at_k) {
      AlignView v;
      v.gray = at_k->left;
      v.T_view_cur_static = cam_k->second.inverse() * frame.T_world_camera;
      v.T_view_prev_object = obj_k->second * T_co_prev.inverse();
      views.push_back(std::move(v));
    }
  }
  const ObjectAlignResult r = alignObjectPhotometric(prev->left, frame.left_gray, frame.right_gray, rig, pts, disp,
                                                     T_static, T_start, ObjectAlignOptions{}, views, other_starts);
  if (!r.ok && r.pixels == 0) return std::nullopt;  // (it did not run: too few points or pixels)
  return r;
}

}  // namespace dymslam
