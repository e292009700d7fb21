#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "dymslam/mapping/atlas.h"
#include "dymslam/mapping/local_bundle_adjuster.h"
#include "synthetic_scene.h"

namespace dymslam {
namespace {

using test::pathPose;
using test::devRig;

struct Scene {
  std::unique_ptr<Atlas> atlas = std::make_unique<Atlas>();
  std::shared_ptr<Map> map;
  std::vector<SE3> T_true;
  std::vector<Eigen::Vector3d> p_true;
  std::vector<KeyframeId> kfs;
  std::vector<MapPointId> pts;  // per true point (invalid if never seen)
  std::set<std::pair<KeyframeId, MapPointId>> outliers;
  int n_obs = 0;
};

struct SceneSpec {
  StereoRig rig = devRig();  // dev_corridor's: fx 350, baseline 0.12 m (bf = 42 px m)
  int n_points = 300;
  int n_kf = 7;
  double noise_px = 0.5;
  double outlier_frac = 0.1;
  double pose_trans = 0.02;
  double pose_rot_deg = 0.5;
  double point_noise = 0.05;
  double min_depth = 1.5, max_depth = 10.0;
  unsigned seed = 7;
};

// A rig with a wider baseline and longer focal length (bf = 150 px m).
StereoRig wideRig() {
  StereoRig r = devRig();
  r.fx = r.fy = 500;
  r.baseline = 0.3;
  return r;
}

Scene makeScene(const SceneSpec& s) {
  const StereoRig& rig = s.rig;
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> px(0, s.noise_px), g(0, 1);
  std::uniform_real_distribution<double> uni(0, 1), mag(8, 40);
  Scene sc;
  sc.map = sc.atlas->map(Atlas::kWorldMap);
  sc.p_true = test::scenePoints(rig, s.n_points, s.n_kf / 2, &rng, s.min_depth, s.max_depth);
  sc.pts.assign(sc.p_true.size(), MapPointId());
  for (int i = 0; i < s.n_kf; ++i) {
    sc.T_true.push_back(pathPose(i));
    const SE3 T0 = i == 0 ? sc.T_true[i] : test::perturb(sc.T_true[i], s.pose_trans, s.pose_rot_deg, &rng);
    const KeyframeId kf = sc.map->addKeyframe(T0, 0.1 * i, 10 * i);
    sc.kfs.push_back(kf);
    for (std::size_t j = 0; j < sc.p_true.size(); ++j) {
      Eigen::Vector3d z;
      if (!test::project(rig, sc.T_true[i].inverse() * sc.p_true[j], &z)) continue;
      Observation o;
      o.u_l = z[0] + px(rng);
      o.v = z[1] + px(rng);
      o.u_r = z[2] + px(rng);
      const bool outlier = uni(rng) < s.outlier_frac;
      if (outlier) {
        const double a = uni(rng) * 2 * M_PI, m = mag(rng);
        o.u_l += m * std::cos(a);
        o.v += m * std::sin(a);
        o.u_r += m * std::cos(a) + (uni(rng) - 0.5) * 20;
        if (o.u_r < 0) o.u_r = 0;
      }
      if (!sc.pts[j].valid()) {
        const Eigen::Vector3d p0 = sc.p_true[j] + s.point_noise * Eigen::Vector3d(g(rng), g(rng), g(rng));
        Result<MapPointId> id = sc.map->addPoint(kf, o, p0, Descriptor{}, static_cast<long>(j));
        EXPECT_TRUE(id.ok());
        sc.pts[j] = *id;
      } else {
        o.point = sc.pts[j];
        EXPECT_TRUE(sc.map->addObservation(kf, o).ok());
      }
      if (outlier) sc.outliers.insert({kf, sc.pts[j]});
      ++sc.n_obs;
    }
  }
  return sc;
}

// Pose errors of every keyframe relative to keyframe 0 (translation m, rotation deg).
void poseErrors(const Scene& sc, double* max_t, double* max_r) {
  *max_t = *max_r = 0;
  const SE3 E0 = sc.map->keyframe(sc.kfs[0])->T_world_kf;
  for (std::size_t i = 1; i < sc.kfs.size(); ++i) {
    const SE3 Ei = sc.map->keyframe(sc.kfs[i])->T_world_kf;
    const SE3 rel_est = E0.inverse() * Ei;
    const SE3 rel_true = sc.T_true[0].inverse() * sc.T_true[i];
    const SE3 d = rel_est.inverse() * rel_true;
    *max_t = std::max(*max_t, d.translation().norm());
    *max_r = std::max(*max_r, rotationAngle(d.rotation()) * 180.0 / M_PI);
  }
}

// BA of `spec`'s scene; checks the pose errors (relative to keyframe 0, the fixed one), the
// outlier removal and the accuracy of the near points.
void checkRecovery(const SceneSpec& spec, double max_trans, double max_rot_deg, double max_near_point_err) {
  Scene sc = makeScene(spec);
  double t0, r0;
  poseErrors(sc, &t0, &r0);
  ASSERT_GT(t0, 0.01);  // the perturbation is visible
  ASSERT_GT(r0, 0.2);
  BaParams p;
  p.max_iterations = 20;
  LocalBundleAdjuster ba(spec.rig, p);
  const BaResult r = ba.run(*sc.map);
  double t1, r1;
  poseErrors(sc, &t1, &r1);
  std::cout << "BA (bf " << spec.rig.bf() << "): " << r.keyframes_optimised << " kf moved, " << r.keyframes_fixed
            << " fixed, " << r.points_optimised << " points, " << r.observations << " obs, " << r.iterations
            << " iterations, " << r.time_ms << " ms, cost " << r.initial_cost << " -> " << r.final_cost
            << ", outliers " << r.outliers_removed << " (injected " << sc.outliers.size() << "), pose error "
            << t0 * 1000 << " mm/" << r0 << " deg -> " << t1 * 1000 << " mm/" << r1 << " deg, sparse=" << r.sparse
            << "\n";
  EXPECT_FALSE(r.aborted);
  EXPECT_EQ(r.keyframes_optimised, spec.n_kf - 1);
  EXPECT_EQ(r.keyframes_fixed, 1);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_LT(t1, max_trans);
  EXPECT_LT(r1, max_rot_deg);
  // Outliers: (almost) all injected ones gone, (almost) no inlier removed.
  int outliers_left = 0;
  for (const auto& [kf, pt] : sc.outliers) {
    std::optional<Keyframe> k = sc.map->keyframe(kf);
    if (k && k->find(pt)) ++outliers_left;
  }
  const int wrongly_removed = r.outliers_removed - (static_cast<int>(sc.outliers.size()) - outliers_left);
  EXPECT_LE(outliers_left, static_cast<int>(0.02 * sc.outliers.size()));
  EXPECT_LE(wrongly_removed, static_cast<int>(0.01 * sc.n_obs));
  EXPECT_TRUE(sc.map->checkConsistency().ok()) << sc.map->checkConsistency().message();
  // Points within 4 m of the middle keyframe (far points are noisy with a short baseline).
  std::vector<double> err;
  for (std::size_t j = 0; j < sc.p_true.size(); ++j) {
    std::optional<MapPoint> mp = sc.map->point(sc.pts[j]);
    if (mp && (sc.T_true[3].inverse() * sc.p_true[j]).z() < 4.0) err.push_back((mp->p_world - sc.p_true[j]).norm());
  }
  ASSERT_GT(err.size(), 20u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], max_near_point_err);
}

// 300 points, 7 keyframes on a turning path, 0.5 px noise, 10 % outliers, poses off by 2 cm /
// 0.5 deg, points by 5 cm.
TEST(LocalBundleAdjuster, RecoversPosesAndRemovesOutliers) {
  SceneSpec s;
  s.rig = wideRig();
  checkRecovery(s, 0.003, 0.05, 0.01);
}

// The same on dev_corridor's rig: its short baseline puts the noise floor near 2-7 mm over
// 1.5 m of path (measured over 12 seeds), so the bounds are wider.
TEST(LocalBundleAdjuster, RecoversPosesOnTheCorridorRig) {
  SceneSpec s;
  s.seed = 12;
  checkRecovery(s, 0.01, 0.1, 0.02);
}

TEST(LocalBundleAdjuster, NoiseFreeSceneConvergesExactlyAndFindsEveryOutlier) {
  SceneSpec s;
  s.noise_px = 0;
  s.seed = 21;
  Scene sc = makeScene(s);
  BaParams p;
  p.max_iterations = 50;
  LocalBundleAdjuster ba(devRig(), p);
  const BaResult r = ba.run(*sc.map);
  double t1, r1;
  poseErrors(sc, &t1, &r1);
  EXPECT_LT(t1, 1e-6);
  EXPECT_LT(r1, 1e-5);
  // Every injected outlier goes; a point whose observations fit nowhere may lose an inlier too.
  EXPECT_GE(r.outliers_removed, static_cast<int>(sc.outliers.size()));
  EXPECT_LE(r.outliers_removed, static_cast<int>(sc.outliers.size()) + sc.n_obs / 200);
  for (const auto& [kf, pt] : sc.outliers) {
    std::optional<Keyframe> k = sc.map->keyframe(kf);
    EXPECT_TRUE(!k || !k->find(pt));
  }
  double worst = 0;
  for (std::size_t j = 0; j < sc.p_true.size(); ++j) {
    std::optional<MapPoint> mp = sc.map->point(sc.pts[j]);
    if (mp) worst = std::max(worst, (mp->p_world - sc.p_true[j]).norm());
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(LocalBundleAdjuster, WithoutBaThePosesStayWrong) {
  // Guards the test above against a scene where "nothing to do" would pass.
  SceneSpec s;
  s.seed = 11;
  Scene sc = makeScene(s);
  double t0, r0;
  poseErrors(sc, &t0, &r0);
  EXPECT_GT(t0, 0.003);
  EXPECT_GT(r0, 0.05);
}

TEST(LocalBundleAdjuster, DenseSchurGivesTheSameSolution) {
  SceneSpec s;
  s.seed = 4;
  Scene a = makeScene(s);
  Scene b = makeScene(s);
  BaParams p;
  p.max_iterations = 30;
  const BaResult ra = LocalBundleAdjuster(devRig(), p).run(*a.map);
  p.dense_schur = true;
  const BaResult rb = LocalBundleAdjuster(devRig(), p).run(*b.map);
  EXPECT_FALSE(rb.sparse);
  EXPECT_EQ(ra.outliers_removed, rb.outliers_removed);
  for (KeyframeId id : a.kfs) {
    const SE3 Ta = a.map->keyframe(id)->T_world_kf, Tb = b.map->keyframe(id)->T_world_kf;
    EXPECT_LT((Ta.translation() - Tb.translation()).norm(), 1e-5);
  }
}

TEST(LocalBundleAdjuster, AbortFlagStopsEarly) {
  SceneSpec s;
  s.seed = 3;
  Scene a = makeScene(s);
  Scene b = makeScene(s);
  BaParams p;
  p.max_iterations = 20;
  LocalBundleAdjuster ba(devRig(), p);
  std::atomic<bool> go(false), stop(true);
  const BaResult full = ba.run(*a.map, &go);
  const BaResult cut = ba.run(*b.map, &stop);
  EXPECT_FALSE(full.aborted);
  EXPECT_TRUE(cut.aborted);
  EXPECT_GT(full.iterations, 2);
  EXPECT_LT(cut.iterations, full.iterations);
  EXPECT_LE(cut.iterations, 1);
  EXPECT_TRUE(b.map->checkConsistency().ok());
}

TEST(LocalBundleAdjuster, AbortFromAnotherThread) {
  SceneSpec s;
  s.seed = 5;
  s.n_points = 600;
  Scene a = makeScene(s);
  BaParams p;
  p.max_iterations = 200;
  p.second_pass = false;
  LocalBundleAdjuster ba(devRig(), p);
  std::atomic<bool> stop(false);
  // The flag is raised while the solve runs; with 200 iterations allowed the solve would otherwise
  // run to convergence (which also ends it, so only "no crash and consistent" is certain).
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop = true;
  });
  const BaResult r = ba.run(*a.map, &stop);
  t.join();
  EXPECT_TRUE(a.map->checkConsistency().ok());
  EXPECT_GE(r.iterations, 0);
}

TEST(LocalBundleAdjuster, CommitIsSafeWhileAnotherThreadTakesSnapshots) {
  SceneSpec s;
  s.seed = 8;
  Scene sc = makeScene(s);
  LocalBundleAdjuster ba(devRig(), BaParams{});
  std::atomic<bool> done(false);
  std::atomic<int> n(0), bad(0);
  std::thread reader([&] {
    while (!done || n == 0) {
      const MapSnapshot w = sc.map->localWindow(7);
      for (const auto& [id, kf] : w.keyframes)
        for (const Observation& o : kf.observations)
          if (!w.points.count(o.point) || !w.points.at(o.point).p_world.allFinite()) ++bad;
      ++n;
    }
  });
  for (int i = 0; i < 3; ++i) ba.run(*sc.map);
  done = true;
  reader.join();
  EXPECT_EQ(bad, 0);
  EXPECT_GT(n, 0);
  EXPECT_TRUE(sc.map->checkConsistency().ok());
}

TEST(LocalBundleAdjuster, TimeBudgetIsRespected) {
  SceneSpec s;
  s.n_points = 600;
  Scene a = makeScene(s);
  BaParams p;
  p.max_iterations = 1000;
  p.time_budget_ms = 5;
  p.second_pass = false;
  LocalBundleAdjuster ba(devRig(), p);
  const BaResult r = ba.run(*a.map);
  // Ceres checks the limit once per iteration; one iteration of this problem is a few ms.
  EXPECT_LT(r.time_ms, 60);
}

TEST(LocalBundleAdjuster, OutsideKeyframesAreFixed) {
  SceneSpec s;
  s.n_kf = 9;
  Scene sc = makeScene(s);
  const SE3 T1 = sc.map->keyframe(sc.kfs[1])->T_world_kf;
  BaParams p;
  p.window_size = 7;  // keyframes 2..8 move; 0 and 1 observe window points and are fixed
  LocalBundleAdjuster ba(devRig(), p);
  const BaResult r = ba.run(*sc.map);
  EXPECT_EQ(r.keyframes_optimised, 7);
  EXPECT_EQ(r.keyframes_fixed, 2);
  const SE3 T1b = sc.map->keyframe(sc.kfs[1])->T_world_kf;
  EXPECT_TRUE(T1.isApprox(T1b, 1e-12));
}

TEST(BaParams, CheckNamesEveryBadValue) {
  BaParams p;
  EXPECT_TRUE(p.check().ok());
  p.window_size = 0;
  p.huber_stereo = -1;
  p.disparity_weight = -1;
  const Status s = p.check();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("window_size"), std::string::npos);
  EXPECT_NE(s.message().find("huber_stereo"), std::string::npos);
  EXPECT_NE(s.message().find("disparity_weight"), std::string::npos);
}

}  // namespace
}  // namespace dymslam
namespace dymslam { namespace {
// Measurement aid (not a test): pose errors over seeds; WIDE=1 for the wide rig.
TEST(LocalBundleAdjuster, DISABLED_SeedSweep) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    SceneSpec s; s.seed = seed; if (getenv("WIDE")) s.rig = wideRig();
    Scene sc = makeScene(s);
    BaParams p; p.max_iterations = 20;
    LocalBundleAdjuster ba(s.rig, p);
    const BaResult r = ba.run(*sc.map);
    double t1, r1; poseErrors(sc, &t1, &r1);
    std::cout << seed << " " << t1 * 1000 << " mm " << r1 << " deg " << r.time_ms << " ms it " << r.iterations << " out " << r.outliers_removed << "/" << sc.outliers.size() << "\n";
  }
}
}}
namespace dymslam { namespace {
// Timing aid (not a test): default BaParams, window 7, tracking-like start (1 cm / 0.2 deg),
// 150 / 300 points per keyframe; median of 5 runs; DENSE=1 for DENSE_SCHUR.
TEST(LocalBundleAdjuster, DISABLED_Timing) {
  for (int n : {150, 300}) {
    std::vector<double> ms;
    int obs = 0, it = 0;
    for (unsigned seed = 1; seed <= 5; ++seed) {
      SceneSpec s; s.seed = seed; s.n_points = n; s.pose_trans = 0.01; s.pose_rot_deg = 0.2; s.point_noise = 0.02;
      Scene sc = makeScene(s);
      BaParams p;
      p.dense_schur = getenv("DENSE") != nullptr;
      LocalBundleAdjuster ba(s.rig, p);
      const BaResult r = ba.run(*sc.map);
      ms.push_back(r.time_ms); obs = r.observations; it = r.iterations;
    }
    std::sort(ms.begin(), ms.end());
    std::cout << n << " points: " << obs / 7 << " obs/kf, median " << ms[2] << " ms (min " << ms[0] << ", max " << ms[4] << "), iterations " << it << "\n";
  }
}
}}
