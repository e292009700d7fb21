#include "dymslam/tracking/tracker.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "dymslam/tracking/features.h"
#include "dymslam/tracking/pose_solver.h"
#include "dymslam/tracking/stereo_matcher.h"

namespace dymslam {

const char* toString(TrackingState s) {
  switch (s) {
    case TrackingState::kInit: return "init";
    case TrackingState::kOk: return "ok";
    case TrackingState::kLost: return "lost";
    case TrackingState::kRelocalised: return "relocalised";
  }
  return "?";
}

namespace {

// Buckets feature indices by pixel for radius queries.
class FeatureGrid {
 public:
  FeatureGrid(const std::vector<Feature>& f, int width, int height, int cell)
      : cell_(cell), cols_((width + cell - 1) / cell), rows_((height + cell - 1) / cell), cells_(cols_ * rows_) {
    for (int i = 0; i < static_cast<int>(f.size()); ++i) {
      const int cx = std::clamp(static_cast<int>(f[i].kp.pt.x) / cell_, 0, cols_ - 1);
      const int cy = std::clamp(static_cast<int>(f[i].kp.pt.y) / cell_, 0, rows_ - 1);
      cells_[cy * cols_ + cx].push_back(i);
    }
  }
  template <class Fn>
  void forEachNear(double u, double v, double r, Fn fn) const {
    const int x0 = std::max(0, static_cast<int>(std::floor((u - r) / cell_)));
    const int x1 = std::min(cols_ - 1, static_cast<int>(std::floor((u + r) / cell_)));
    const int y0 = std::max(0, static_cast<int>(std::floor((v - r) / cell_)));
    const int y1 = std::min(rows_ - 1, static_cast<int>(std::floor((v + r) / cell_)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        for (int i : cells_[y * cols_ + x]) fn(i);
  }

 private:
  int cell_, cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

// The nearest descriptor (Hamming distance) to `desc` among the features within r px of
// (u, v) that `accept` takes: its index (-1: none), its distance and the second best one.
struct NearestTwo {
  int index = -1, best = INT_MAX, second = INT_MAX;
  // found, within max_hamming, and (ratio > 0) best <= ratio * second where there is a second
  bool accepted(int max_hamming, double ratio) const {
    return index >= 0 && best <= max_hamming && (ratio <= 0 || second == INT_MAX || best <= ratio * second);
  }
};
template <class Accept>
NearestTwo nearestTwo(const FeatureGrid& grid, const std::vector<Feature>& f, const cv::Mat& descriptors,
                      const std::uint8_t* desc, double u, double v, double r, Accept accept) {
  NearestTwo t;
  grid.forEachNear(u, v, r, [&](int i) {
    const double du = f[i].kp.pt.x - u, dv = f[i].kp.pt.y - v;
    if (du * du + dv * dv > r * r || !accept(f[i])) return;
    const int d = hammingDistance(desc, descriptors.ptr<std::uint8_t>(i));
    if (d < t.best) {
      t.second = t.best;
      t.best = d;
      t.index = i;
    } else if (d < t.second) {
      t.second = d;
    }
  });
  return t;
}

cv::Mat toGray(const cv::Mat& img) {
  if (img.empty()) return cv::Mat();
  cv::Mat g;
  if (img.channels() == 3) cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  else if (img.channels() == 4) cv::cvtColor(img, g, cv::COLOR_BGRA2GRAY);
  else g = img;
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U);
  return g;
}

}  // namespace

Tracker::Tracker(const StereoRig& rig, TrackerParams params, Profiler* profiler)
    : rig_(rig), params_(std::move(params)), profiler_(profiler),
      extractor_(std::make_unique<FeatureExtractor>(params_)) {}

Tracker::~Tracker() = default;

void Tracker::setStaticLabels(const std::map<long, int>& labels) {
  for (const auto& [id, label] : labels) {
    if (label == 0) labels_.erase(id);
    else labels_[id] = label;
  }
}

void Tracker::applyMapPoints(const std::unordered_map<long, Eigen::Vector3d>& points) {
  for (const auto& [track, p_world] : points) {
    auto it = map_.find(track);
    if (it != map_.end()) it->second.p_world = p_world;
  }
}

void Tracker::focusBoxes(std::vector<cv::Rect>* left, std::vector<cv::Rect>* right) const {
  left->clear();
  right->clear();
  if (params_.focus_cell_px <= 0 || !has_prev_ || labels_.empty()) return;
  struct Samples {
    std::vector<float> u, v, d;
  };
  std::map<int, Samples> objects;
  for (const Feature& f : prev_.features) {
    const auto it = f.track_id >= 0 ? labels_.find(f.track_id) : labels_.end();
    if (it == labels_.end() || it->second <= 0) continue;
    Samples& s = objects[it->second];
    s.u.push_back(f.kp.pt.x);
    s.v.push_back(f.kp.pt.y);
    if (f.u_right >= 0) s.d.push_back(f.kp.pt.x - f.u_right);
  }
  // the 10th and 90th percentiles: a few stray labels do not widen the box
  auto range = [](std::vector<float> x) {
    std::sort(x.begin(), x.end());
    const std::size_t lo = x.size() / 10, hi = x.size() - 1 - x.size() / 10;
    return std::make_pair(x[lo], x[hi]);
  };
  const cv::Rect image(0, 0, rig_.width, rig_.height);
  const float m = static_cast<float>(params_.focus_margin_px);
  for (const auto& [label, s] : objects) {
    if (s.u.size() < 5) continue;
    const auto [u0, u1] = range(s.u);
    const auto [v0, v1] = range(s.v);
    const auto [d0, d1] = s.d.empty() ? std::make_pair(0.0f, 0.0f) : range(s.d);
    const cv::Rect l(cv::Point(static_cast<int>(u0 - m), static_cast<int>(v0 - m)),
                     cv::Point(static_cast<int>(u1 + m) + 1, static_cast<int>(v1 + m) + 1));
    left->push_back(l & image);
    const cv::Rect r(cv::Point(static_cast<int>(u0 - d1 - m), l.y), cv::Point(static_cast<int>(u1 - d0 + m) + 1, l.br().y));
    right->push_back(r & image);
  }
}

void Tracker::extractAndMatchStereo(const cv::Mat& left, const cv::Mat& right, TrackedFrame* out) {
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  cv::Mat& right_gray = out->right_gray;
  {
    ScopedTimer t(profiler_, "track.features");
    out->left_gray = toGray(left);
    right_gray = toGray(right);
    std::vector<cv::Rect> focus_l, focus_r;
    focusBoxes(&focus_l, &focus_r);
    extractor_->extract(out->left_gray, &kl, &dl, focus_l);
    if (!right_gray.empty() && right_gray.size() == out->left_gray.size()) extractor_->extract(right_gray, &kr, &dr, focus_r);
  }
  ScopedTimer t(profiler_, "track.stereo");
  std::vector<float> ur;
  std::vector<char> direct;
  if (!kr.empty()) ur = matchStereo(out->left_gray, right_gray, kl, dl, kr, dr, rig_, params_, &direct);
  out->features.resize(kl.size());
  out->descriptors = dl;
  const double bf = rig_.bf();
  for (std::size_t i = 0; i < kl.size(); ++i) {
    Feature& f = out->features[i];
    f.kp = kl[i];
    if (!ur.empty() && ur[i] >= 0) {
      const double disp = kl[i].pt.x - ur[i];
      const double z = bf / disp;
      f.u_right = ur[i];
      f.stereo_direct = direct[i] != 0;
      f.depth = static_cast<float>(z);
      f.p_cur << (kl[i].pt.x - rig_.cx) * z / rig_.fx, (kl[i].pt.y - rig_.cy) * z / rig_.fy, z;
    }
  }
}

void Tracker::associateTemporal(const SE3& T_cur_prev, double radius, TrackedFrame* out) {
  std::vector<Feature>& cur = out->features;
  const int n_cur = static_cast<int>(cur.size());
  std::vector<int> best_dist(n_cur, INT_MAX), best_prev(n_cur, -1);
  if (has_prev_ && !prev_.features.empty() && n_cur > 0) {
    FeatureGrid grid(cur, rig_.width, rig_.height, 16);
    const double r = radius;
    for (int j = 0; j < static_cast<int>(prev_.features.size()); ++j) {
      const Feature& pf = prev_.features[j];
      Eigen::Vector3d p_prev = pf.hasDepth() ? pf.p_cur
                                             : Eigen::Vector3d((pf.kp.pt.x - rig_.cx) / rig_.fx * params_.far_depth,
                                                               (pf.kp.pt.y - rig_.cy) / rig_.fy * params_.far_depth,
                                                               params_.far_depth);
      Eigen::Vector3d uvr;
      if (!projectStereo(rig_, T_cur_prev * p_prev, &uvr)) continue;
      const NearestTwo m = nearestTwo(grid, cur, out->descriptors, prev_.descriptors.ptr<std::uint8_t>(j), uvr.x(),
                                                 uvr.y(), r, [](const Feature&) { return true; });
      if (!m.accepted(params_.temporal_max_hamming, params_.temporal_ratio)) continue;
      if (m.best < best_dist[m.index]) {
        best_dist[m.index] = m.best;
        best_prev[m.index] = j;
      }
    }
  }
  for (int i = 0; i < n_cur; ++i) {
    Feature& f = cur[i];
    f.has_prev = f.prev_has_depth = false;
    f.prev_index = -1;
    f.p_prev.setZero();
    f.uv_prev = cv::Point2f();
    const int j = best_prev[i];
    if (j >= 0) {
      const Feature& pf = prev_.features[j];
      f.has_prev = true;
      f.prev_index = j;
      f.uv_prev = pf.kp.pt;
      f.prev_has_depth = pf.hasDepth();
      if (pf.hasDepth()) f.p_prev = pf.p_cur;
      f.track_id = pf.track_id;
    } else {
      f.track_id = next_track_id_++;
    }
    auto it = labels_.find(f.track_id);
    f.label = it == labels_.end() ? 0 : it->second;
  }
}

void Tracker::refineTracksKlt(TrackedFrame* out) const {
  const int w = params_.temporal_klt_half_window;
  if (w <= 0 || !has_prev_ || prev_.left_gray.empty() || out->left_gray.size() != prev_.left_gray.size()) return;
  std::vector<cv::Point2f> from, to;
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(out->features.size()); ++i) {
    const Feature& f = out->features[i];
    if (!f.has_prev) continue;
    from.push_back(f.uv_prev);
    to.push_back(f.kp.pt);
    idx.push_back(i);
  }
  if (idx.empty()) return;
  std::vector<unsigned char> ok;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(prev_.left_gray, out->left_gray, from, to, ok, err, cv::Size(2 * w + 1, 2 * w + 1), 0,
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 10, 0.01),
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    Feature& f = out->features[idx[k]];
    const cv::Point2f p = to[k];
    if (!ok[k] || !std::isfinite(p.x) || !std::isfinite(p.y) || p.x < 0 || p.y < 0 || p.x > rig_.width - 1 ||
        p.y > rig_.height - 1 || std::hypot(p.x - f.kp.pt.x, p.y - f.kp.pt.y) > params_.temporal_klt_max_shift_px)
      continue;
    const float dx = p.x - f.kp.pt.x;
    f.kp.pt = p;
    if (f.u_right >= 0) {  // the disparity stays: the right point moves with the left one
      f.u_right += dx;
      const double z = f.depth;
      f.p_cur << (p.x - rig_.cx) * z / rig_.fx, (p.y - rig_.cy) * z / rig_.fy, z;
    }
  }
}

int Tracker::recoverTracks(const SE3& T_cw_pred, TrackedFrame* out) {
  const int G = params_.track_recovery_frames;
  if (G < 2 || !has_prev_) {
    ended_.clear();
    return 0;
  }
  std::vector<Feature>& cur = out->features;
  std::unordered_set<long> alive;
  for (const Feature& f : cur) alive.insert(f.track_id);
  ended_.erase(std::remove_if(ended_.begin(), ended_.end(),
                              [&](const EndedTrack& e) {
                                return e.last_index + static_cast<std::uint64_t>(G) < out->index || alive.count(e.track_id);
                              }),
               ended_.end());
  int n = 0;
  if (!ended_.empty() && !cur.empty()) {
    FeatureGrid grid(cur, rig_.width, rig_.height, 16);
    const double r = params_.track_recovery_radius_px;
    std::vector<int> best_dist(cur.size(), INT_MAX), best_e(cur.size(), -1);
    for (int k = 0; k < static_cast<int>(ended_.size()); ++k) {
      const EndedTrack& e = ended_[k];
      // (an object's track is not predicted by the camera's motion)
      const auto lab = labels_.find(e.track_id);
      if (lab != labels_.end() && lab->second != 0) continue;
      Eigen::Vector3d uvr;
      if (!projectStereo(rig_, T_cw_pred * e.p_world, &uvr)) continue;
      const double disp = uvr.x() - uvr.z();
      const NearestTwo m =
          nearestTwo(grid, cur, out->descriptors, e.descriptor.data(), uvr.x(), uvr.y(), r, [&](const Feature& f) {
            // at the depth the track had (not an occluder in front of its point, nor the background behind)
            return !f.has_prev && f.u_right >= 0 && std::abs(f.kp.pt.x - f.u_right - disp) <= 1.0 + 0.1 * disp;
          });
      if (!m.accepted(params_.temporal_max_hamming, params_.temporal_ratio)) continue;
      if (m.best < best_dist[m.index]) {
        best_dist[m.index] = m.best;
        best_e[m.index] = k;
      }
    }
    std::vector<char> used(ended_.size(), 0);
    for (std::size_t i = 0; i < cur.size(); ++i) {
      if (best_e[i] < 0) continue;
      Feature& f = cur[i];
      f.track_id = ended_[best_e[i]].track_id;
      const auto it = labels_.find(f.track_id);
      f.label = it == labels_.end() ? 0 : it->second;
      alive.insert(f.track_id);
      used[best_e[i]] = 1;
      ++n;
    }
    std::size_t w = 0;
    for (std::size_t k = 0; k < ended_.size(); ++k)
      if (!used[k]) ended_[w++] = ended_[k];
    ended_.resize(w);
  }
  const SE3 T_wc_prev = T_cw_prev_.inverse();
  for (int j = 0; j < static_cast<int>(prev_.features.size()); ++j) {
    const Feature& pf = prev_.features[j];
    if (!pf.hasDepth() || alive.count(pf.track_id)) continue;
    EndedTrack e;
    e.track_id = pf.track_id;
    e.last_index = prev_.index;
    e.p_world = T_wc_prev * pf.p_cur;
    std::memcpy(e.descriptor.data(), prev_.descriptors.ptr<std::uint8_t>(j), 32);
    ended_.push_back(e);
  }
  return n;
}

bool Tracker::estimateAndRefine(const SE3& T_cw_pred, bool ransac, TrackedFrame* out, SE3* T_cw) {
  std::vector<PoseObservation> obs;
  std::vector<int> feat_of_obs;
  obs.reserve(out->features.size());
  for (int i = 0; i < static_cast<int>(out->features.size()); ++i) {
    const Feature& f = out->features[i];
    if (f.label != 0) continue;
    auto it = map_.find(f.track_id);
    if (it == map_.end()) continue;
    PoseObservation o;
    o.p_ref = it->second.p_world;
    o.u = f.kp.pt.x;
    o.v = f.kp.pt.y;
    o.ur = f.u_right >= 0 && !f.stereo_direct ? f.u_right : -1.0;
    o.weight = 1.0 + 0.2 * std::min(it->second.n_inlier, 10);
    obs.push_back(o);
    feat_of_obs.push_back(i);
  }
  PoseSolverOptions opt;
  opt.ransac_iterations = params_.ransac_iterations;
  opt.sigma_px = params_.ransac_sigma_px;
  opt.robust_scale = params_.robust_scale;
  // The second pass (after the local-map search) starts from a refined pose.
  opt.refine_rounds = ransac ? params_.refine_rounds : std::min(2, params_.refine_rounds);
  opt.refine_iterations = params_.refine_iterations;
  opt.min_inliers = params_.min_inliers;
  opt.accept_prior_ratio = params_.accept_prior_ratio;
  opt.seed = params_.seed + static_cast<std::uint32_t>(out->index);
  if (static_cast<int>(obs.size()) < params_.min_inliers) return false;
  ScopedTimer timer(profiler_, ransac ? "track.pose.ransac" : "track.pose.refine");
  PoseEstimate est = ransac ? estimatePose(rig_, obs, opt, &T_cw_pred) : refinePose(rig_, obs, T_cw_pred, opt);
  if (!est.ok) return false;  // the features keep their flags from an earlier pass
  for (auto& f : out->features) f.inlier = false;
  for (std::size_t k = 0; k < obs.size(); ++k) out->features[feat_of_obs[k]].inlier = est.inliers[k] != 0;
  out->n_inliers = est.n_inliers;
  *T_cw = est.T_cam_ref;
  return true;
}

int Tracker::searchLocalMap(const SE3& T_cw, TrackedFrame* out) {
  ScopedTimer timer(profiler_, "track.pose.local_map");
  std::vector<Feature>& cur = out->features;
  if (cur.empty() || params_.map_search_radius <= 0) return 0;
  // Map points not observed in this frame.
  std::unordered_map<long, int> seen;
  for (int i = 0; i < static_cast<int>(cur.size()); ++i) seen.emplace(cur[i].track_id, i);
  std::vector<long> ids;
  for (const auto& [id, mp] : map_)
    if (!seen.count(id) && !labels_.count(id)) ids.push_back(id);
  std::sort(ids.begin(), ids.end());  // deterministic order
  FeatureGrid grid(cur, rig_.width, rig_.height, 16);
  const double r = params_.map_search_radius;
  std::vector<int> best_dist(cur.size(), INT_MAX);
  std::vector<long> best_id(cur.size(), -1);
  for (long id : ids) {
    const MapPoint& mp = map_.at(id);
    Eigen::Vector3d uvr;
    if (!projectStereo(rig_, T_cw * mp.p_world, &uvr)) continue;
    if (uvr.x() < 0 || uvr.y() < 0 || uvr.x() >= rig_.width || uvr.y() >= rig_.height) continue;
    const NearestTwo m =
        nearestTwo(grid, cur, out->descriptors, mp.descriptor.data(), uvr.x(), uvr.y(), r, [&](const Feature& f) {
          // not already on a track with a map point; at about the point's disparity
          return !f.has_prev && !map_.count(f.track_id) && (f.u_right < 0 || std::abs(f.u_right - uvr.z()) <= 2 * r);
        });
    if (!m.accepted(params_.map_max_hamming, 0.9)) continue;
    if (m.best < best_dist[m.index]) {
      best_dist[m.index] = m.best;
      best_id[m.index] = id;
    }
  }
  int n = 0;
  for (std::size_t i = 0; i < cur.size(); ++i) {
    if (best_id[i] < 0) continue;
    cur[i].track_id = best_id[i];
    ++n;
  }
  return n;
}

void Tracker::updateMap(const SE3& T_cw, bool pose_ok, bool keyframe, TrackedFrame* out) {
  const SE3 T_wc = T_cw.inverse();
  const double bf = rig_.bf();
  auto addObservation = [&](const Feature& f, MapPoint* mp) {
    const double disp = bf / f.depth;
    const double w = disp * disp * disp * disp;  // sigma_Z ~ Z^2 / bf ~ 1 / disp^2
    mp->p_world = (mp->weight * mp->p_world + w * (T_wc * f.p_cur)) / (mp->weight + w);
    mp->weight += w;
  };
  for (int i = 0; i < static_cast<int>(out->features.size()); ++i) {
    const Feature& f = out->features[i];
    auto it = map_.find(f.track_id);
    if (it != map_.end()) {
      MapPoint& mp = it->second;
      mp.last_seen = out->index;
      std::memcpy(mp.descriptor.data(), out->descriptors.ptr<std::uint8_t>(i), 32);
      if (f.inlier) {
        ++mp.n_inlier;
        mp.outlier_streak = 0;
        if (params_.fuse_observations && f.hasDepth() && !f.stereo_direct) addObservation(f, &mp);
      } else if (pose_ok && f.label == 0 && ++mp.outlier_streak >= params_.max_outlier_streak) {
        // (no outlier counting on lost frames: the predicted pose proves nothing)
        map_.erase(it);
        dynamic_tracks_.insert(f.track_id);
      }
    } else if (keyframe && f.hasDepth() && !f.stereo_direct && f.label == 0 && !dynamic_tracks_.count(f.track_id)) {
      MapPoint mp;
      addObservation(f, &mp);
      mp.last_seen = out->index;
      std::memcpy(mp.descriptor.data(), out->descriptors.ptr<std::uint8_t>(i), 32);
      map_.emplace(f.track_id, mp);
    }
  }
  // Forget ended tracks.
  std::unordered_set<long> live;
  for (const Feature& f : out->features)
    if (dynamic_tracks_.count(f.track_id)) live.insert(f.track_id);
  dynamic_tracks_.swap(live);
  for (auto it = map_.begin(); it != map_.end();) {
    if (out->index > it->second.last_seen + static_cast<std::uint64_t>(params_.map_keep_frames) ||
        labels_.count(it->first))
      it = map_.erase(it);
    else
      ++it;
  }
}

TrackedFrame Tracker::track(const StereoFrame& frame) {
  ScopedTimer total(profiler_, "track.total");
  TrackedFrame out;
  out.index = frame.index;
  out.timestamp = frame.timestamp;
  extractAndMatchStereo(frame.left, frame.right, &out);

  // Lost for too long: start a new map at the predicted pose, so the trajectory stays in
  // the same world frame as far as the constant-velocity prediction carries it.
  int n_stereo = 0;
  for (const Feature& f : out.features)
    if (f.hasDepth()) ++n_stereo;
  const bool restart = has_prev_ && lost_streak_ >= params_.new_map_after_lost && n_stereo >= params_.kf_min_points;
  if (restart) {
    anchor_ = velocity_ * T_cw_prev_;
    has_prev_ = false;
    velocity_ = SE3::Identity();
    map_.clear();
    dynamic_tracks_.clear();
    labels_.clear();
    ended_.clear();
    prev_ = TrackedFrame();
    ++map_index_;
  }
  out.map_index = map_index_;

  const SE3 T_cw_pred = has_prev_ ? velocity_ * T_cw_prev_ : anchor_;
  {
    ScopedTimer t(profiler_, "track.temporal");
    associateTemporal(velocity_, params_.temporal_radius, &out);
    refineTracksKlt(&out);
    recoverTracks(T_cw_pred, &out);
  }
  ScopedTimer t(profiler_, "track.pose");
  SE3 T_cw = T_cw_pred;
  bool ok = false;
  if (!has_prev_) {
    out.state = restart ? TrackingState::kRelocalised : TrackingState::kInit;
    ok = true;
  } else if (estimateAndRefine(T_cw_pred, true, &out, &T_cw)) {
    ok = true;
    out.state = TrackingState::kOk;
    if (searchLocalMap(T_cw, &out) > 0) {
      SE3 T_refined = T_cw;
      if (estimateAndRefine(T_cw, false, &out, &T_refined)) T_cw = T_refined;
    }
  } else if (has_prev_ && !prev_.features.empty() && !out.features.empty() &&
             [&] {
               // The motion changed more than the prediction allows: associate again in a
               // wider window (3x) and retry before declaring the frame lost.
               ScopedTimer t(profiler_, "track.temporal_retry");
               associateTemporal(velocity_, 3 * params_.temporal_radius, &out);
               return estimateAndRefine(T_cw_pred, true, &out, &T_cw);
             }()) {
    ok = true;
    out.state = TrackingState::kOk;
  } else {
    out.state = TrackingState::kLost;
    T_cw = T_cw_pred;
    out.n_inliers = 0;
    for (auto& f : out.features) f.inlier = false;
  }

  int n_tracked = 0;
  for (const auto& f : out.features)
    if (f.inlier) ++n_tracked;
  ++frames_since_kf_;
  bool kf = !has_prev_ || !ok || frames_since_kf_ >= params_.kf_max_frames || n_tracked < params_.kf_min_points ||
            n_tracked < params_.kf_min_tracked_ratio * kf_tracked_;
  if (out.features.empty()) kf = false;
  out.is_keyframe = kf;
  updateMap(T_cw, ok, kf, &out);
  if (kf) {
    frames_since_kf_ = 0;
    int n_map = 0;
    for (const auto& f : out.features)
      if (map_.count(f.track_id)) ++n_map;
    kf_tracked_ = n_map;
  }

  // Labels of tracks that ended (and cannot be continued: not in ended_) are let go; the
  // segmentation labels only the tracks of its frame, so a long run would keep them all.
  if (!labels_.empty()) {
    std::unordered_set<long> alive;
    for (const Feature& f : out.features) alive.insert(f.track_id);
    for (const EndedTrack& e : ended_) alive.insert(e.track_id);
    for (auto it = labels_.begin(); it != labels_.end();) it = alive.count(it->first) ? std::next(it) : labels_.erase(it);
  }

  lost_streak_ = ok ? 0 : lost_streak_ + 1;
  if (has_prev_ && ok) velocity_ = T_cw * T_cw_prev_.inverse();
  T_cw_prev_ = T_cw;
  out.T_world_camera = T_cw.inverse();
  prev_ = out;
  has_prev_ = true;
  return out;
}

}  // namespace dymslam
