#include "dymslam/segmentation/object_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "dymslam/segmentation/object_ba.h"
#include "dymslam/segmentation/object_matching.h"
#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {
namespace {

bool velocitiesAgree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double rel, double abs_m) {
  return (a - b).norm() <= rel * std::max(a.norm(), b.norm()) + abs_m;
}

}  // namespace

ObjectTracker::ObjectTracker(SegmentationParams params) : params_(std::move(params)) {}

void ObjectTracker::reset() {
  history_.clear();
  objects_.clear();
  candidates_.clear();
  camera_poses_.clear();
  images_.clear();
  track_history_.clear();
  has_prev_ = false;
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
  std::vector<int> voted(seg.clusters.size(), -1);        // cluster -> objects_ index its tracks vote for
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
    // (an object not seen in the frame before is taken up again only by a cluster big enough to relocalise it)
    const bool lost_before = best > 0 && objects_[id_index.at(best)].last_seen + 1 < frame.index;
    if (lost_before && static_cast<int>(mc.features.size()) < params_.reacquire_min_features) best = -1;
    if (best > 0 && bw >= params_.min_vote_weight && bw >= 0.5 * v_static) {
      votes.push_back({static_cast<int>(c), id_index.at(best), bw});
      voted[c] = id_index.at(best);
    }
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
      assigned_centroid[k] = frame.T_world_camera * featureCentroid(frame, seg.clusters[obj_clusters[k][0]].features);
  const std::size_t n_assigned_objects = objects_.size();

  // Unassigned clusters: re-identify a lost object by its predicted centroid, else candidates.
  std::vector<Candidate> next_candidates;
  std::vector<char> matched_candidate(candidates_.size(), 0);
  for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
    const MotionCluster& mc = seg.clusters[c];
    if (mc.label == 0 || cluster_obj[c] >= 0 || static_cast<int>(mc.features.size()) < params_.min_object_features)
      continue;
    const Eigen::Vector3d c_cam = featureCentroid(frame, mc.features);
    const Eigen::Vector3d cw = frame.T_world_camera * c_cam;
    const Eigen::Vector3d ray = frame.T_world_camera.linear() * c_cam.normalized();
    int found = -1;
    double best_d = std::numeric_limits<double>::infinity();
    // a fragment of an object seen in this frame (the engine split it)
    const std::optional<Eigen::Vector3d> v_c = clusterVelocity(frame, mc);
    for (std::size_t k = 0; k < n_assigned_objects; ++k) {
      if (obj_clusters[k].empty() || cluster_obj[obj_clusters[k][0]] != static_cast<int>(k)) continue;
      // only a fragment that moves like the object's cluster
      const std::optional<Eigen::Vector3d> v_o = clusterVelocity(frame, seg.clusters[obj_clusters[k][0]]);
      if (v_c && v_o && !velocitiesAgree(*v_c, *v_o, 0.3, 0.01)) continue;
      // (centroids of a turning and a still object agree: the motions at its points must too)
      if (motionDisagreementPx(frame, rig, mc, seg.clusters[obj_clusters[k][0]]) > params_.inlier_threshold_px) continue;
      // (near, or its tracks vote for the object: a part of it the engine keeps apart)
      const double d = voted[c] == static_cast<int>(k) ? 0.0 : (cw - assigned_centroid[k]).norm();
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
    // a lost object: the most recently seen one whose predicted centroid is near and
    // whose velocity agrees
    std::vector<int> lost;
    for (std::size_t k = 0; k < objects_.size(); ++k)
      if (obj_clusters[k].empty()) lost.push_back(static_cast<int>(k));
    std::stable_sort(lost.begin(), lost.end(),
                     [&](int a, int b) { return objects_[a].last_seen > objects_[b].last_seen; });
    // Each test alone is loose (a cluster near the edge of the search radius, or with a
    // velocity at the edge of its tolerance, is still plausible); both at once are not: the
    // score (distance / radius)^2 + (velocity difference / tolerance)^2 must be <= 1, and the
    // lost object with the lowest score takes the cluster.
    double best_score = std::numeric_limits<double>::infinity();
    if (static_cast<int>(mc.features.size()) < params_.reacquire_min_features) lost.clear();
    for (int k : lost) {
      const double gap = static_cast<double>(std::min<std::uint64_t>(frame.index - objects_[k].last_seen, 30));
      const Eigen::Vector3d pred = objects_[k].c_world + objects_[k].v_world * gap;
      const double d_ratio = (cw - pred).norm() / (params_.reacquire_radius_m + params_.reacquire_growth_m * gap);
      const double v_ratio = v_c ? clusterVelocityRatio(*v_c, objects_[k].v_world, ray, c_cam.z(), mc.features.size(),
                                                        std::max(1, mc.baseline_frames), rig, 0.5, 0.03)
                                 : 0.0;
      const double score = d_ratio * d_ratio + v_ratio * v_ratio;
      if (d_ratio >= 1.0 || v_ratio > 1.0 || score > 1.0 || score >= best_score) continue;
      // Seen a moment ago: a cluster that visibly moves must move about as the object did at
      // its points, or at least much more like it than like the static world (a turning
      // object next to a stopped one has a centroid that agrees with it too).
      if (gap <= 2) {
        double d_static = -1;
        const double d_obj = objectMotionDisagreementPx(frame, rig, mc, objects_[k], &d_static);
        if (d_static > params_.inlier_threshold_px && d_obj > params_.inlier_threshold_px && d_obj > 0.5 * d_static) continue;
      }
      // Lost for longer than persistence bridges: nearness alone could hand the id to another
      // object moving nearby; enough of the cluster's descriptors must be found in its points
      // (fewer where it is both near the prediction and moving as the object did: it shows
      // another side after an occlusion).
      if (gap > params_.persist_max_gap && params_.reacquire_min_descriptor_share > 0) {
        const double share = descriptorShare(objects_[k].points, frame, mc.features, 50, 0.9);
        const double need = score <= params_.reacquire_close_score ? params_.reacquire_close_descriptor_share
                                                                   : params_.reacquire_min_descriptor_share;
        if (share >= 0 && share < need) continue;
      }
      best_score = score;
      found = k;
    }
    if (found >= 0) {
      cluster_obj[c] = found;
      obj_clusters[found].push_back(static_cast<int>(c));
      continue;
    }
    Candidate cand;
    cand.c_world = cw;
    cand.last = frame.index;
    for (int i : mc.features)
      if (frame.features[i].track_id >= 0) cand.tracks.insert(frame.features[i].track_id);
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
      const Candidate& old = candidates_[k];
      std::size_t common = 0;
      for (long t : cand.tracks) common += old.tracks.count(t);
      const bool previous = consecutive_frame && old.last + 1 == frame.index;
      if ((previous && common >= 0.3 * cand.tracks.size() && common > 0) || (old.c_world - cw).norm() < 0.3) {
        cand.count = std::max(cand.count, old.count);
        matched_candidate[k] = 1;
      }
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
  // Candidates not seen again wait a few frames (a slow object's motion is found in some
  // frames only).
  for (std::size_t k = 0; k < candidates_.size(); ++k)
    if (!matched_candidate[k] && frame.index < candidates_[k].last + static_cast<std::uint64_t>(params_.confirm_window_frames))
      next_candidates.push_back(candidates_[k]);
  candidates_ = std::move(next_candidates);

  // Labels from the clusters, then along the tracks for the rest.
  for (const MotionCluster& mc : seg.clusters)
    if (mc.label == 0)
      for (int i : mc.features) out.feature_labels[i] = 0;
  std::vector<char> claimed(nf, 0);  // features of clusters given to an object
  for (std::size_t k = 0; k < objects_.size(); ++k)
    for (int c : obj_clusters[k])
      for (int i : seg.clusters[c].features) {
        out.feature_labels[i] = objects_[k].id;
        claimed[i] = 1;
      }
  const bool prev_snapshot = !history_.empty() && history_.front().index + 1 == frame.index;
  // Tracks labelled with an object in the previous frame stay candidates of it (slow or
  // stopped objects fit the ego-motion too); they keep the label only if they fit its pose.
  std::vector<std::vector<int>> sticky(objects_.size());
  if (prev_snapshot)
    for (std::size_t i = 0; i < nf; ++i) {
      const long tid = frame.features[i].track_id;
      if (tid < 0 || claimed[i]) continue;
      const auto it = history_.front().labels.find(tid);
      if (it == history_.front().labels.end()) continue;
      if (it->second > 0 && params_.persist_min_features > 0) {
        const auto k = id_index.find(it->second);
        if (k != id_index.end()) sticky[k->second].push_back(static_cast<int>(i));
      } else if (out.feature_labels[i] < 0) {
        out.feature_labels[i] = it->second;
      }
    }

  // Poses of the objects seen in this frame.
  std::unordered_set<int> unreported;  // ids seen but not shown yet (they have not moved)
  std::vector<int> merged;             // ids found to be parts of others
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    ObjectState& obj = objects_[k];
    if (obj.absorbed) continue;
    const bool has_cluster = !obj_clusters[k].empty();
    // An object kept only by its stored points that stopped moving for long may have
    // slid onto the background: it is not kept any longer (found again by a cluster).
    // (turning in place is moving: a spinning object keeps its centre)
    const bool stationary =
        frame.index >= obj.last_cluster + 15 && obj.c_history.size() >= 15 &&
        (obj.c_history.back().second.translation() - obj.c_history.front().second.translation()).norm() <
            params_.persist_min_motion_m &&
        Eigen::AngleAxisd(obj.c_history.back().second.linear() * obj.c_history.front().second.linear().transpose()).angle() <
            params_.persist_min_turn_deg * M_PI / 180.0;
    const bool can_persist = params_.persist_min_features > 0 && obj.initialised && !stationary &&
                             frame.index <= obj.last_seen + static_cast<std::uint64_t>(params_.persist_max_gap);
    if (!has_cluster && !can_persist) continue;
    std::vector<int> feats;
    int main_c = -1;  // the largest cluster gives the motion; all give the features
    for (int c : obj_clusters[k]) {
      if (main_c < 0 || seg.clusters[c].features.size() > seg.clusters[main_c].features.size()) main_c = c;
      feats.insert(feats.end(), seg.clusters[c].features.begin(), seg.clusters[c].features.end());
    }
    const std::size_t n_cluster_feats = feats.size();
    feats.insert(feats.end(), sticky[k].begin(), sticky[k].end());
    if (has_cluster && obj.initialised && !obj.reported &&
        frame.index > obj.last_seen + static_cast<std::uint64_t>(params_.persist_max_gap) &&
        obj.frames_seen < params_.report_min_seen_frames && !obj.static_region) {
      // A new object lost again at once for longer than persistence bridges (found from a few
      // features): what it had is too little to fill the gap with; it starts again here (its
      // poses found back from here).
      const int id = obj.id;
      obj = ObjectState();
      obj.id = id;
    }
    ObjectObservation o;
    o.id = obj.id;
    o.first_sight = !obj.initialised;
    const bool consecutive = !o.first_sight && consecutive_frame && obj.last_seen == prev_index_;
    o.reacquired = !o.first_sight && !consecutive;
    o.persisted = !has_cluster;
    const SE3 T_co_prev = obj.T_co, T_wo_prev = obj.T_wo;
    const std::uint64_t last_seen_before = obj.last_seen;
    // The prediction M * T_co(t-1) of this frame's camera-relative pose.
    SE3 M = SE3::Identity();
    if (has_cluster && seg.clusters[main_c].baseline_frames == 1) {
      M = seg.clusters[main_c].T_cur_prev;
    } else if (has_cluster) {  // a motion over L frames: from the pose L frames back
      const std::uint64_t L = static_cast<std::uint64_t>(seg.clusters[main_c].baseline_frames);
      for (const auto& [idx, T] : obj.T_co_history)
        if (idx + L == frame.index) M = seg.clusters[main_c].T_cur_prev * T * T_co_prev.inverse();
    } else {  // no cluster: the world pose moves on with the object's last motion
      M = frame.T_world_camera.inverse() * predictWorldPose(obj, frame.index) * T_co_prev.inverse();
    }
    std::vector<int> fit;
    if (o.first_sight) initPose(&obj, frame, feats);
    else fit = updatePose(&obj, frame, feats, M, rig, consecutive, claimed);
    // Sticky tracks and stored points found again stay with the object only when they fit
    // its pose.
    std::vector<char> in(nf, 0);
    std::vector<int> kept(feats.begin(), feats.begin() + n_cluster_feats);
    for (int i : kept) in[i] = 1;
    for (int i : fit)
      if (!in[i]) {
        in[i] = 1;
        kept.push_back(i);
      }
    bool by_pixels = false;  // too few features: tracked by its pixels
    if (!has_cluster && static_cast<int>(kept.size()) < params_.persist_min_features) {
      by_pixels = params_.persist_pixel_age > 0 && obj.reported && consecutive &&
                  trackByPixels(&obj, frame, M * T_co_prev, T_co_prev, rig);
      if (!by_pixels) {
        obj.T_co = T_co_prev;  // not seen after all
        obj.T_wo = T_wo_prev;
        continue;
      }
    }
    obj.initialised = true;
    ++obj.frames_seen;
    feats = std::move(kept);
    if (consecutive && params_.grow_radius_px > 0)
      growFeatures(frame, rig, obj, claimed, out.feature_labels,
                   by_pixels ? pointSeeds(obj, obj.T_co, frame.index, rig) : featureSeeds(frame, feats), &feats);
    {
      const std::vector<int> before = feats;
      gateDepth(frame, &feats);
      std::vector<char> from_cluster(nf, 0);
      for (int c : obj_clusters[k])
        for (int i : seg.clusters[c].features) from_cluster[i] = 1;
      gateConnected(frame, from_cluster, &feats);
      std::vector<char> stays(nf, 0);
      for (int i : feats) stays[i] = 1;
      for (int i : before)  // cluster features the gate removed do not keep the label
        if (!stays[i] && out.feature_labels[i] == obj.id) out.feature_labels[i] = -1;
    }
    if (params_.photometric_pose && consecutive && !by_pixels) refinePhotometric(&obj, frame, feats, T_co_prev, rig);
    for (int i : feats) claimed[i] = 1;
    std::sort(feats.begin(), feats.end());
    for (int i : feats) out.feature_labels[i] = obj.id;
    o.T_cur_prev = has_cluster && (o.first_sight || !consecutive) ? seg.clusters[main_c].T_cur_prev
                                                                   : obj.T_co * T_co_prev.inverse();
    storePoints(&obj, frame, feats);
    if (params_.object_ba_window >= 3) {
      // points the window BA finds inconsistent with the object's rigid motion leave it
      const std::vector<long> dropped = adjustWindow(&obj, frame, feats, rig);
      if (!dropped.empty()) {
        std::vector<int> stay;
        for (int i : feats) {
          const bool gone = std::find(dropped.begin(), dropped.end(), frame.features[i].track_id) != dropped.end();
          if (gone) out.feature_labels[i] = -1;
          else stay.push_back(i);
        }
        feats = std::move(stay);
      }
    }
    if (params_.rotation_smoothing > 0 && consecutive) {
      // A distant object's rotation is weakly determined by its few points: the measured
      // rotation is blended with the constant-rate prediction (the position is kept).
      const Eigen::Quaterniond qp(nearestRotation(obj.w_rot * T_wo_prev.linear())), qm(obj.T_wo.linear());
      obj.T_wo.linear() = qp.slerp(1.0 - params_.rotation_smoothing, qm).toRotationMatrix();
      obj.T_co = frame.T_world_camera.inverse() * obj.T_wo;
      if (!obj.window.empty() && obj.window.back().index == frame.index) obj.window.back().T_object_camera = obj.T_co.inverse();
    }
    // (tracked by its pixels without features: its centroid moves with it)
    const Eigen::Vector3d cw = by_pixels && feats.empty() ? Eigen::Vector3d(obj.T_wo * T_wo_prev.inverse() * obj.c_world)
                                                          : frame.T_world_camera * featureCentroid(frame, feats);
    obj.c_history.emplace_back(frame.index, obj.T_wo);
    while (obj.c_history.size() > 16) obj.c_history.pop_front();
    if (has_cluster) obj.last_cluster = frame.index;
    obj.updateVelocity();
    if (!o.first_sight && frame.index == obj.last_seen + 1)  // rotation per frame (world), for the prediction
      obj.w_rot = nearestRotation(obj.T_wo.linear() * T_wo_prev.linear().transpose());
    else if (o.first_sight)
      obj.w_rot.setIdentity();
    obj.T_co_history.emplace_back(frame.index, obj.T_co);
    while (obj.T_co_history.size() > 32) obj.T_co_history.pop_front();
    obj.c_world = cw;
    obj.last_seen = frame.index;
    obj.last_seen_time = frame.timestamp;
    if ((o.first_sight || o.reacquired) && params_.backfill_frames > 0)
      o.earlier = earlierPoses(obj, frame, feats, rig, o.first_sight ? std::nullopt : std::optional<std::uint64_t>(last_seen_before));
    if (o.reacquired && obj.c_history.size() >= 3 && obj.c_history[obj.c_history.size() - 2].first == last_seen_before) {
      // the velocity before the gap, over up to 5 earlier poses
      const std::size_t n = obj.c_history.size();
      const auto& [ia, Ta] = obj.c_history[n - 2];
      const auto& [i0, T0] = obj.c_history[n >= 7 ? n - 7 : 0];
      const Eigen::Vector3d v = (Ta.translation() - T0.translation()) / static_cast<double>(ia - i0);
      fillGap(Ta, ia, v, frame.index, obj.T_wo, &o.earlier);
    }
    if (frame.is_keyframe) o.has_extent = pointExtent(obj.points, &o.extent_min, &o.extent_max);  // for dense masks
    o.T_world_object = obj.T_wo;
    o.T_camera_object = obj.T_co;
    o.n_inliers = has_cluster ? static_cast<int>(seg.clusters[main_c].features.size()) : static_cast<int>(feats.size());
    o.features = std::move(feats);
    const bool reported_before = obj.reported;
    if (reportWhenMoved(&obj, frame, rig, out.feature_labels, &o) && !reported_before) {
      const int into = duplicateOf(o, frame, rig, out);
      if (into > 0) {  // a part of `into`: its features and tracks join it, and it is gone
        for (ObjectObservation& a : out.objects)
          if (a.id == into) {
            a.features.insert(a.features.end(), o.features.begin(), o.features.end());
            std::sort(a.features.begin(), a.features.end());
            a.features.erase(std::unique(a.features.begin(), a.features.end()), a.features.end());
          }
        relabel(obj.id, into, &out.feature_labels);  // (its features carry its id)
        merged.push_back(obj.id);
        continue;
      }
      SE3 X;
      const int old = continuationOf(obj, o, frame, rig, &X);
      if (old >= 0) {  // a lost object seen from another side: it goes on under its id
        const int from = obj.id;
        continueAs(&objects_[old], X, &obj, &o);
        relabel(from, obj.id, &out.feature_labels);
      }
    }
    if (obj.reported) {
      // the frames it was coasted through keep their predicted poses
      if (obj.last_output)
        o.earlier.erase(std::remove_if(o.earlier.begin(), o.earlier.end(),
                                       [&](const auto& e) { return e.first <= *obj.last_output; }),
                        o.earlier.end());
      obj.last_output = frame.index;
      out.objects.push_back(std::move(o));
    } else {
      unreported.insert(obj.id);
    }
  }
  objects_.erase(std::remove_if(objects_.begin(), objects_.end(),
                                [&](const ObjectState& s) {
                                  return s.absorbed || std::find(merged.begin(), merged.end(), s.id) != merged.end();
                                }),
                 objects_.end());
  coast(frame, &out);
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
  if (params_.photometric_pose) {
    images_[frame.index] = {frame.left_gray, frame.right_gray};
    const int keep = std::max({1, params_.photometric_view_gap, params_.photometric_backfill ? params_.backfill_frames + 1 : 0});
    while (static_cast<int>(images_.size()) > keep) images_.erase(images_.begin());
  }
  camera_poses_[frame.index] = frame.T_world_camera;
  recordTracks(frame);
  while (camera_poses_.size() > static_cast<std::size_t>(std::max(40, params_.backfill_frames + 2))) camera_poses_.erase(camera_poses_.begin());
  // Objects not reported yet keep their labels here (votes, sticky tracks), not in the output.
  if (!unreported.empty()) {
    for (int& l : out.feature_labels)
      if (l > 0 && unreported.count(l)) l = -1;
    for (auto it = out.track_labels.begin(); it != out.track_labels.end();)
      it = it->second > 0 && unreported.count(it->second) ? out.track_labels.erase(it) : std::next(it);
  }
  return out;
}

// Reported objects not in the output of this frame, seen in one of the last coast_frames
// frames and moving steadily (pose history of 5 frames, no gap), go on at their velocity.
void ObjectTracker::coast(const TrackedFrame& frame, ObjectFrameResult* out) {
  if (params_.coast_frames <= 0) return;
  for (ObjectState& obj : objects_) {
    // (output in the frame before, seen within coast_frames, 5 poses without a gap)
    if (!obj.reported || !obj.last_output || *obj.last_output + 1 != frame.index || obj.last_seen >= frame.index ||
        frame.index > obj.last_seen + static_cast<std::uint64_t>(params_.coast_frames) || obj.c_history.size() < 5 ||
        obj.c_history.back().first - obj.c_history[obj.c_history.size() - 5].first != 4)
      continue;
    ObjectObservation o;
    o.id = obj.id;
    o.T_world_object = predictWorldPose(obj, frame.index);
    o.T_camera_object = frame.T_world_camera.inverse() * o.T_world_object;
    o.persisted = true;
    o.predicted = true;
    obj.last_output = frame.index;
    out->objects.push_back(std::move(o));
  }
}

void ObjectTracker::relabel(int from, int to, std::vector<int>* feature_labels) {
  for (int& l : *feature_labels)
    if (l == from) l = to;
  for (Snapshot& s : history_)
    for (auto& [t, l] : s.labels)
      if (l == from) l = to;
}

// Most of the object's features lie on the dominant plane of the static features around it
// (see SegmentationParams::report_surface_share): a patch of a static surface.
bool ObjectTracker::onStaticSurface(const TrackedFrame& frame, const std::vector<int>& labels,
                                    const std::vector<int>& feats) const {
  if (params_.report_surface_share <= 0) return false;
  std::vector<Eigen::Vector3d> obj, around;
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || !f.p_cur.allFinite()) continue;
    obj.push_back(f.p_cur);
    u0 = std::min(u0, static_cast<double>(f.kp.pt.x));
    u1 = std::max(u1, static_cast<double>(f.kp.pt.x));
    v0 = std::min(v0, static_cast<double>(f.kp.pt.y));
    v1 = std::max(v1, static_cast<double>(f.kp.pt.y));
  }
  if (obj.size() < 6) return false;
  const double margin = 30, tol = 0.03;
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    if (i >= labels.size() || labels[i] != 0 || !f.hasDepth() || !f.p_cur.allFinite()) continue;
    if (f.kp.pt.x < u0 - margin || f.kp.pt.x > u1 + margin || f.kp.pt.y < v0 - margin || f.kp.pt.y > v1 + margin) continue;
    around.push_back(f.p_cur);
  }
  if (around.size() < 10) return false;
  // the dominant plane of the static features around it (RANSAC on 3 points)
  std::mt19937 rng(params_.seed + static_cast<std::uint32_t>(frame.index));
  std::uniform_int_distribution<std::size_t> pick(0, around.size() - 1);
  std::size_t best = 0;
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ(), best_c = around[0];
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector3d& a = around[pick(rng)];
    const Eigen::Vector3d n = (around[pick(rng)] - a).cross(around[pick(rng)] - a);
    if (n.norm() < 1e-6) continue;
    const Eigen::Vector3d nn = n.normalized();
    std::size_t in = 0;
    for (const auto& q : around) in += std::abs(nn.dot(q - a)) <= tol;
    if (in > best) {
      best = in;
      best_n = nn;
      best_c = a;
    }
  }
  if (best < 10) return false;
  std::size_t on = 0;
  for (const auto& q : obj) on += std::abs(best_n.dot(q - best_c)) <= tol;
  return static_cast<double>(on) >= params_.report_surface_share * static_cast<double>(obj.size());
}

bool ObjectTracker::reportWhenMoved(ObjectState* obj, const TrackedFrame& frame, const StereoRig& rig,
                                    const std::vector<int>& labels, ObjectObservation* o) const {
  if (obj->reported) return true;
  if (obj->static_region) return false;
  if (o->first_sight) {
    obj->T_wo_first = o->earlier.empty() ? o->T_world_object : o->earlier.front().second;
    obj->first_index = o->earlier.empty() ? frame.index : o->earlier.front().first;
    obj->first_seen = frame.index;
  }
  // How far its points moved since the first pose: median over its features of this frame,
  // in the world and in this image (where the first pose puts them against where they are:
  // far away, stereo noise moves a static patch's pose by centimetres along the ray, which
  // the image does not show).
  const SE3 back = obj->T_wo_first * o->T_world_object.inverse();  // world now -> world at the first pose
  const SE3 T_cw = frame.T_world_camera.inverse();
  std::vector<double> d, d_px;
  for (int i : o->features) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || !f.p_cur.allFinite()) continue;
    const Eigen::Vector3d p = frame.T_world_camera * f.p_cur;
    d.push_back((back * p - p).norm());
    Eigen::Vector3d a, b;
    if (projectStereoUvr(rig, f.p_cur, &a) && projectStereoUvr(rig, T_cw * (back * p), &b)) d_px.push_back((a - b).norm());
  }
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  bool moved = params_.report_min_motion_m <= 0;
  if (!moved && !d.empty())
    moved = median(d) >= params_.report_min_motion_m &&
            (params_.report_min_motion_px <= 0 || (!d_px.empty() && median(d_px) >= params_.report_min_motion_px));
  // a pose of its own in too few frames yet (a real object's is found back in the frames before)
  if (frame.index + 1 < obj->first_index + static_cast<std::uint64_t>(params_.report_min_frames)) moved = false;
  // a cluster that is gone again at once (a burst of bad matches) is not an object either
  if (obj->frames_seen < params_.report_min_seen_frames) moved = false;
  // (too few of its points in this frame to tell: it waits for a frame with more)
  int n_depth = 0;
  for (int i : o->features) n_depth += frame.features[i].hasDepth() && frame.features[i].p_cur.allFinite();
  if (params_.report_surface_share > 0 && n_depth < params_.report_surface_min_points) moved = false;
  if (moved && onStaticSurface(frame, labels, o->features)) {
    moved = false;
    if (++obj->surface_frames >= 2) {  // twice: a patch of the surface, never an object
      obj->static_region = true;
      obj->held.clear();
      return false;
    }
  }
  for (const auto& e : o->earlier) obj->held.push_back(e);
  if (!moved) {
    obj->held.emplace_back(frame.index, o->T_world_object);
    // (counted from its first sight: the back-filled poses before it are not time it was held)
    if (frame.index >= obj->first_seen + static_cast<std::uint64_t>(params_.report_max_held_frames)) {
      obj->static_region = true;  // it went nowhere for that long: never an object
      obj->held.clear();
    }
    return false;
  }
  obj->reported = true;
  o->earlier.assign(obj->held.begin(), obj->held.end());
  obj->held.clear();
  o->first_sight = true;
  o->reacquired = false;
  return true;
}

}  // namespace dymslam
