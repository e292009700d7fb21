#include "dymslam/segmentation/motion_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {

// Connected components of the points (candidate indices) in the image: linked when
// their left pixels are within radius_px and their disparities agree.
std::vector<std::vector<int>> MotionSegmenter::splitSpatially(const std::vector<int>& pts,
                                                              const std::vector<Eigen::Vector3d>& obs) const {
  const int n = static_cast<int>(pts.size());
  std::vector<int> comp(n, -1);
  std::vector<std::vector<int>> out;
  const double r2 = params_.split_radius_px * params_.split_radius_px;
  for (int s = 0; s < n; ++s) {
    if (comp[s] >= 0) continue;
    const int id = static_cast<int>(out.size());
    out.emplace_back();
    std::vector<int> stack = {s};
    comp[s] = id;
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      out[id].push_back(pts[a]);
      const Eigen::Vector3d& oa = obs[pts[a]];
      for (int b = 0; b < n; ++b) {
        if (comp[b] >= 0) continue;
        const Eigen::Vector3d& ob = obs[pts[b]];
        const double du = oa.x() - ob.x(), dv = oa.y() - ob.y();
        const double da = oa.x() - oa.z(), db = ob.x() - ob.z();
        if (du * du + dv * dv <= r2 && std::abs(da - db) <= 1.0 + params_.split_disparity_ratio * std::max(da, db)) {
          comp[b] = id;
          stack.push_back(b);
        }
      }
    }
    std::sort(out[id].begin(), out[id].end());
  }
  return out;
}

// The motion of a part of a cluster: the better (median residual) of a fresh fit and
// the cluster's motion refined on the part.
SE3 MotionSegmenter::refitPart(const RigidMotionFamily& fam, const StereoRig& rig, const std::vector<int>& part,
                               const ModelParams& cluster_model, const std::vector<Eigen::Vector3d>& p_prev,
                               const std::vector<Eigen::Vector3d>& obs) const {
  std::vector<ModelParams> cands;
  ModelParams m;
  if (fam.fit(part, &m)) cands.push_back(m);
  SE3 T = paramsToMotion(cluster_model);
  std::vector<Eigen::Vector3d> src, o;
  for (int j : part) {
    src.push_back(p_prev[j]);
    o.push_back(obs[j]);
  }
  refineStereoMotion(rig, src, o, std::max(1.0, 0.7 * params_.inlier_threshold_px), 6, &T);
  cands.push_back(motionToParams(T));
  SE3 best = T;
  double best_med = std::numeric_limits<double>::infinity();
  std::vector<double> r(part.size());
  for (const ModelParams& c : cands) {
    fam.residuals(c, part, r.data());
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    if (r[r.size() / 2] < best_med) {
      best_med = r[r.size() / 2];
      best = paramsToMotion(c);
    }
  }
  return best;
}

MotionSegmenter::MotionSegmenter(SegmentationParams params) : params_(std::move(params)) {}

void MotionSegmenter::reset() {
  has_prev_ = false;
  history_.clear();
  tracks_.clear();
}

std::vector<char> MotionSegmenter::updateDrift(const TrackedFrame& frame, const StereoRig& rig) {
  std::vector<char> out(frame.features.size(), 0);
  const int W = params_.drift_frames;
  if (W <= 0) return out;
  const Eigen::Matrix3d R_cw = frame.T_world_camera.linear().transpose();
  const double s = params_.drift_sigma_px, z2_thr = params_.drift_z * params_.drift_z;
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    if (f.track_id < 0 || !f.hasDepth() || !f.p_cur.allFinite() || f.p_cur.z() <= 0) continue;
    TrackHistory& h = tracks_[f.track_id];
    h.samples.push_back({frame.index, frame.T_world_camera * f.p_cur, f.p_cur.z()});
    while (!h.samples.empty() && h.samples.front().index + W <= frame.index) h.samples.pop_front();
    if (static_cast<int>(h.samples.size()) < params_.drift_min_samples) continue;
    // Weighted least-squares slope per axis of the current camera, stereo noise per sample.
    double z2 = 0;
    for (int a = 0; a < 3; ++a) {
      double sw = 0, st = 0, sq = 0;
      std::vector<double> w(h.samples.size()), q(h.samples.size());
      for (std::size_t k = 0; k < h.samples.size(); ++k) {
        const TrackSample& t = h.samples[k];
        const double sz = t.z * t.z / rig.bf() * s * std::sqrt(2.0);  // disparity: two image coordinates
        const Eigen::Vector3d qc = R_cw * t.p_world;
        const double lateral = a == 2 ? 0.0 : t.z / (a == 0 ? rig.fx : rig.fy) * s;
        const double slope_of_z = a == 2 ? 1.0 : qc[a] / std::max(t.z, 1e-3);  // X = x/z * Z
        const double var = lateral * lateral + slope_of_z * slope_of_z * sz * sz;
        w[k] = 1.0 / std::max(var, 1e-12);
        q[k] = qc[a];
        sw += w[k];
        st += w[k] * static_cast<double>(t.index);
        sq += w[k] * q[k];
      }
      const double tm = st / sw, qm = sq / sw;
      double stt = 0, stq = 0;
      for (std::size_t k = 0; k < h.samples.size(); ++k) {
        const double dt = static_cast<double>(h.samples[k].index) - tm;
        stt += w[k] * dt * dt;
        stq += w[k] * dt * (q[k] - qm);
      }
      if (stt <= 0) continue;
      const double slope = stq / stt;
      z2 += slope * slope * stt;  // slope^2 / var(slope)
    }
    out[i] = z2 > z2_thr;
  }
  if (frame.index % 16 == 0)  // forget tracks not seen within the window
    for (auto it = tracks_.begin(); it != tracks_.end();)
      it = it->second.samples.empty() || it->second.samples.back().index + W <= frame.index ? tracks_.erase(it)
                                                                                            : std::next(it);
  return out;
}

SegmentationResult MotionSegmenter::segment(const TrackedFrame& frame, const StereoRig& rig) {
  if (frame.state == TrackingState::kInit || (has_prev_ && frame.index <= prev_index_)) {
    history_.clear();
    tracks_.clear();
  }
  const std::vector<char> drifting = updateDrift(frame, rig);
  has_prev_ = true;
  prev_index_ = frame.index;
  // Longer baseline: correspondences along the tracks with the frame baseline_frames back
  // (slow relative motions become measurable); otherwise the tracker's previous-frame ones.
  const std::uint64_t K = static_cast<std::uint64_t>(std::max(1, params_.baseline_frames));
  const PastFrame* old = nullptr;
  for (const PastFrame& h : history_)
    if (h.index + K == frame.index) old = &h;
  const PastFrame* prev = history_.empty() || history_.back().index + 1 != frame.index ? nullptr : &history_.back();
  PastFrame cur;
  cur.index = frame.index;
  cur.T_world_camera = frame.T_world_camera;
  for (const Feature& f : frame.features)
    if (f.hasDepth() && f.track_id >= 0) cur.p_cam.emplace(f.track_id, f.p_cur);
  SegmentationResult res;
  if (K > 1 && old) {
    TrackedFrame f2;
    f2.index = frame.index;
    f2.T_world_camera = frame.T_world_camera;
    f2.state = frame.state;
    f2.features = frame.features;
    for (Feature& f : f2.features) {
      const auto it = f.track_id >= 0 ? old->p_cam.find(f.track_id) : old->p_cam.end();
      f.has_prev = f.prev_has_depth = it != old->p_cam.end();
      if (f.has_prev) f.p_prev = it->second;
    }
    res = segment(f2, rig, frame.T_world_camera.inverse() * old->T_world_camera, &drifting);
    res.baseline_frames = static_cast<int>(K);
    for (MotionCluster& c : res.clusters) c.baseline_frames = static_cast<int>(K);
  } else {
    std::optional<SE3> prior;
    if (prev && frame.state != TrackingState::kInit) prior = frame.T_world_camera.inverse() * prev->T_world_camera;
    res = segment(frame, rig, prior, prior ? &drifting : nullptr);
  }
  res.drifting = drifting;
  if (frame.state != TrackingState::kInit)
    for (const auto& [L, slow_only] : {std::pair{params_.long_baseline_frames, false}, std::pair{params_.mid_baseline_frames, true}})
      if (L > 1) addLongBaselineClusters(frame, rig, static_cast<std::uint64_t>(L), slow_only, &res);
  history_.push_back(std::move(cur));
  const std::uint64_t keep = std::max<std::uint64_t>(
      K, static_cast<std::uint64_t>(std::max(params_.long_baseline_frames, params_.mid_baseline_frames)));
  while (history_.size() > keep) history_.pop_front();
  return res;
}

void MotionSegmenter::addLongBaselineClusters(const TrackedFrame& frame, const StereoRig& rig, std::uint64_t L, bool slow_only,
                                              SegmentationResult* res) const {
  const auto t0 = std::chrono::steady_clock::now();
  const PastFrame* old = nullptr;
  for (const PastFrame& h : history_)
    if (h.index + L == frame.index) old = &h;
  if (!old) return;
  // Candidates: features not in a moving cluster whose track has depth L frames back.
  TrackedFrame f2;
  f2.index = frame.index;
  f2.T_world_camera = frame.T_world_camera;
  f2.state = frame.state;
  f2.features = frame.features;
  int n = 0;
  for (std::size_t i = 0; i < f2.features.size(); ++i) {
    Feature& f = f2.features[i];
    const auto it = f.track_id >= 0 && res->labels[i] <= 0 ? old->p_cam.find(f.track_id) : old->p_cam.end();
    f.has_prev = f.prev_has_depth = it != old->p_cam.end();
    if (f.has_prev) {
      f.p_prev = it->second;
      ++n;
    }
  }
  res->n_long_candidates += n;
  SegmentationParams p = params_;
  p.inlier_threshold_px = params_.long_inlier_threshold_px;
  p.long_baseline_frames = 0;
  p.mid_baseline_frames = 0;
  MotionSegmenter second(p);
  const SE3 ego = frame.T_world_camera.inverse() * old->T_world_camera;
  const SegmentationResult r2 = second.segment(f2, rig, ego, nullptr);
  for (const MotionCluster& c : r2.clusters) {
    if (c.label == 0) continue;
    if (slow_only) {
      // A motion the frame-to-frame pass could have told from the ego-motion (apart by more
      // than its inlier threshold per frame) is not a slow object's: that pass left its
      // features out for a reason (no match in the frame before, or outliers of its motions).
      std::vector<double> apart;
      for (int i : c.features) {
        Eigen::Vector3d a, b;
        if (projectStereoUvr(rig, c.T_cur_prev * f2.features[i].p_prev, &a) && projectStereoUvr(rig, ego * f2.features[i].p_prev, &b))
          apart.push_back((a - b).head<2>().norm() / static_cast<double>(L));
      }
      if (apart.empty()) continue;
      std::nth_element(apart.begin(), apart.begin() + apart.size() / 2, apart.end());
      if (apart[apart.size() / 2] >= params_.inlier_threshold_px) continue;
    }
    MotionCluster m = c;
    m.label = static_cast<int>(res->clusters.size());
    m.baseline_frames = static_cast<int>(L);
    for (int i : m.features) res->labels[i] = m.label;
    res->clusters.push_back(std::move(m));
  }
  if (res->has_static) {  // the static cluster loses the features the second pass moved
    std::vector<int>& st = res->clusters[0].features;
    st.erase(std::remove_if(st.begin(), st.end(), [&](int i) { return res->labels[i] != 0; }), st.end());
  }
  res->time_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

SegmentationResult MotionSegmenter::segment(const TrackedFrame& frame, const StereoRig& rig,
                                            const std::optional<SE3>& camera_T_cur_prev) {
  return segment(frame, rig, camera_T_cur_prev, nullptr);
}

SegmentationResult MotionSegmenter::segment(const TrackedFrame& frame, const StereoRig& rig,
                                            const std::optional<SE3>& camera_T_cur_prev,
                                            const std::vector<char>* drifting) {
  const auto t0 = std::chrono::steady_clock::now();
  SegmentationResult out;
  out.frame_index = frame.index;
  out.labels.assign(frame.features.size(), -1);

  std::vector<int> idx;  // candidate -> feature index
  std::vector<Eigen::Vector3d> p_prev, p_cur, obs;
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    if (!f.has_prev || !f.prev_has_depth || !f.hasDepth() || f.u_right < 0) continue;
    if (!p_prev.emplace_back(f.p_prev).allFinite() || !f.p_cur.allFinite()) {
      p_prev.pop_back();
      continue;
    }
    idx.push_back(static_cast<int>(i));
    p_cur.push_back(f.p_cur);
    obs.emplace_back(f.kp.pt.x, f.kp.pt.y, f.u_right);
  }
  out.n_candidates = static_cast<int>(idx.size());
  std::vector<char> moves(idx.size(), 0);  // per candidate: its track drifts
  if (drifting && drifting->size() == frame.features.size())
    for (std::size_t j = 0; j < idx.size(); ++j) out.n_drifting += moves[j] = (*drifting)[idx[j]];
  const double thr = params_.inlier_threshold_px;
  const int n = out.n_candidates;
  if (n >= std::max(params_.min_cluster_features, 3)) {
    RigidMotionFamily fam(rig, p_prev, p_cur, obs);
    fam.huber_px = std::max(1.0, thr * 0.7);
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    std::vector<double> r(n);

    // 1. The ego-motion. With the camera's motion prior: refined on the points it explains,
    //    and the engine clusters only the rest (far static points fit many motions under
    //    small translations, so clustering them with the objects would be ambiguous).
    //    Without a prior (or when it explains too little): the engine's largest cluster.
    ModelParams ego_model;
    std::vector<int> static_pts;
    bool have_ego = false;
    std::vector<ModelParams> moving;
    std::vector<std::vector<int>> moving_members;
    if (camera_T_cur_prev) {
      SE3 T = *camera_T_cur_prev;
      for (int it = 0; it < 3; ++it) {
        fam.residuals(motionToParams(T), all, r.data());
        std::vector<Eigen::Vector3d> src, o;
        for (int j = 0; j < n; ++j)
          if (r[j] <= (it == 0 ? 2 : 1) * thr && !moves[j]) {
            src.push_back(p_prev[j]);
            o.push_back(obs[j]);
          }
        if (src.size() < 6) break;
        refineStereoMotion(rig, src, o, fam.huber_px, 5, &T);
      }
      ego_model = motionToParams(T);
      fam.residuals(ego_model, all, r.data());
      std::vector<int> rest;
      for (int j = 0; j < n; ++j) (r[j] <= thr && !moves[j] ? static_pts : rest).push_back(j);
      have_ego = static_cast<int>(static_pts.size()) >= std::max(params_.min_cluster_features, n / 5);
      if (have_ego && static_cast<int>(rest.size()) >= params_.min_cluster_features) {
        std::vector<Eigen::Vector3d> a, b, o;
        for (int j : rest) {
          a.push_back(p_prev[j]);
          b.push_back(p_cur[j]);
          o.push_back(obs[j]);
        }
        RigidMotionFamily sub(rig, a, b, o);
        sub.huber_px = fam.huber_px;
        const MultiModelResult mm = fitMultipleModels(sub, params_.engineParams(frame.index));
        out.n_clustered = mm.n_points_clustered;
        moving = mm.models;
        for (const auto& mem : mm.members) {
          moving_members.emplace_back();
          for (int j : mem) moving_members.back().push_back(rest[j]);
        }
      } else if (!have_ego) {
        static_pts.clear();
      }
    }
    if (!have_ego) {
      const MultiModelResult mm = fitMultipleModels(fam, params_.engineParams(frame.index));
      out.n_clustered = mm.n_points_clustered;
      if (!mm.models.empty()) {
        have_ego = true;
        ego_model = mm.models[0];
        static_pts = mm.members[0];
        moving.assign(mm.models.begin() + 1, mm.models.end());
        moving_members.assign(mm.members.begin() + 1, mm.members.end());
      }
    }

    std::vector<MotionCluster> clusters;
    if (have_ego) {
      out.has_static = true;
      MotionCluster st;
      st.label = 0;
      st.T_cur_prev = paramsToMotion(ego_model);
      st.features = static_pts;
      clusters.push_back(std::move(st));
    }
    // 2. Moving clusters. Points that the ego-motion explains as well are static; the rest
    //    is split into spatially connected parts (a rigid motion can explain two small
    //    distant patches that move differently), each refitted.
    for (std::size_t k = 0; k < moving.size(); ++k) {
      std::vector<int> keep = moving_members[k];
      if (have_ego) {
        // a cluster mostly of drifting tracks is a slow object: its members stay
        int n_moving = 0;
        for (int j : keep) n_moving += moves[j];
        const bool slow_object = n_moving >= params_.min_cluster_features &&
                                 n_moving >= params_.drift_cluster_ratio * static_cast<double>(keep.size());
        r.resize(keep.size());
        fam.residuals(ego_model, keep, r.data());
        std::vector<int> mv;
        for (std::size_t j = 0; j < keep.size(); ++j)
          (r[j] <= thr && !moves[keep[j]] && !slow_object ? clusters[0].features : mv).push_back(keep[j]);
        keep = std::move(mv);
      }
      if (static_cast<int>(keep.size()) < params_.min_cluster_features) continue;
      for (std::vector<int>& part : splitSpatially(keep, obs)) {
        if (static_cast<int>(part.size()) < params_.min_cluster_features) continue;
        MotionCluster c;
        c.T_cur_prev = refitPart(fam, rig, part, moving[k], p_prev, obs);
        c.label = static_cast<int>(clusters.size());
        c.features = std::move(part);
        clusters.push_back(std::move(c));
      }
    }
    r.resize(n);
    // Unexplained points next to a moving cluster that fit its motion join it.
    std::vector<char> taken(idx.size(), 0);
    for (const MotionCluster& c : clusters)
      for (int j : c.features) taken[j] = 1;
    for (std::size_t c = 1; c < clusters.size(); ++c) {
      MotionCluster& mc = clusters[c];
      const ModelParams m = motionToParams(mc.T_cur_prev);
      const std::size_t n0 = mc.features.size();
      for (std::size_t j = 0; j < idx.size(); ++j) {
        if (taken[j]) continue;
        double rj;
        fam.residuals(m, {static_cast<int>(j)}, &rj);
        if (rj > thr) continue;
        for (std::size_t t = 0; t < n0; ++t) {
          const Eigen::Vector3d d = obs[mc.features[t]] - obs[j];
          if (d.head<2>().squaredNorm() <= params_.split_radius_px * params_.split_radius_px) {
            mc.features.push_back(static_cast<int>(j));
            taken[j] = 1;
            break;
          }
        }
      }
    }
    // Candidate indices -> feature indices; RMS per cluster.
    for (MotionCluster& c : clusters) {
      std::sort(c.features.begin(), c.features.end());
      double se = 0;
      for (int j : c.features) {
        const double e = stereoReprojectionError(rig, c.T_cur_prev, p_prev[j], obs[j]);
        se += e * e;
      }
      c.rms_px = c.features.empty() ? 0 : std::sqrt(se / c.features.size());
      for (int& j : c.features) {
        out.labels[idx[j]] = c.label;
        j = idx[j];
      }
    }
    out.clusters = std::move(clusters);
  }
  out.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace dymslam
