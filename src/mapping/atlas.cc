#include "dymslam/mapping/atlas.h"

#include <mutex>
#include <sstream>

namespace dymslam {
namespace {
std::string name(MapId id) {
  std::ostringstream ss;
  ss << id;
  return ss.str();
}
}  // namespace

Atlas::Atlas() : ids_(std::make_shared<detail::IdCounters>()) { createMap(0); }

MapId Atlas::createMap(int label) {
  std::unique_lock lock(mutex_);
  MapId id(next_map_++);
  maps_.emplace(id, std::make_shared<Map>(id, label, ids_));
  return id;
}

std::shared_ptr<Map> Atlas::map(MapId id) const {
  std::shared_lock lock(mutex_);
  auto it = maps_.find(id);
  return it == maps_.end() ? nullptr : it->second;
}

std::vector<MapId> Atlas::mapIds() const {
  std::shared_lock lock(mutex_);
  std::vector<MapId> out;
  for (const auto& kv : maps_) out.push_back(kv.first);
  return out;
}

Status Atlas::eraseMap(MapId id) {
  if (id == kWorldMap) return Error{"Atlas::eraseMap: map 0 (the static world) cannot be erased"};
  std::unique_lock lock(mutex_);
  if (!maps_.erase(id)) return Error{"Atlas::eraseMap: unknown " + name(id)};
  return Status::Ok();
}

Result<MapSnapshot> Atlas::snapshot(MapId id) const {
  std::shared_ptr<Map> m = map(id);
  if (!m) return Error{"Atlas::snapshot: unknown " + name(id)};
  return m->snapshot();
}

Result<MapSnapshot> Atlas::localWindow(MapId id, int n) const {
  std::shared_ptr<Map> m = map(id);
  if (!m) return Error{"Atlas::localWindow: unknown " + name(id)};
  return m->localWindow(n);
}

}  // namespace dymslam
