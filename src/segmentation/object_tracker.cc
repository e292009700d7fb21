#include "dymslam/segmentation/object_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {
namespace {

Eigen::Vector3d centroidCam(const TrackedFrame& frame, const std::vector<int>& feats) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i : feats)
    if (frame.features[i].hasDepth()) {
      c += frame.features[i].p_cur;
      ++n;
    }
  return n ? Eigen::Vector3d(c / n) : c;
}

}  // namespace

ObjectTracker::ObjectTracker(SegmentationParams params) : params_(std::move(params)) {}

void ObjectTracker::reset() {
  history_.clear();
  objects_.clear();
  candidates_.clear();
  has_prev_ = false;
}

void ObjectTracker::initPose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats) {
  obj->T_co = SE3::Identity();
  obj->T_co.translation() = centroidCam(frame, feats);
  obj->T_wo = frame.T_world_camera * obj->T_co;
}

void ObjectTracker::storePoints(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats) {
  const SE3 T_oc = obj->T_co.inverse();
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || f.track_id < 0) continue;
    const Eigen::Vector3d p = T_oc * f.p_cur;
    StoredPoint& s = obj->points[f.track_id];
    s.n = std::min(s.n + 1, 20);
    s.p_obj = s.n == 1 ? p : Eigen::Vector3d(s.p_obj + (p - s.p_obj) / s.n);
    s.last_seen = frame.index;
  }
  if (obj->points.size() > 3000) {  // forget long-unseen points
    for (auto it = obj->points.begin(); it != obj->points.end();)
      it = frame.index - it->second.last_seen > 60 ? obj->points.erase(it) : std::next(it);
  }
}

void ObjectTracker::updatePose(ObjectState* obj, const TrackedFrame& frame, const std::vector<int>& feats,
                               const SE3& M, const StereoRig& rig, bool consecutive) {
  const std::uint64_t gap = frame.index > obj->last_seen ? frame.index - obj->last_seen : 1;
  SE3 T_pred;
  if (consecutive) {
    T_pred = M * obj->T_co;
  } else {  // constant-velocity guess of the world pose, in the current camera
    SE3 T_wo = obj->T_wo;
    T_wo.translation() += obj->v_world * static_cast<double>(std::min<std::uint64_t>(gap, 30));
    T_pred = frame.T_world_camera.inverse() * T_wo;
  }
  std::vector<Eigen::Vector3d> src, obs;
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || f.u_right < 0) continue;
    const auto it = obj->points.find(f.track_id);
    if (it == obj->points.end()) continue;
    src.push_back(it->second.p_obj);
    obs.emplace_back(f.kp.pt.x, f.kp.pt.y, f.u_right);
  }
  SE3 T = T_pred;
  bool refined = false;
  if (src.size() >= 6) {
    refineStereoMotion(rig, src, obs, params_.object_huber_px, 8, &T);
    int inl = 0;
    for (std::size_t k = 0; k < src.size(); ++k) inl += stereoReprojectionError(rig, T, src[k], obs[k]) <= 3 * params_.object_huber_px;
    refined = inl >= 6 && inl >= 0.5 * src.size();
  }
  if (!refined) {
    T = T_pred;
    if (!consecutive) {  // no stored points seen again: place the old centroid on the new one
      const Eigen::Vector3d c_obj = obj->T_wo.inverse() * obj->c_world;
      T.translation() += centroidCam(frame, feats) - T * c_obj;
    }
  }
  obj->T_co = T;
  obj->T_wo = frame.T_world_camera * T;
}

ObjectFrameResult ObjectTracker::update(const TrackedFrame& frame, const SegmentationResult& seg, const StereoRig& rig) {
  ObjectFrameResult out;
  out.frame_index = frame.index;
  const std::size_t nf = frame.features.size();
  out.feature_labels.assign(nf, -1);
  const bool consecutive_frame = has_prev_ && frame.index == prev_index_ + 1;

  // Vote weights of the history snapshots (newest first).
  std::vector<double> w(history_.size());
  for (std::size_t k = 0; k < history_.size(); ++k) w[k] = std::pow(params_.vote_decay, static_cast<double>(k));

  struct Assigned {
    int cluster = -1;
    int object = -1;  // index into objects_
    double weight = 0;
  };
  std::vector<Assigned> votes;
  std::vector<int> cluster_obj(seg.clusters.size(), -1);  // cluster -> objects_ index
  std::unordered_map<int, int> id_index;
  for (std::size_t k = 0; k < objects_.size(); ++k) id_index[objects_[k].id] = static_cast<int>(k);

  for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
    const MotionCluster& mc = seg.clusters[c];
    if (mc.label == 0 || static_cast<int>(mc.features.size()) < params_.min_object_features) continue;
    std::map<int, double> v;
    double v_static = 0;
    for (int i : mc.features) {
      const long tid = frame.features[i].track_id;
      if (tid < 0) continue;
      for (std::size_t k = 0; k < history_.size(); ++k) {
        const auto it = history_[k].labels.find(tid);
        if (it == history_[k].labels.end()) continue;
        (it->second > 0 ? v[it->second] : v_static) += w[k];
      }
    }
    int best = -1;
    double bw = 0;
    for (const auto& [id, weight] : v)
      if (weight > bw) {
        bw = weight;
        best = id;
      }
    if (best > 0 && bw >= params_.min_vote_weight && bw >= 0.5 * v_static)
      votes.push_back({static_cast<int>(c), id_index.at(best), bw});
  }
  std::stable_sort(votes.begin(), votes.end(), [](const Assigned& a, const Assigned& b) { return a.weight > b.weight; });
  std::vector<std::vector<int>> obj_clusters(objects_.size());
  for (const Assigned& a : votes) {  // one cluster per object: the best-voted one
    if (!obj_clusters[a.object].empty()) continue;
    cluster_obj[a.cluster] = a.object;
    obj_clusters[a.object].push_back(a.cluster);
  }
  std::vector<Eigen::Vector3d> assigned_centroid(objects_.size());
  for (std::size_t k = 0; k < objects_.size(); ++k)
    if (!obj_clusters[k].empty())
      assigned_centroid[k] = frame.T_world_camera * centroidCam(frame, seg.clusters[obj_clusters[k][0]].features);
  const std::size_t n_assigned_objects = objects_.size();

  // Unassigned clusters: re-identify a lost object by its predicted centroid, else candidates.
  std::vector<Candidate> next_candidates;
  for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
    const MotionCluster& mc = seg.clusters[c];
    if (mc.label == 0 || cluster_obj[c] >= 0 || static_cast<int>(mc.features.size()) < params_.min_object_features)
      continue;
    const Eigen::Vector3d cw = frame.T_world_camera * centroidCam(frame, mc.features);
    int found = -1;
    double best_d = std::numeric_limits<double>::infinity();
    // a fragment of an object seen in this frame (the engine split it)
    for (std::size_t k = 0; k < n_assigned_objects; ++k) {
      if (obj_clusters[k].empty() || cluster_obj[obj_clusters[k][0]] != static_cast<int>(k)) continue;
      const double d = (cw - assigned_centroid[k]).norm();
      if (d < params_.reacquire_radius_m && d < best_d) {
        best_d = d;
        found = static_cast<int>(k);
      }
    }
    if (found >= 0) {
      cluster_obj[c] = found;
      obj_clusters[found].push_back(static_cast<int>(c));
      continue;
    }
    for (std::size_t k = 0; k < objects_.size(); ++k) {
      if (!obj_clusters[k].empty()) continue;
      const double gap = static_cast<double>(std::min<std::uint64_t>(frame.index - objects_[k].last_seen, 30));
      const Eigen::Vector3d pred = objects_[k].c_world + objects_[k].v_world * gap;
      const double d = (cw - pred).norm();
      if (d < params_.reacquire_radius_m + 0.05 * gap && d < best_d) {
        best_d = d;
        found = static_cast<int>(k);
      }
    }
    if (found >= 0) {
      cluster_obj[c] = found;
      obj_clusters[found].push_back(static_cast<int>(c));
      continue;
    }
    Candidate cand;
    cand.c_world = cw;
    for (int i : mc.features)
      if (frame.features[i].track_id >= 0) cand.tracks.insert(frame.features[i].track_id);
    for (const Candidate& old : candidates_) {
      std::size_t common = 0;
      for (long t : cand.tracks) common += old.tracks.count(t);
      if ((consecutive_frame && common >= 0.3 * cand.tracks.size() && common > 0) || (old.c_world - cw).norm() < 0.3)
        cand.count = std::max(cand.count, old.count);
    }
    cand.count += 1;
    if (cand.count >= params_.confirm_frames) {
      ObjectState obj;
      obj.id = next_id_++;
      objects_.push_back(obj);
      obj_clusters.emplace_back();
      cluster_obj[c] = static_cast<int>(objects_.size()) - 1;
      obj_clusters.back().push_back(static_cast<int>(c));
    } else {
      next_candidates.push_back(std::move(cand));
    }
  }
  candidates_ = std::move(next_candidates);

  // Labels from the clusters, then along the tracks for the rest.
  for (const MotionCluster& mc : seg.clusters)
    if (mc.label == 0)
      for (int i : mc.features) out.feature_labels[i] = 0;
  for (std::size_t k = 0; k < objects_.size(); ++k)
    for (int c : obj_clusters[k])
      for (int i : seg.clusters[c].features) out.feature_labels[i] = objects_[k].id;
  if (!history_.empty())
    for (std::size_t i = 0; i < nf; ++i) {
      if (out.feature_labels[i] >= 0 || frame.features[i].track_id < 0) continue;
      const auto it = history_.front().labels.find(frame.features[i].track_id);
      if (it != history_.front().labels.end() && history_.front().index + 1 == frame.index) out.feature_labels[i] = it->second;
    }

  // Poses of the objects seen in this frame.
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    if (obj_clusters[k].empty()) continue;
    ObjectState& obj = objects_[k];
    // the largest cluster gives the motion; all give the features
    int main_c = obj_clusters[k][0];
    std::vector<int> feats;
    for (int c : obj_clusters[k]) {
      if (seg.clusters[c].features.size() > seg.clusters[main_c].features.size()) main_c = c;
      feats.insert(feats.end(), seg.clusters[c].features.begin(), seg.clusters[c].features.end());
    }
    std::sort(feats.begin(), feats.end());
    ObjectObservation o;
    o.id = obj.id;
    o.first_sight = !obj.initialised;
    obj.initialised = true;
    const bool consecutive = !o.first_sight && consecutive_frame && obj.last_seen == prev_index_;
    o.reacquired = !o.first_sight && !consecutive;
    o.T_cur_prev = seg.clusters[main_c].T_cur_prev;
    // a motion over several frames is no one-frame prediction: start from the last pose
    const SE3 M = seg.baseline_frames == 1 ? o.T_cur_prev : SE3::Identity();
    if (o.first_sight) initPose(&obj, frame, feats);
    else updatePose(&obj, frame, feats, M, rig, consecutive);
    storePoints(&obj, frame, feats);
    const Eigen::Vector3d cw = frame.T_world_camera * centroidCam(frame, feats);
    // velocity over the recent centroids (stereo depth noise makes one step too noisy)
    // (of the pose's origin: it is refined against the stored points and less noisy)
    obj.c_history.emplace_back(frame.index, obj.T_wo.translation());
    while (obj.c_history.size() > 10) obj.c_history.pop_front();
    if (obj.c_history.size() >= 2) {
      const auto& [i0, c0] = obj.c_history.front();
      obj.v_world = (obj.T_wo.translation() - c0) / static_cast<double>(frame.index - i0);
    }
    obj.c_world = cw;
    obj.last_seen = frame.index;
    o.T_world_object = obj.T_wo;
    o.T_camera_object = obj.T_co;
    o.n_inliers = static_cast<int>(seg.clusters[main_c].features.size());
    o.features = std::move(feats);
    out.objects.push_back(std::move(o));
  }
  std::sort(out.objects.begin(), out.objects.end(), [](const auto& a, const auto& b) { return a.id < b.id; });

  // Track labels and the history snapshot.
  Snapshot snap;
  snap.index = frame.index;
  snap.keyframe = frame.is_keyframe;
  for (std::size_t i = 0; i < nf; ++i) {
    const long tid = frame.features[i].track_id;
    if (tid < 0 || out.feature_labels[i] < 0) continue;
    out.track_labels[tid] = out.feature_labels[i];
    snap.labels[tid] = out.feature_labels[i];
  }
  history_.push_front(std::move(snap));
  // keep the newest snapshot and up to window_keyframes older keyframes
  std::deque<Snapshot> kept;
  kept.push_back(std::move(history_.front()));
  for (std::size_t k = 1; k < history_.size() && static_cast<int>(kept.size()) <= params_.window_keyframes; ++k)
    if (history_[k].keyframe) kept.push_back(std::move(history_[k]));
  history_ = std::move(kept);
  has_prev_ = true;
  prev_index_ = frame.index;
  return out;
}

}  // namespace dymslam
