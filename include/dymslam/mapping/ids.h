// Strongly typed ids of the keyframe atlas. Ids are handed out by the Atlas from
// counters shared by all its maps: an id is never reused, not even after the
// object it named was erased, and ids of different kinds cannot be mixed up.
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>

namespace dymslam {

template <class Tag>
struct TypedId {
  static constexpr std::int64_t kInvalid = -1;
  std::int64_t value = kInvalid;

  constexpr TypedId() = default;
  constexpr explicit TypedId(std::int64_t v) : value(v) {}
  constexpr bool valid() const { return value >= 0; }
  constexpr explicit operator bool() const { return valid(); }
  friend constexpr bool operator==(TypedId a, TypedId b) { return a.value == b.value; }
  friend constexpr bool operator!=(TypedId a, TypedId b) { return a.value != b.value; }
  friend constexpr bool operator<(TypedId a, TypedId b) { return a.value < b.value; }
  friend constexpr bool operator>(TypedId a, TypedId b) { return a.value > b.value; }
  friend constexpr bool operator<=(TypedId a, TypedId b) { return a.value <= b.value; }
  friend constexpr bool operator>=(TypedId a, TypedId b) { return a.value >= b.value; }
  friend std::ostream& operator<<(std::ostream& os, TypedId id) { return os << Tag::prefix() << id.value; }
};

struct KeyframeIdTag { static constexpr const char* prefix() { return "kf"; } };
struct MapPointIdTag { static constexpr const char* prefix() { return "pt"; } };
struct MapIdTag { static constexpr const char* prefix() { return "map"; } };

using KeyframeId = TypedId<KeyframeIdTag>;  // unique over the whole Atlas
using MapPointId = TypedId<MapPointIdTag>;  // unique over the whole Atlas
using MapId = TypedId<MapIdTag>;            // map 0 is the static world

}  // namespace dymslam

namespace std {
template <class Tag>
struct hash<dymslam::TypedId<Tag>> {
  size_t operator()(dymslam::TypedId<Tag> id) const noexcept { return std::hash<std::int64_t>()(id.value); }
};
}  // namespace std
