#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "dymslam/mapping/atlas.h"

namespace dymslam {
namespace {

Observation obs(double u, double v, double ur = -1, MapPointId p = MapPointId()) {
  Observation o;
  o.point = p;
  o.u_l = u;
  o.v = v;
  o.u_r = ur;
  return o;
}

SE3 at(double x) {
  SE3 T = SE3::Identity();
  T.translation().x() = x;
  return T;
}

TEST(Ids, TypedAndInvalidByDefault) {
  KeyframeId k;
  EXPECT_FALSE(k.valid());
  EXPECT_TRUE(KeyframeId(0).valid());
  EXPECT_TRUE(MapPointId(3) < MapPointId(4));
  EXPECT_EQ(std::hash<MapId>()(MapId(5)), std::hash<std::int64_t>()(5));
}

TEST(Atlas, StartsWithTheWorldMapAndCreatesIndependentMaps) {
  Atlas atlas;
  ASSERT_EQ(atlas.mapIds().size(), 1u);
  EXPECT_EQ(atlas.mapIds()[0], Atlas::kWorldMap);
  const MapId obj = atlas.createMap(3);
  EXPECT_NE(obj, Atlas::kWorldMap);
  EXPECT_EQ(atlas.map(obj)->label(), 3);
  std::shared_ptr<Map> world = atlas.map(Atlas::kWorldMap);
  std::shared_ptr<Map> other = atlas.map(obj);
  const KeyframeId a = world->addKeyframe(at(0), 0, 0);
  const KeyframeId b = other->addKeyframe(at(1), 0, 0);
  EXPECT_NE(a, b);  // ids unique across maps
  EXPECT_EQ(world->numKeyframes(), 1u);
  EXPECT_EQ(other->numKeyframes(), 1u);
  EXPECT_FALSE(world->keyframe(b).has_value());
  // A point of one map cannot be observed from the other.
  Result<MapPointId> p = world->addPoint(a, obs(10, 10, 5), Eigen::Vector3d(0, 0, 5), Descriptor{}, 1);
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(other->addObservation(b, obs(1, 1, -1, *p)).ok());
  EXPECT_EQ(other->pointForTrack(1), MapPointId());  // track index per map
  EXPECT_FALSE(atlas.eraseMap(Atlas::kWorldMap).ok());
  EXPECT_TRUE(atlas.eraseMap(obj).ok());
  EXPECT_EQ(atlas.map(obj), nullptr);
  EXPECT_EQ(other->numKeyframes(), 1u);  // holders keep a valid map
  EXPECT_FALSE(atlas.snapshot(obj).ok());
  EXPECT_NE(atlas.createMap(), obj);  // map ids are not reused
}

TEST(Map, EraseKeyframeRemovesItsObservationsFromPoints) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  const KeyframeId k0 = m.addKeyframe(at(0), 0, 0);
  const KeyframeId k1 = m.addKeyframe(at(1), 1, 1);
  const MapPointId shared = *m.addPoint(k0, obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 10);
  const MapPointId only0 = *m.addPoint(k0, obs(2, 2, 1.5), Eigen::Vector3d(1, 0, 4), Descriptor{}, 11);
  ASSERT_TRUE(m.addObservation(k1, obs(3, 3, 2, shared)).ok());
  EXPECT_FALSE(m.addObservation(k1, obs(3, 3, 2, shared)).ok());  // twice
  EXPECT_EQ(m.point(shared)->nObs(), 2);
  ASSERT_TRUE(m.eraseKeyframe(k0).ok());
  EXPECT_FALSE(m.keyframe(k0).has_value());
  ASSERT_TRUE(m.point(shared).has_value());
  EXPECT_EQ(m.point(shared)->observers, std::vector<KeyframeId>{k1});
  EXPECT_FALSE(m.point(only0).has_value());          // lost its only observer
  EXPECT_EQ(m.pointForTrack(11), MapPointId());      // and its track link
  EXPECT_EQ(m.pointForTrack(10), shared);
  EXPECT_TRUE(m.checkConsistency().ok()) << m.checkConsistency().message();
  EXPECT_FALSE(m.eraseKeyframe(k0).ok());
  // Ids are never reused.
  const KeyframeId k2 = m.addKeyframe(at(2), 2, 2);
  EXPECT_GT(k2, k1);
  const MapPointId p2 = *m.addPoint(k2, obs(1, 1), Eigen::Vector3d(0, 0, 1), Descriptor{}, 11);
  EXPECT_GT(p2, only0);
}

TEST(Map, ErasePointRemovesItFromKeyframes) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  const KeyframeId k0 = m.addKeyframe(at(0), 0, 0);
  const KeyframeId k1 = m.addKeyframe(at(1), 1, 1);
  const MapPointId p = *m.addPoint(k0, obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 5);
  const MapPointId q = *m.addPoint(k0, obs(5, 1, 4.5), Eigen::Vector3d(0, 1, 4), Descriptor{}, 6);
  ASSERT_TRUE(m.addObservation(k1, obs(3, 3, 2, p)).ok());
  ASSERT_TRUE(m.erasePoint(p).ok());
  EXPECT_EQ(m.keyframe(k0)->find(p), nullptr);
  EXPECT_EQ(m.keyframe(k1)->find(p), nullptr);
  EXPECT_NE(m.keyframe(k0)->find(q), nullptr);
  EXPECT_EQ(m.pointForTrack(5), MapPointId());
  EXPECT_FALSE(m.erasePoint(p).ok());
  // Erasing the last observation erases the point.
  ASSERT_TRUE(m.eraseObservation(k0, q).ok());
  EXPECT_FALSE(m.point(q).has_value());
  EXPECT_TRUE(m.checkConsistency().ok()) << m.checkConsistency().message();
  // A track links one point only.
  const MapPointId r = *m.addPoint(k1, obs(9, 9, 8), Eigen::Vector3d(0, 0, 3), Descriptor{}, 7);
  EXPECT_FALSE(m.addPoint(k1, obs(9, 9, 8), Eigen::Vector3d(0, 0, 3), Descriptor{}, 7).ok());
  EXPECT_EQ(m.pointForTrack(7), r);
}

TEST(Map, FusePointsMergesObservationsAndTracks) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  const KeyframeId k0 = m.addKeyframe(at(0), 0, 0);
  const KeyframeId k1 = m.addKeyframe(at(1), 1, 1);
  const KeyframeId k2 = m.addKeyframe(at(2), 2, 2);
  const MapPointId a = *m.addPoint(k0, obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 1);
  ASSERT_TRUE(m.addObservation(k1, obs(2, 1, 1, a)).ok());
  const MapPointId b = *m.addPoint(k1, obs(2.2, 1, 1.1), Eigen::Vector3d(0, 0, 4.1), Descriptor{}, 2);
  ASSERT_TRUE(m.addObservation(k2, obs(3, 1, 2, b)).ok());
  ASSERT_TRUE(m.fusePoints(a, b).ok());
  EXPECT_FALSE(m.point(b).has_value());
  const MapPoint pa = *m.point(a);
  EXPECT_EQ(pa.observers, (std::vector<KeyframeId>{k0, k1, k2}));
  EXPECT_EQ(m.keyframe(k1)->observations.size(), 1u);  // k1 saw both: keeps its observation of a
  EXPECT_EQ(m.keyframe(k1)->find(a)->u_l, 2);
  EXPECT_EQ(m.pointForTrack(2), a);
  EXPECT_EQ(m.pointForTrack(1), a);
  EXPECT_EQ(pa.track_ids, (std::vector<long>{1, 2}));
  EXPECT_TRUE(m.checkConsistency().ok()) << m.checkConsistency().message();
  EXPECT_FALSE(m.fusePoints(a, a).ok());
  EXPECT_FALSE(m.fusePoints(a, b).ok());
}

TEST(Map, SnapshotIsACopy) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  const KeyframeId k0 = m.addKeyframe(at(0), 0, 0);
  Descriptor d{};
  d[0] = 7;
  const MapPointId p = *m.addPoint(k0, obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), d, 1);
  Result<MapSnapshot> s = atlas.snapshot(Atlas::kWorldMap);
  ASSERT_TRUE(s.ok());
  const std::uint64_t v = s->version;
  MapCommit c;
  c.poses.emplace_back(k0, at(5));
  c.points.emplace_back(p, Eigen::Vector3d(1, 2, 3));
  m.commit(c);
  m.addKeyframe(at(1), 1, 1);
  ASSERT_TRUE(m.erasePoint(p).ok());
  EXPECT_EQ(s->keyframes.size(), 1u);
  EXPECT_EQ(s->keyframes.at(k0).T_world_kf.translation().x(), 0);
  EXPECT_EQ(s->points.at(p).p_world, Eigen::Vector3d(0, 0, 4));
  EXPECT_EQ(s->points.at(p).descriptor[0], 7);
  EXPECT_EQ(s->keyframes.at(k0).observations.size(), 1u);
  EXPECT_GT(m.version(), v);
  EXPECT_EQ(m.keyframe(k0)->T_world_kf.translation().x(), 5);
}

TEST(Map, LocalWindowMarksOutsideObserversFixed) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  std::vector<KeyframeId> k;
  for (int i = 0; i < 5; ++i) k.push_back(m.addKeyframe(at(i), i, i));
  const MapPointId old_only = *m.addPoint(k[0], obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 1);
  const MapPointId shared = *m.addPoint(k[1], obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 2);
  ASSERT_TRUE(m.addObservation(k[4], obs(1, 1, 0.5, shared)).ok());
  const MapPointId recent = *m.addPoint(k[3], obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 3);
  const MapSnapshot w = m.localWindow(2);  // k3, k4
  EXPECT_EQ(w.keyframes.size(), 3u);       // + k1 (fixed)
  EXPECT_EQ(w.fixed, std::set<KeyframeId>{k[1]});
  EXPECT_TRUE(w.points.count(shared));
  EXPECT_TRUE(w.points.count(recent));
  EXPECT_FALSE(w.points.count(old_only));
  EXPECT_FALSE(atlas.localWindow(MapId(99), 2).ok());
}

TEST(Map, CullWeakPointsAfterGracePeriod) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  const KeyframeId k0 = m.addKeyframe(at(0), 0, 0);
  const MapPointId weak = *m.addPoint(k0, obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 1);
  const MapPointId good = *m.addPoint(k0, obs(2, 1, 1.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 2);
  const KeyframeId k1 = m.addKeyframe(at(1), 1, 1);
  ASSERT_TRUE(m.addObservation(k1, obs(2, 1, 1.5, good)).ok());
  EXPECT_TRUE(m.cullWeakPoints(2, 2).empty());  // created 1 keyframe ago: still in its grace period
  const KeyframeId k2 = m.addKeyframe(at(2), 2, 2);
  const MapPointId young = *m.addPoint(k2, obs(3, 1, 2.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 3);
  const std::vector<MapPointId> culled = m.cullWeakPoints(2, 2);
  EXPECT_EQ(culled, std::vector<MapPointId>{weak});
  EXPECT_TRUE(m.point(good).has_value());
  EXPECT_TRUE(m.point(young).has_value());
  EXPECT_EQ(m.keyframe(k0)->observations.size(), 1u);
  EXPECT_TRUE(m.checkConsistency().ok());
}

TEST(Map, RedundantKeyframes) {
  Atlas atlas;
  Map& m = *atlas.map(Atlas::kWorldMap);
  std::vector<KeyframeId> k;
  for (int i = 0; i < 5; ++i) k.push_back(m.addKeyframe(at(i), i, i));
  // 10 points seen by k0..k3; k4 sees them and one point of its own.
  for (int j = 0; j < 10; ++j) {
    const MapPointId p = *m.addPoint(k[0], obs(j, 1, 0.5), Eigen::Vector3d(j, 0, 4), Descriptor{}, j);
    for (int i = 1; i < 5; ++i) ASSERT_TRUE(m.addObservation(k[i], obs(j, 1, 0.5, p)).ok());
  }
  ASSERT_TRUE(m.addPoint(k[4], obs(50, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 50).ok());
  ASSERT_TRUE(m.addPoint(k[4], obs(51, 1, 0.5), Eigen::Vector3d(0, 0, 4), Descriptor{}, 51).ok());
  const std::vector<KeyframeId> r = m.redundantKeyframes({k[1], k[2], k[4]}, 0.9, 3);
  EXPECT_EQ(r, (std::vector<KeyframeId>{k[1], k[2]}));  // k4: 10/12 < 90 %
}

TEST(Map, ConcurrentSnapshotsAndCommits) {
  Atlas atlas;
  std::shared_ptr<Map> m = atlas.map(Atlas::kWorldMap);
  std::vector<KeyframeId> k;
  std::vector<MapPointId> p;
  for (int i = 0; i < 5; ++i) k.push_back(m->addKeyframe(at(i), i, i));
  for (int j = 0; j < 200; ++j) {
    p.push_back(*m->addPoint(k[j % 5], obs(j, 1, 0.5), Eigen::Vector3d(j, 0, 4), Descriptor{}, j));
    ASSERT_TRUE(m->addObservation(k[(j + 1) % 5], obs(j, 2, 0.5, p.back())).ok());
  }
  std::atomic<bool> done(false);
  std::atomic<int> snapshots(0), bad(0);
  std::thread reader([&] {
    while (!done) {
      const MapSnapshot s = (snapshots % 2) ? m->snapshot() : m->localWindow(3);
      // Internal consistency of the copy: every observation names a copied or outside point,
      // every copied pose is one of the committed values (all keyframes share one x per commit).
      for (const auto& [id, pt] : s.points)
        for (KeyframeId o : pt.observers)
          if (s.keyframes.count(o) && !s.keyframes.at(o).find(id)) ++bad;
      double x = -1;
      for (const auto& [id, kf] : s.keyframes) {
        if (x < 0) x = kf.T_world_kf.translation().y();
        if (kf.T_world_kf.translation().y() != x) ++bad;  // a half-applied commit
      }
      ++snapshots;
    }
  });
  long next_track = 1000;
  while (snapshots == 0) std::this_thread::yield();  // the reader runs
  for (int it = 0; it < 300 || (snapshots < 200 && it < 200000); ++it) {
    MapCommit c;
    for (KeyframeId id : k) {
      SE3 T = at(0);
      T.translation().y() = it;
      c.poses.emplace_back(id, T);
    }
    for (MapPointId id : p) c.points.emplace_back(id, Eigen::Vector3d(it, 0, 4));
    m->commit(c);
    // Structural edits as well: a new point, then erase it again.
    Result<MapPointId> q = m->addPoint(k[it % 5], obs(1, 1, 0.5), Eigen::Vector3d(0, 0, 3), Descriptor{}, next_track++);
    if (!q.ok()) {
      ADD_FAILURE() << q.message();
      break;
    }
    EXPECT_TRUE(m->addObservation(k[(it + 2) % 5], obs(1, 1, 0.5, *q)).ok());
    if (it % 2 || it > 1000) {
      EXPECT_TRUE(m->erasePoint(*q).ok());
    }
  }
  done = true;
  reader.join();
  EXPECT_EQ(bad, 0);
  EXPECT_GT(snapshots, 0);
  EXPECT_TRUE(m->checkConsistency().ok()) << m->checkConsistency().message();
}

}  // namespace
}  // namespace dymslam
