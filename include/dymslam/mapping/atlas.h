// The keyframe Atlas: one Map per motion model (see map.h). Map 0 is the static
// world and always exists; createMap() adds maps for moving objects or for the
// world after a tracking loss. Thread-safe: the list of maps has its own lock,
// each map its own (there is no lock for the whole world).
#pragma once

#include <map>
#include <memory>
#include <shared_mutex>
#include <vector>

#include "dymslam/core/result.h"
#include "dymslam/mapping/ids.h"
#include "dymslam/mapping/map.h"

namespace dymslam {

class Atlas {
 public:
  static constexpr MapId kWorldMap{0};

  Atlas();  // with map 0 (label 0)
  Atlas(const Atlas&) = delete;
  Atlas& operator=(const Atlas&) = delete;

  // A new empty map; ids are never reused.
  MapId createMap(int label = 0);
  // Shared ownership: a map erased meanwhile stays valid for whoever holds it.
  std::shared_ptr<Map> map(MapId id) const;  // nullptr if unknown
  std::vector<MapId> mapIds() const;         // ascending
  // Map 0 cannot be erased.
  Status eraseMap(MapId id);

  Result<MapSnapshot> snapshot(MapId id) const;
  Result<MapSnapshot> localWindow(MapId id, int n) const;

 private:
  std::shared_ptr<detail::IdCounters> ids_;
  mutable std::shared_mutex mutex_;
  std::map<MapId, std::shared_ptr<Map>> maps_;
  std::int64_t next_map_ = 0;
};

}  // namespace dymslam
