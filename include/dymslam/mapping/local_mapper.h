// Local mapping, thread-free: inserts tracking keyframes into one map of the
// Atlas, creates / fuses / culls map points, culls redundant keyframes and runs
// the local bundle adjustment. The pipeline's "local BA" module owns the thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <unordered_map>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/profiler.h"
#include "dymslam/core/result.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/mapping/atlas.h"
#include "dymslam/mapping/local_bundle_adjuster.h"
#include "dymslam/mapping/local_mapper_params.h"
#include "dymslam/tracking/types.h"

namespace dymslam {

// What tracking can apply after a keyframe was mapped.
struct MapUpdate {
  MapId map;
  KeyframeId keyframe;                                // the inserted keyframe
  std::map<std::uint64_t, SE3> poses;                 // frame index -> T_world_kf, window keyframes after BA
  std::unordered_map<long, Eigen::Vector3d> points;   // track id -> p_world, points of the window
  BaResult ba;
  int points_created = 0;
  int observations_added = 0;  // of existing points (by track id)
  int points_fused = 0;
  int points_culled = 0;       // weak points erased
  int keyframes_culled = 0;    // redundant keyframes erased
};

class LocalMapper {
 public:
  // `atlas` must outlive the mapper; `params` should have passed check(). The profiler
  // (may be null) gets map.insert, map.fuse, map.cull, map.ba, map.total.
  LocalMapper(Atlas* atlas, const StereoRig& rig, LocalMapperParams params, Profiler* profiler = nullptr);

  // Adds `kf` to `map`: its features whose label equals the map's label and that carry a
  // track id observe the point of that track, or (with a stereo match and a depth in
  // range) create it; then fusion, culling and the local BA (cut short when `abort`
  // becomes true). Fails (changing nothing) for an unknown map or a malformed frame.
  Result<MapUpdate> insertKeyframe(const TrackedFrame& kf, MapId map = Atlas::kWorldMap,
                                   const std::atomic<bool>* abort = nullptr);

  const LocalMapperParams& params() const { return params_; }

 private:
  int fuseDuplicates(Map& map, KeyframeId kf);
  int cullKeyframes(Map& map, KeyframeId newest);

  Atlas* atlas_;
  StereoRig rig_;
  LocalMapperParams params_;
  Profiler* profiler_;
  LocalBundleAdjuster ba_;
};

}  // namespace dymslam
