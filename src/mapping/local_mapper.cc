#include "dymslam/mapping/local_mapper.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace dymslam {
namespace {

bool finitePose(const SE3& T) { return T.matrix().allFinite(); }

Descriptor descriptorRow(const cv::Mat& d, int row) {
  Descriptor out{};
  if (d.empty() || row >= d.rows || d.type() != CV_8UC1 || d.cols < 32) return out;
  std::memcpy(out.data(), d.ptr<std::uint8_t>(row), out.size());
  return out;
}

}  // namespace

LocalMapper::LocalMapper(Atlas* atlas, const StereoRig& rig, LocalMapperParams params, Profiler* profiler)
    : atlas_(atlas), rig_(rig), params_(std::move(params)), profiler_(profiler), ba_(rig, params_.baParams()) {}

Result<MapUpdate> LocalMapper::insertKeyframe(const TrackedFrame& f, MapId map_id, const std::atomic<bool>* abort) {
  ScopedTimer total(profiler_, "map.total");
  std::shared_ptr<Map> map = atlas_ ? atlas_->map(map_id) : nullptr;
  std::ostringstream where;
  where << "LocalMapper::insertKeyframe (frame " << f.index << ", " << map_id << "): ";
  if (!map) return Error{where.str() + "unknown map"};
  if (!finitePose(f.T_world_camera)) return Error{where.str() + "the pose is not finite"};
  if (!f.descriptors.empty() &&
      (f.descriptors.rows != static_cast<int>(f.features.size()) || f.descriptors.type() != CV_8UC1 ||
       f.descriptors.cols != 32))
    return Error{where.str() + "descriptors must be one 32-byte CV_8U row per feature"};

  MapUpdate up;
  up.map = map_id;
  {
    ScopedTimer t(profiler_, "map.insert");
    up.keyframe = map->addKeyframe(f.T_world_camera, f.timestamp, f.index);
    for (std::size_t i = 0; i < f.features.size(); ++i) {
      const Feature& ft = f.features[i];
      if (ft.label != map->label() || ft.track_id < 0) continue;
      Observation o;
      o.u_l = ft.kp.pt.x;
      o.v = ft.kp.pt.y;
      o.u_r = ft.u_right >= 0 && !ft.stereo_direct ? ft.u_right : -1.0;
      o.sigma = std::pow(params_.octave_scale, std::max(0, ft.kp.octave));
      const MapPointId existing = map->pointForTrack(ft.track_id);
      if (existing.valid()) {
        o.point = existing;
        if (map->addObservation(up.keyframe, o).ok()) ++up.observations_added;
        continue;
      }
      const bool stereo = ft.u_right >= 0 && !ft.stereo_direct && ft.hasDepth() && ft.p_cur.allFinite();
      if (!stereo || ft.p_cur.z() < params_.min_depth || ft.p_cur.z() > params_.max_depth) continue;
      Result<MapPointId> p = map->addPoint(up.keyframe, o, f.T_world_camera * ft.p_cur,
                                           descriptorRow(f.descriptors, static_cast<int>(i)), ft.track_id);
      if (p.ok()) ++up.points_created;
    }
  }
  if (params_.fuse) {
    ScopedTimer t(profiler_, "map.fuse");
    up.points_fused = fuseDuplicates(*map, up.keyframe);
  }
  {
    ScopedTimer t(profiler_, "map.cull");
    up.points_culled = static_cast<int>(map->cullWeakPoints(params_.cull_min_observers, params_.cull_after_keyframes).size());
  }
  if (params_.ba) {
    ScopedTimer t(profiler_, "map.ba");
    up.ba = ba_.run(*map, abort);
  }
  if (params_.cull_keyframes) {
    ScopedTimer t(profiler_, "map.cull");
    up.keyframes_culled = cullKeyframes(*map, up.keyframe);
  }
  const MapSnapshot w = map->localWindow(params_.window_size);
  for (const auto& [id, kf] : w.keyframes)
    if (!w.isFixed(id)) up.poses[kf.frame_index] = kf.T_world_kf;
  for (const auto& [id, p] : w.points)
    for (long t : p.track_ids) up.points[t] = p.p_world;
  return up;
}

// Projects the window's points that `kf` does not observe into it; a point that lands
// on one of kf's observations (within fuse_radius sigmas, also in the right image for
// stereo, similar descriptor) is the same point: the two are fused, keeping the one
// with more observers.
int LocalMapper::fuseDuplicates(Map& map, KeyframeId kf_id) {
  const MapSnapshot w = map.localWindow(params_.window_size);
  auto kit = w.keyframes.find(kf_id);
  if (kit == w.keyframes.end()) return 0;
  const Keyframe& kf = kit->second;
  const SE3 T_kw = kf.T_world_kf.inverse();
  // Grid of kf's observations for the search.
  const double cell = 16.0;
  auto key = [&](double u, double v) {
    return static_cast<long>(std::floor(v / cell)) * 100000L + static_cast<long>(std::floor(u / cell));
  };
  std::unordered_map<long, std::vector<int>> grid;
  for (std::size_t i = 0; i < kf.observations.size(); ++i)
    grid[key(kf.observations[i].u_l, kf.observations[i].v)].push_back(static_cast<int>(i));

  std::set<MapPointId> gone;
  int fused = 0;
  for (const auto& [pid, p] : w.points) {
    if (gone.count(pid) || kf.find(pid)) continue;
    const Eigen::Vector3d pc = T_kw * p.p_world;
    if (pc.z() < params_.min_depth) continue;
    const double u = rig_.fx * pc.x() / pc.z() + rig_.cx;
    const double v = rig_.fy * pc.y() / pc.z() + rig_.cy;
    const double ur = u - rig_.bf() / pc.z();
    if (u < 0 || v < 0 || u >= rig_.width || v >= rig_.height) continue;
    int best = -1, best_d = params_.fuse_max_hamming + 1;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        auto g = grid.find(key(u + dx * cell, v + dy * cell));
        if (g == grid.end()) continue;
        for (int i : g->second) {
          const Observation& o = kf.observations[i];
          if (o.point == pid || gone.count(o.point)) continue;
          const double r = params_.fuse_radius * o.sigma;
          if (std::hypot(o.u_l - u, o.v - v) > r) continue;
          if (o.stereo() && std::abs(o.u_r - ur) > r) continue;
          auto q = w.points.find(o.point);
          if (q == w.points.end()) continue;
          const int d = hammingDistance(q->second.descriptor, p.descriptor);
          if (d < best_d) {
            best_d = d;
            best = i;
          }
        }
      }
    if (best < 0) continue;
    const MapPointId other = kf.observations[best].point;
    const MapPoint& q = w.points.at(other);
    const bool keep_other = q.nObs() > p.nObs() || (q.nObs() == p.nObs() && other < pid);
    const MapPointId keep = keep_other ? other : pid;
    const MapPointId drop = keep_other ? pid : other;
    if (map.fusePoints(keep, drop).ok()) {
      gone.insert(drop);
      ++fused;
    }
  }
  return fused;
}

// Window keyframes (not the newest, not the map's first) whose points are mostly seen
// by enough other keyframes are erased, one at a time.
int LocalMapper::cullKeyframes(Map& map, KeyframeId newest) {
  const std::vector<KeyframeId> ids = map.keyframeIds();
  if (ids.size() < 3) return 0;
  const std::size_t first = ids.size() > static_cast<std::size_t>(params_.window_size)
                                ? ids.size() - static_cast<std::size_t>(params_.window_size)
                                : 1;
  int culled = 0;
  for (std::size_t i = first; i < ids.size(); ++i) {
    if (ids[i] == newest || i == 0) continue;
    if (map.redundantKeyframes({ids[i]}, params_.kf_redundant_ratio, params_.kf_redundant_observers).empty()) continue;
    if (map.eraseKeyframe(ids[i]).ok()) ++culled;
  }
  return culled;
}

}  // namespace dymslam
