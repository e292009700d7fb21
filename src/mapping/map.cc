#include "dymslam/mapping/map.h"

#include <algorithm>
#include <mutex>
#include <sstream>
#include <string>

namespace dymslam {
namespace {

template <class T>
std::string str(const T& v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

void insertSorted(std::vector<KeyframeId>* v, KeyframeId id) {
  auto it = std::lower_bound(v->begin(), v->end(), id);
  if (it == v->end() || *it != id) v->insert(it, id);
}

bool eraseSorted(std::vector<KeyframeId>* v, KeyframeId id) {
  auto it = std::lower_bound(v->begin(), v->end(), id);
  if (it == v->end() || *it != id) return false;
  v->erase(it);
  return true;
}

bool eraseObs(std::vector<Observation>* obs, MapPointId p) {
  auto it = std::find_if(obs->begin(), obs->end(), [p](const Observation& o) { return o.point == p; });
  if (it == obs->end()) return false;
  obs->erase(it);
  return true;
}

}  // namespace

int hammingDistance(const Descriptor& a, const Descriptor& b) {
  int d = 0;
  for (std::size_t i = 0; i < a.size(); i += 8) {
    std::uint64_t x = 0, y = 0;
    for (int k = 0; k < 8; ++k) {
      x |= static_cast<std::uint64_t>(a[i + k]) << (8 * k);
      y |= static_cast<std::uint64_t>(b[i + k]) << (8 * k);
    }
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

const Observation* Keyframe::find(MapPointId p) const {
  for (const Observation& o : observations)
    if (o.point == p) return &o;
  return nullptr;
}

Map::Map(MapId id, int label, std::shared_ptr<detail::IdCounters> ids)
    : id_(id), label_(label), ids_(std::move(ids)) {}

KeyframeId Map::addKeyframe(const SE3& T_world_kf, double timestamp, std::uint64_t frame_index) {
  std::unique_lock lock(mutex_);
  Keyframe kf;
  kf.id = KeyframeId(ids_->next_keyframe.fetch_add(1));
  kf.frame_index = frame_index;
  kf.timestamp = timestamp;
  kf.T_world_kf = T_world_kf;
  kf.seq = next_seq_++;
  KeyframeId id = kf.id;
  keyframes_.emplace(id, std::move(kf));
  ++version_;
  return id;
}

Result<MapPointId> Map::addPoint(KeyframeId kf, const Observation& obs, const Eigen::Vector3d& p_world,
                                 const Descriptor& descriptor, long track_id) {
  std::unique_lock lock(mutex_);
  auto k = keyframes_.find(kf);
  if (k == keyframes_.end()) return Error{"Map::addPoint: unknown keyframe " + str(kf) + " in " + str(id_)};
  if (track_id >= 0 && track_index_.count(track_id))
    return Error{"Map::addPoint: track " + std::to_string(track_id) + " is already linked to " +
                 str(track_index_.at(track_id))};
  MapPoint p;
  p.id = MapPointId(ids_->next_point.fetch_add(1));
  p.p_world = p_world;
  p.descriptor = descriptor;
  p.observers.push_back(kf);
  p.first_kf = kf;
  p.created_seq = k->second.seq;
  p.track_id = track_id;
  if (track_id >= 0) {
    p.track_ids.push_back(track_id);
    track_index_[track_id] = p.id;
  }
  Observation o = obs;
  o.point = p.id;
  k->second.observations.push_back(o);
  MapPointId id = p.id;
  points_.emplace(id, std::move(p));
  ++version_;
  return id;
}

Status Map::addObservation(KeyframeId kf, const Observation& obs) {
  std::unique_lock lock(mutex_);
  auto k = keyframes_.find(kf);
  if (k == keyframes_.end()) return Error{"Map::addObservation: unknown keyframe " + str(kf)};
  auto p = points_.find(obs.point);
  if (p == points_.end()) return Error{"Map::addObservation: unknown point " + str(obs.point)};
  if (k->second.find(obs.point)) return Error{"Map::addObservation: " + str(kf) + " already observes " + str(obs.point)};
  k->second.observations.push_back(obs);
  insertSorted(&p->second.observers, kf);
  ++version_;
  return Status::Ok();
}

bool Map::eraseObservationLocked(KeyframeId kf, MapPointId p, bool* point_erased) {
  *point_erased = false;
  auto k = keyframes_.find(kf);
  auto pt = points_.find(p);
  if (k == keyframes_.end() || pt == points_.end()) return false;
  if (!eraseObs(&k->second.observations, p)) return false;
  eraseSorted(&pt->second.observers, kf);
  if (pt->second.observers.empty()) {
    erasePointLocked(p);
    *point_erased = true;
  }
  return true;
}

void Map::erasePointLocked(MapPointId p) {
  auto pt = points_.find(p);
  if (pt == points_.end()) return;
  for (KeyframeId kf : pt->second.observers) {
    auto k = keyframes_.find(kf);
    if (k != keyframes_.end()) eraseObs(&k->second.observations, p);
  }
  for (long t : pt->second.track_ids) {
    auto it = track_index_.find(t);
    if (it != track_index_.end() && it->second == p) track_index_.erase(it);
  }
  points_.erase(pt);
}

Status Map::eraseObservation(KeyframeId kf, MapPointId p) {
  std::unique_lock lock(mutex_);
  bool erased = false;
  if (!eraseObservationLocked(kf, p, &erased))
    return Error{"Map::eraseObservation: " + str(kf) + " does not observe " + str(p)};
  ++version_;
  return Status::Ok();
}

Status Map::eraseKeyframe(KeyframeId kf) {
  std::unique_lock lock(mutex_);
  auto k = keyframes_.find(kf);
  if (k == keyframes_.end()) return Error{"Map::eraseKeyframe: unknown keyframe " + str(kf)};
  std::vector<Observation> obs = std::move(k->second.observations);
  keyframes_.erase(k);
  for (const Observation& o : obs) {
    auto pt = points_.find(o.point);
    if (pt == points_.end()) continue;
    eraseSorted(&pt->second.observers, kf);
    if (pt->second.observers.empty()) erasePointLocked(o.point);
  }
  ++version_;
  return Status::Ok();
}

Status Map::erasePoint(MapPointId p) {
  std::unique_lock lock(mutex_);
  if (!points_.count(p)) return Error{"Map::erasePoint: unknown point " + str(p)};
  erasePointLocked(p);
  ++version_;
  return Status::Ok();
}

Status Map::fusePoints(MapPointId keep, MapPointId drop) {
  std::unique_lock lock(mutex_);
  if (keep == drop) return Error{"Map::fusePoints: cannot fuse " + str(keep) + " with itself"};
  auto pk = points_.find(keep);
  auto pd = points_.find(drop);
  if (pk == points_.end() || pd == points_.end())
    return Error{"Map::fusePoints: unknown point " + str(pk == points_.end() ? keep : drop)};
  MapPoint& K = pk->second;
  MapPoint& D = pd->second;
  for (KeyframeId kf : D.observers) {
    Keyframe& frame = keyframes_.at(kf);
    auto it = std::find_if(frame.observations.begin(), frame.observations.end(),
                           [drop](const Observation& o) { return o.point == drop; });
    if (it == frame.observations.end()) continue;
    if (frame.find(keep)) {
      frame.observations.erase(it);  // the keyframe already observes `keep`
    } else {
      it->point = keep;
      insertSorted(&K.observers, kf);
    }
  }
  for (long t : D.track_ids) {
    if (std::find(K.track_ids.begin(), K.track_ids.end(), t) == K.track_ids.end()) K.track_ids.push_back(t);
    track_index_[t] = keep;
  }
  if (D.first_kf < K.first_kf) {
    K.first_kf = D.first_kf;
    K.created_seq = D.created_seq;
  }
  points_.erase(pd);
  ++version_;
  return Status::Ok();
}

CommitStats Map::commit(const MapCommit& c) {
  std::unique_lock lock(mutex_);
  CommitStats s;
  for (const auto& [id, T] : c.poses) {
    auto k = keyframes_.find(id);
    if (k == keyframes_.end()) {
      ++s.skipped;
      continue;
    }
    k->second.T_world_kf = T;
    ++s.poses;
  }
  for (const auto& [id, p] : c.points) {
    auto pt = points_.find(id);
    if (pt == points_.end()) {
      ++s.skipped;
      continue;
    }
    pt->second.p_world = p;
    ++s.points;
  }
  for (const auto& [kf, p] : c.erase_observations) {
    bool erased = false;
    if (!eraseObservationLocked(kf, p, &erased)) {
      ++s.skipped;
      continue;
    }
    ++s.observations_erased;
    if (erased) ++s.points_erased;
  }
  ++version_;
  return s;
}

std::vector<MapPointId> Map::cullWeakPoints(int min_observers, int after_keyframes) {
  std::unique_lock lock(mutex_);
  std::vector<MapPointId> out;
  if (keyframes_.empty()) return out;
  const std::int64_t newest = next_seq_ - 1;
  for (const auto& [id, p] : points_)
    if (p.nObs() < min_observers && newest - p.created_seq >= after_keyframes) out.push_back(id);
  for (MapPointId id : out) erasePointLocked(id);
  if (!out.empty()) ++version_;
  return out;
}

std::vector<KeyframeId> Map::redundantKeyframes(const std::vector<KeyframeId>& candidates, double ratio,
                                                int min_other) const {
  std::shared_lock lock(mutex_);
  std::vector<KeyframeId> out;
  for (KeyframeId id : candidates) {
    auto k = keyframes_.find(id);
    if (k == keyframes_.end() || k->second.observations.empty()) continue;
    int redundant = 0;
    for (const Observation& o : k->second.observations) {
      auto pt = points_.find(o.point);
      if (pt != points_.end() && pt->second.nObs() - 1 >= min_other) ++redundant;
    }
    if (redundant >= ratio * static_cast<double>(k->second.observations.size())) out.push_back(id);
  }
  return out;
}

MapSnapshot Map::snapshot() const {
  std::shared_lock lock(mutex_);
  MapSnapshot s;
  s.map = id_;
  s.version = version_;
  s.keyframes = keyframes_;
  s.points = points_;
  return s;
}

MapSnapshot Map::localWindow(int n) const {
  std::shared_lock lock(mutex_);
  MapSnapshot s;
  s.map = id_;
  s.version = version_;
  int taken = 0;
  for (auto it = keyframes_.rbegin(); it != keyframes_.rend() && taken < n; ++it, ++taken) {
    s.keyframes.emplace(it->first, it->second);
    for (const Observation& o : it->second.observations) {
      if (s.points.count(o.point)) continue;
      auto pt = points_.find(o.point);
      if (pt != points_.end()) s.points.emplace(o.point, pt->second);
    }
  }
  std::set<KeyframeId> outside;
  for (const auto& [pid, p] : s.points)
    for (KeyframeId kf : p.observers)
      if (!s.keyframes.count(kf)) outside.insert(kf);
  for (KeyframeId kf : outside) {
    auto k = keyframes_.find(kf);
    if (k == keyframes_.end()) continue;
    s.keyframes.emplace(kf, k->second);
    s.fixed.insert(kf);
  }
  return s;
}

std::optional<Keyframe> Map::keyframe(KeyframeId id) const {
  std::shared_lock lock(mutex_);
  auto k = keyframes_.find(id);
  if (k == keyframes_.end()) return std::nullopt;
  return k->second;
}

std::optional<MapPoint> Map::point(MapPointId id) const {
  std::shared_lock lock(mutex_);
  auto p = points_.find(id);
  if (p == points_.end()) return std::nullopt;
  return p->second;
}

MapPointId Map::pointForTrack(long track_id) const {
  std::shared_lock lock(mutex_);
  auto it = track_index_.find(track_id);
  return it == track_index_.end() ? MapPointId() : it->second;
}

std::vector<KeyframeId> Map::keyframeIds() const {
  std::shared_lock lock(mutex_);
  std::vector<KeyframeId> out;
  out.reserve(keyframes_.size());
  for (const auto& kv : keyframes_) out.push_back(kv.first);
  return out;
}

std::size_t Map::numKeyframes() const {
  std::shared_lock lock(mutex_);
  return keyframes_.size();
}

std::size_t Map::numPoints() const {
  std::shared_lock lock(mutex_);
  return points_.size();
}

std::uint64_t Map::version() const {
  std::shared_lock lock(mutex_);
  return version_;
}

Status Map::checkConsistency() const {
  std::shared_lock lock(mutex_);
  for (const auto& [kid, kf] : keyframes_) {
    std::set<MapPointId> seen;
    for (const Observation& o : kf.observations) {
      if (!seen.insert(o.point).second) return Error{str(kid) + " observes " + str(o.point) + " twice"};
      auto pt = points_.find(o.point);
      if (pt == points_.end()) return Error{str(kid) + " observes the missing point " + str(o.point)};
      if (!std::binary_search(pt->second.observers.begin(), pt->second.observers.end(), kid))
        return Error{str(o.point) + " does not list its observer " + str(kid)};
    }
  }
  for (const auto& [pid, p] : points_) {
    if (p.observers.empty()) return Error{str(pid) + " has no observer"};
    if (!std::is_sorted(p.observers.begin(), p.observers.end())) return Error{str(pid) + ": observers unsorted"};
    for (KeyframeId kf : p.observers) {
      auto k = keyframes_.find(kf);
      if (k == keyframes_.end()) return Error{str(pid) + " lists the missing observer " + str(kf)};
      if (!k->second.find(pid)) return Error{str(kf) + " does not observe " + str(pid) + " that lists it"};
    }
  }
  for (const auto& [t, pid] : track_index_) {
    auto pt = points_.find(pid);
    if (pt == points_.end()) return Error{"track " + std::to_string(t) + " links the missing point " + str(pid)};
    if (std::find(pt->second.track_ids.begin(), pt->second.track_ids.end(), t) == pt->second.track_ids.end())
      return Error{"track " + std::to_string(t) + " is not listed by " + str(pid)};
  }
  return Status::Ok();
}

}  // namespace dymslam
