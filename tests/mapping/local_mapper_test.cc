#include <cmath>
#include <cstring>
#include <set>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dymslam/mapping/local_mapper.h"
#include "synthetic_scene.h"

namespace dymslam {
namespace {

using test::devRig;

// A world of points along a corridor-like path; keyframe i sees each visible point as a
// feature whose track id is the point's index (plus `track_offset` for re-detections).
struct World {
  StereoRig rig = devRig();
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> desc;
  std::mt19937 rng{3};

  World(int n_points, int n_kf) {
    for (int k = 0; k < n_kf; k += 2) {
      std::vector<Eigen::Vector3d> p = test::scenePoints(rig, n_points / ((n_kf + 1) / 2), k, &rng, 1.5, 8.0);
      points.insert(points.end(), p.begin(), p.end());
    }
    std::uniform_int_distribution<int> byte(0, 255);
    for (std::size_t i = 0; i < points.size(); ++i) {
      Descriptor d;
      for (auto& b : d) b = static_cast<std::uint8_t>(byte(rng));
      desc.push_back(d);
    }
  }

  // `T_est`: the pose tracking reports; features from the true pose with `noise` px.
  TrackedFrame frame(int i, const SE3& T_true, const SE3& T_est, double noise, long track_offset = 0,
                     int redetect_from = -1) {
    std::normal_distribution<double> px(0, noise);
    TrackedFrame f;
    f.index = static_cast<std::uint64_t>(10 * i);
    f.timestamp = 0.1 * i;
    f.T_world_camera = T_est;
    f.is_keyframe = true;
    std::vector<Descriptor> rows;
    for (std::size_t j = 0; j < points.size(); ++j) {
      Eigen::Vector3d z;
      if (!test::project(rig, T_true.inverse() * points[j], &z)) continue;
      Feature ft;
      ft.kp.pt = cv::Point2f(static_cast<float>(z[0] + px(rng)), static_cast<float>(z[1] + px(rng)));
      ft.u_right = static_cast<float>(z[2] + px(rng));
      const double disp = ft.kp.pt.x - ft.u_right;
      if (disp > 0.5) {
        ft.depth = static_cast<float>(rig.bf() / disp);
        ft.p_cur = Eigen::Vector3d((ft.kp.pt.x - rig.cx) * ft.depth / rig.fx, (ft.kp.pt.y - rig.cy) * ft.depth / rig.fy,
                                   ft.depth);
      }
      ft.track_id = static_cast<long>(j) + (redetect_from >= 0 && static_cast<int>(j) >= redetect_from ? track_offset : 0);
      f.features.push_back(ft);
      rows.push_back(desc[j]);
    }
    // A moving object: features with label 3 must not become static points.
    for (int k = 0; k < 20; ++k) {
      Feature ft;
      ft.kp.pt = cv::Point2f(100.f + 5 * k, 100.f);
      ft.u_right = 90.f + 5 * k;
      ft.depth = static_cast<float>(rig.bf() / 10.0);
      ft.p_cur = Eigen::Vector3d(0, 0, ft.depth);
      ft.track_id = 900000 + 100 * i + k;
      ft.label = 3;
      f.features.push_back(ft);
      rows.push_back(Descriptor{});
    }
    f.descriptors = cv::Mat(static_cast<int>(rows.size()), 32, CV_8UC1);
    for (std::size_t r = 0; r < rows.size(); ++r) std::memcpy(f.descriptors.ptr(static_cast<int>(r)), rows[r].data(), 32);
    return f;
  }
};

LocalMapperParams quietParams() {
  LocalMapperParams p;
  p.ba_time_budget_ms = 0;
  return p;
}

TEST(LocalMapper, CreatesOnePointPerTrackAcrossKeyframes) {
  World w(600, 6);
  Atlas atlas;
  LocalMapperParams p = quietParams();
  p.ba = false;
  p.cull_keyframes = false;
  LocalMapper mapper(&atlas, w.rig, p);
  std::set<long> tracks;
  for (int i = 0; i < 3; ++i) {
    const TrackedFrame f = w.frame(i, test::pathPose(i), test::pathPose(i), 0.0);
    Result<MapUpdate> u = mapper.insertKeyframe(f);
    ASSERT_TRUE(u.ok()) << u.message();
    for (const Feature& ft : f.features)
      if (ft.label == 0) tracks.insert(ft.track_id);
    if (i > 0) {
      EXPECT_GT(u->observations_added, 100);
    }
  }
  Map& m = *atlas.map(Atlas::kWorldMap);
  EXPECT_EQ(m.numKeyframes(), 3u);
  EXPECT_EQ(m.numPoints(), tracks.size());  // no label-3 feature made a point, every track one point
  EXPECT_EQ(m.pointForTrack(900000), MapPointId());
  int multi = 0;
  for (long t : tracks) {
    const MapPointId id = m.pointForTrack(t);
    ASSERT_TRUE(id.valid()) << t;
    const MapPoint mp = *m.point(id);
    EXPECT_EQ(mp.track_id, t);
    if (mp.nObs() == 3) ++multi;
    EXPECT_LT((mp.p_world - w.points[t]).norm(), 1e-3);  // noise-free (float pixels)
  }
  EXPECT_GT(multi, 100);
  EXPECT_TRUE(m.checkConsistency().ok()) << m.checkConsistency().message();
}

TEST(LocalMapper, FusesAReDetectedTrackWithItsPoint) {
  World w(600, 6);
  Atlas atlas;
  LocalMapperParams p = quietParams();
  p.ba = false;
  p.cull_keyframes = false;
  LocalMapper mapper(&atlas, w.rig, p);
  ASSERT_TRUE(mapper.insertKeyframe(w.frame(0, test::pathPose(0), test::pathPose(0), 0.2)).ok());
  ASSERT_TRUE(mapper.insertKeyframe(w.frame(1, test::pathPose(1), test::pathPose(1), 0.2)).ok());
  // Keyframe 2 lost every track from point 0 on and re-detected them under new ids.
  Result<MapUpdate> u = mapper.insertKeyframe(w.frame(2, test::pathPose(2), test::pathPose(2), 0.2, 50000, 0));
  ASSERT_TRUE(u.ok());
  Map& m = *atlas.map(Atlas::kWorldMap);
  EXPECT_GT(u->points_created, 100);
  EXPECT_GT(u->points_fused, 0.9 * u->points_created);
  // Both tracks of a point now name one point (a few noisy far points may stay apart), and
  // no two different points were merged.
  int both = 0, same = 0;
  for (long j = 0; j < static_cast<long>(w.points.size()); ++j) {
    const MapPointId a = m.pointForTrack(j), b = m.pointForTrack(j + 50000);
    if (!a.valid() || !b.valid()) continue;
    ++both;
    if (a == b) ++same;
    const MapPoint pa = *m.point(a);
    for (long t : pa.track_ids) EXPECT_TRUE(t == j || t == j + 50000) << t << " merged into track " << j;
  }
  EXPECT_GT(both, 100);
  EXPECT_GT(same, 0.95 * both);
  EXPECT_TRUE(m.checkConsistency().ok()) << m.checkConsistency().message();
}

TEST(LocalMapper, CullsPointsOfShortTracks) {
  World w(600, 8);
  Atlas atlas;
  LocalMapperParams p = quietParams();
  p.ba = false;
  p.fuse = false;  // keep the one-keyframe tracks apart from their points
  p.cull_keyframes = false;
  p.cull_after_keyframes = 2;
  LocalMapper mapper(&atlas, w.rig, p);
  // Keyframe 1 sees every point under a fresh track id (seen once only).
  ASSERT_TRUE(mapper.insertKeyframe(w.frame(0, test::pathPose(0), test::pathPose(0), 0)).ok());
  ASSERT_TRUE(mapper.insertKeyframe(w.frame(1, test::pathPose(1), test::pathPose(1), 0, 70000, 0)).ok());
  Map& m = *atlas.map(Atlas::kWorldMap);
  const std::size_t before = m.numPoints();
  int culled = 0;
  for (int i = 2; i < 4; ++i) {
    Result<MapUpdate> u = mapper.insertKeyframe(w.frame(i, test::pathPose(i), test::pathPose(i), 0));
    ASSERT_TRUE(u.ok());
    culled += u->points_culled;
  }
  EXPECT_GT(culled, 100);
  int left = 0;
  for (long j = 0; j < static_cast<long>(w.points.size()); ++j)
    if (m.pointForTrack(j + 70000).valid()) ++left;
  EXPECT_EQ(left, 0);
  EXPECT_GT(before, 0u);
  EXPECT_TRUE(m.checkConsistency().ok());
}

TEST(LocalMapper, BundleAdjustmentRefinesTrackingPoses) {
  World w(600, 16);
  Atlas atlas;
  LocalMapperParams p = quietParams();
  LocalMapper mapper(&atlas, w.rig, p);
  std::mt19937 rng(9);
  double err_in = 0, err_out = 0;
  double ba_ms = 0;
  int n_ba = 0, n_obs = 0, n_kf_obs = 0;
  MapUpdate last;
  for (int i = 0; i < 16; ++i) {
    const SE3 T = test::pathPose(i);
    const SE3 T_est = i == 0 ? T : test::perturb(T, 0.01, 0.2, &rng);
    Result<MapUpdate> u = mapper.insertKeyframe(w.frame(i, T, T_est, 0.5));
    ASSERT_TRUE(u.ok()) << u.message();
    if (i > 0) {
      err_in += (T_est.translation() - T.translation()).norm();
      ASSERT_TRUE(u->poses.count(10 * i));
      err_out += (u->poses.at(10 * i).translation() - T.translation()).norm();
      ba_ms += u->ba.time_ms;
      n_obs += u->ba.observations;
      n_kf_obs += static_cast<int>(atlas.map(Atlas::kWorldMap)->keyframe(u->keyframe)->observations.size());
      ++n_ba;
    }
    last = std::move(*u);
  }
  std::cout << "local mapping: mean BA " << ba_ms / n_ba << " ms per keyframe, " << n_obs / n_ba
            << " observations per BA, " << n_kf_obs / n_ba << " points per keyframe, window " << p.window_size << "; mean position error of the new keyframe "
            << 1000 * err_in / n_ba << " mm (tracking) -> " << 1000 * err_out / n_ba << " mm (after BA)\n";
  EXPECT_LT(err_out, 0.5 * err_in);
  // The update: window poses by frame index, points by track id.
  EXPECT_LE(last.poses.size(), static_cast<std::size_t>(p.window_size));
  EXPECT_GE(last.poses.size(), 2u);
  EXPECT_GT(last.points.size(), 100u);
  int near = 0;
  for (const auto& [track, pw] : last.points)
    if ((pw - w.points.at(static_cast<std::size_t>(track))).norm() < 0.1) ++near;
  EXPECT_GT(near, 0.8 * last.points.size());
  EXPECT_EQ(last.map, Atlas::kWorldMap);
  EXPECT_TRUE(atlas.map(Atlas::kWorldMap)->checkConsistency().ok());
}

TEST(LocalMapper, ObjectMapTakesOnlyItsLabel) {
  World w(300, 4);
  Atlas atlas;
  const MapId obj = atlas.createMap(3);
  LocalMapper mapper(&atlas, w.rig, quietParams());
  Result<MapUpdate> u = mapper.insertKeyframe(w.frame(0, test::pathPose(0), test::pathPose(0), 0), obj);
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->points_created, 20);
  EXPECT_EQ(atlas.map(Atlas::kWorldMap)->numKeyframes(), 0u);
}

TEST(LocalMapper, RejectsBadInput) {
  World w(300, 4);
  Atlas atlas;
  LocalMapper mapper(&atlas, w.rig, quietParams());
  TrackedFrame f = w.frame(0, test::pathPose(0), test::pathPose(0), 0);
  EXPECT_FALSE(mapper.insertKeyframe(f, MapId(42)).ok());
  TrackedFrame bad = f;
  bad.descriptors = cv::Mat(3, 32, CV_8UC1);
  Result<MapUpdate> r = mapper.insertKeyframe(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("descriptors"), std::string::npos);
  bad = f;
  bad.T_world_camera.translation().x() = NAN;
  EXPECT_FALSE(mapper.insertKeyframe(bad).ok());
  EXPECT_EQ(atlas.map(Atlas::kWorldMap)->numKeyframes(), 0u);
}

TEST(LocalMapperParams, LoadsKeysAndReportsEveryBadOne) {
  LocalMapperParams p;
  EXPECT_TRUE(p.check().ok());
  cv::FileStorage good("%YAML:1.0\nLocalMapping.window_size: 5\nLocalMapping.ba_time_budget_ms: 30.5\nLocalMapping.fuse: 0\n",
                       cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(p.load(good.root()).ok());
  EXPECT_EQ(p.window_size, 5);
  EXPECT_EQ(p.ba_time_budget_ms, 30.5);
  EXPECT_FALSE(p.fuse);
  EXPECT_EQ(p.baParams().window_size, 5);
  cv::FileStorage bad("%YAML:1.0\nLocalMapping.window_size: 0\nLocalMapping.fuse: 2\nLocalMapping.max_depth: \"far\"\n",
                      cv::FileStorage::READ | cv::FileStorage::MEMORY);
  LocalMapperParams q;
  const Status s = q.load(bad.root());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("LocalMapping.fuse"), std::string::npos);
  EXPECT_NE(s.message().find("LocalMapping.max_depth"), std::string::npos);
  LocalMapperParams r;
  r.window_size = 0;
  r.min_depth = -1;
  const Status c = r.check();
  EXPECT_NE(c.message().find("window_size"), std::string::npos);
  EXPECT_NE(c.message().find("min_depth"), std::string::npos);
}

}  // namespace
}  // namespace dymslam
