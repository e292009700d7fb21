// One map of the keyframe Atlas: keyframes and map points of one motion model
// (map 0: the static world; others: a moving object, or the world after a
// tracking loss). House style: the map owns its objects in id-keyed
// containers and references between them are ids.
//
// Invariants (kept by every edit, each edit atomic under the map's lock):
//  - a keyframe observes a point at most once, and it observes point p iff p
//    lists the keyframe among its observers;
//  - every point has at least one observer (a point that loses its last
//    observation is erased);
//  - every track id in the track index names a live point that lists it.
// Thread safety: every member function may be called from any thread. Edits
// take the map's exclusive lock, queries its shared lock; queries return copies
// (snapshots), so no reference into the map ever escapes it.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <shared_mutex>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/result.h"
#include "dymslam/mapping/ids.h"

namespace dymslam {

using Descriptor = std::array<std::uint8_t, 32>;  // ORB, 256 bits

int hammingDistance(const Descriptor& a, const Descriptor& b);

// A keyframe's measurement of a map point (rectified stereo pixels).
struct Observation {
  MapPointId point;
  double u_l = 0, v = 0;  // left pixel
  double u_r = -1;        // right column; < 0: monocular observation
  double sigma = 1;       // pixel standard deviation (from the keypoint's octave)
  bool stereo() const { return u_r >= 0; }
};

struct Keyframe {
  KeyframeId id;
  std::uint64_t frame_index = 0;
  double timestamp = 0;
  SE3 T_world_kf = SE3::Identity();
  std::vector<Observation> observations;  // at most one per point, in insertion order
  std::int64_t seq = 0;                   // insertion number within its map (0-based)

  const Observation* find(MapPointId p) const;
};

struct MapPoint {
  MapPointId id;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Descriptor descriptor{};
  std::vector<KeyframeId> observers;  // sorted ascending
  KeyframeId first_kf;                // keyframe that created it
  std::int64_t created_seq = 0;       // seq of that keyframe
  long track_id = -1;                 // front-end track it was created from (-1: none)
  std::vector<long> track_ids;        // every track linked to it (track_id first, then fused ones)

  int nObs() const { return static_cast<int>(observers.size()); }
};

// A copy of (part of) a map. `fixed` (only from Map::localWindow) lists the
// keyframes outside the window that observe window points; they are in
// `keyframes` too, the window keyframes are the others.
struct MapSnapshot {
  MapId map;
  std::uint64_t version = 0;  // the map's edit counter when the copy was taken
  std::map<KeyframeId, Keyframe> keyframes;
  std::map<MapPointId, MapPoint> points;
  std::set<KeyframeId> fixed;

  bool isFixed(KeyframeId id) const { return fixed.count(id) != 0; }
};

// A batch of edits applied atomically by Map::commit (e.g. a bundle adjustment's
// result). Ids that no longer exist are skipped and counted.
struct MapCommit {
  std::vector<std::pair<KeyframeId, SE3>> poses;  // new T_world_kf
  std::vector<std::pair<MapPointId, Eigen::Vector3d>> points;  // new p_world
  std::vector<std::pair<KeyframeId, MapPointId>> erase_observations;
};

struct CommitStats {
  int poses = 0;
  int points = 0;
  int observations_erased = 0;
  int points_erased = 0;  // points that lost their last observation
  int skipped = 0;        // entries naming ids that no longer exist
};

namespace detail {
struct IdCounters {
  std::atomic<std::int64_t> next_keyframe{0};
  std::atomic<std::int64_t> next_point{0};
};
}  // namespace detail

class Map {
 public:
  // Made by Atlas::createMap; `ids` is shared by all maps of one atlas.
  Map(MapId id, int label, std::shared_ptr<detail::IdCounters> ids);
  Map(const Map&) = delete;
  Map& operator=(const Map&) = delete;

  MapId id() const { return id_; }
  int label() const { return label_; }  // motion label of its features (0: static world)

  // ---- edits ----
  KeyframeId addKeyframe(const SE3& T_world_kf, double timestamp, std::uint64_t frame_index);
  // A new point observed by `kf` (obs.point is ignored). Fails if `kf` is unknown or
  // `track_id` (>= 0) is already linked to a live point.
  Result<MapPointId> addPoint(KeyframeId kf, const Observation& obs, const Eigen::Vector3d& p_world,
                              const Descriptor& descriptor, long track_id);
  // `kf` observes obs.point; fails if either is unknown or kf already observes it.
  Status addObservation(KeyframeId kf, const Observation& obs);
  // Removes one observation; erases the point if that was its last.
  Status eraseObservation(KeyframeId kf, MapPointId p);
  // Removes the keyframe and its observations; points left unobserved are erased.
  Status eraseKeyframe(KeyframeId kf);
  // Removes the point and every observation of it.
  Status erasePoint(MapPointId p);
  // Merges `drop` into `keep`: drop's observations move to keep (a keyframe that
  // observes both keeps its observation of keep), drop's tracks link to keep, drop is erased.
  Status fusePoints(MapPointId keep, MapPointId drop);
  CommitStats commit(const MapCommit& c);
  // Erases points with fewer than `min_observers` observing keyframes that were created at
  // least `after_keyframes` keyframes ago (seq of the newest keyframe - created_seq >=
  // after_keyframes). Returns the erased ids.
  std::vector<MapPointId> cullWeakPoints(int min_observers, int after_keyframes);
  // Candidates (among `candidates`) whose points are, for at least `ratio` of them, also
  // observed by at least `min_other` other keyframes (ORB-SLAM's redundancy rule).
  std::vector<KeyframeId> redundantKeyframes(const std::vector<KeyframeId>& candidates, double ratio,
                                             int min_other) const;

  // ---- queries (copies) ----
  MapSnapshot snapshot() const;
  // The newest `n` keyframes, every point they observe, and (marked fixed) every other
  // keyframe observing those points.
  MapSnapshot localWindow(int n) const;
  std::optional<Keyframe> keyframe(KeyframeId id) const;
  std::optional<MapPoint> point(MapPointId id) const;
  MapPointId pointForTrack(long track_id) const;  // invalid if none
  std::vector<KeyframeId> keyframeIds() const;    // ascending (= insertion order)
  std::size_t numKeyframes() const;
  std::size_t numPoints() const;
  std::uint64_t version() const;
  // Verifies the invariants above (for tests and debugging); names the first violation.
  Status checkConsistency() const;

 private:
  // Internal helpers; the caller holds the exclusive lock.
  bool eraseObservationLocked(KeyframeId kf, MapPointId p, bool* point_erased);
  void erasePointLocked(MapPointId p);

  const MapId id_;
  const int label_;
  std::shared_ptr<detail::IdCounters> ids_;
  mutable std::shared_mutex mutex_;
  std::map<KeyframeId, Keyframe> keyframes_;
  std::map<MapPointId, MapPoint> points_;
  std::unordered_map<long, MapPointId> track_index_;
  std::int64_t next_seq_ = 0;
  std::uint64_t version_ = 0;
};

}  // namespace dymslam
