// Rigid-motion model and multi-motion segmentation on synthetic stereo features.
#include <random>

#include <gtest/gtest.h>

#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/rigid_motion.h"
#include "seg_test_util.h"
#include "synthetic_motion.h"

namespace dymslam {
namespace {

TEST(RigidMotion, AlignAndRefineRecoverTheMotion) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const SE3 T = test::makePose(0.1, Eigen::Vector3d(0.2, -0.05, 0.3));
  const StereoRig rig = test::devRig();
  std::vector<Eigen::Vector3d> a, b, obs;
  for (int i = 0; i < 30; ++i) {
    a.push_back(Eigen::Vector3d(u(rng), u(rng) * 0.5, 5 + u(rng)));
    b.push_back(T * a.back());
    Eigen::Vector3d o;
    ASSERT_TRUE(projectStereoUvr(rig, b.back(), &o));
    obs.push_back(o);
  }
  SE3 E;
  ASSERT_TRUE(alignPointSets(a, b, &E));
  EXPECT_LT((E.matrix() - T.matrix()).norm(), 1e-9);
  // Collinear points are degenerate.
  EXPECT_FALSE(alignPointSets({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 0, 3)},
                              {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 0, 3)}, &E));
  SE3 G = test::makePose(0.13, Eigen::Vector3d(0.25, -0.02, 0.25));
  const double rms = refineStereoMotion(rig, a, obs, 2.0, 10, &G);
  EXPECT_LT(rms, 1e-6);
  EXPECT_LT((G.matrix() - T.matrix()).norm(), 1e-6);
  RigidMotionFamily fam(rig, a, b, obs);
  const std::vector<double> r = fam.allResiduals(motionToParams(T));
  for (double v : r) EXPECT_LT(v, 1e-6);
  EXPECT_LT((paramsToMotion(motionToParams(T)).matrix() - T.matrix()).norm(), 1e-15);
  // A sample that is not rigid (side lengths change) is degenerate.
  std::vector<Eigen::Vector3d> b2 = b;
  b2[1] += Eigen::Vector3d(6, 0, 0);  // beyond the depth uncertainty at 5 m
  RigidMotionFamily fam2(rig, a, b2, obs);
  EXPECT_TRUE(fam2.isDegenerate({0, 1, 2}));
  EXPECT_FALSE(fam.isDegenerate({0, 1, 2}));
}

// Static world + two objects of 60 points each, 0.5 px noise, wrong associations.
test::SynthFrame threeMotions(std::uint32_t seed, double outliers) {
  test::SyntheticSequence seq(seed, 0.5);
  seq.addStatic(480);
  test::SynthObject a;
  a.id = 1;
  a.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.7);
  a.T_wo0 = test::makePose(0, Eigen::Vector3d(-1.2, 0.3, 5));
  a.velocity = Eigen::Vector3d(0.06, 0, 0.05);
  a.yaw_rate = 0.03;
  test::SynthObject b;
  b.id = 2;
  b.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.6);
  b.T_wo0 = test::makePose(0.5, Eigen::Vector3d(1.5, 0.2, 7));
  b.velocity = Eigen::Vector3d(-0.1, 0, 0.0);
  seq.addObject(a);
  seq.addObject(b);
  seq.frame(0);
  return seq.frame(1, outliers);
}

TEST(MotionSegmenter, StaticAndTwoObjects) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const test::SynthFrame sf = threeMotions(seed, 0.1);
    MotionSegmenter seg;
    const SE3 prior = sf.frame.T_world_camera.inverse() * test::makePose(0, Eigen::Vector3d::Zero());
    const SegmentationResult res = seg.segment(sf.frame, test::devRig(), prior);
    int n_static = 0;
    for (int l : sf.gt_label) n_static += l == 0;
    EXPECT_GE(n_static, 250) << "scene too small";
    ASSERT_TRUE(res.has_static);
    EXPECT_EQ(res.clusters.size(), 3u) << "seed " << seed;
    const double err = test::misclassification(sf.gt_label, res.labels);
    EXPECT_LE(err, 0.05) << "seed " << seed << " misclassification " << err;
    // label 0 is the static world
    int agree = 0;
    for (int i : res.clusters[0].features) agree += sf.gt_label[i] == 0;
    EXPECT_GE(agree, 0.95 * res.clusters[0].features.size());
    EXPECT_LT((res.clusters[0].T_cur_prev.matrix() - prior.matrix()).norm(), 0.02);
  }
}

TEST(MotionSegmenter, EgoMotionWithoutPriorIsTheLargestCluster) {
  const test::SynthFrame sf = threeMotions(4, 0.0);
  MotionSegmenter seg;
  TrackedFrame f = sf.frame;
  const SegmentationResult res = seg.segment(f, test::devRig(), std::nullopt);
  ASSERT_TRUE(res.has_static);
  int agree = 0;
  for (int i : res.clusters[0].features) agree += sf.gt_label[i] == 0;
  EXPECT_GE(agree, 0.95 * res.clusters[0].features.size());
}

TEST(MotionSegmenter, FewFeaturesGiveNoClusters) {
  const test::SynthFrame sf = threeMotions(5, 0.0);
  TrackedFrame f = sf.frame;
  f.features.resize(5);
  MotionSegmenter seg;
  const SegmentationResult res = seg.segment(f, test::devRig());
  EXPECT_TRUE(res.clusters.empty());
  EXPECT_EQ(res.labels, std::vector<int>(5, -1));
}

TEST(SegmentationParams, LoadReportsEveryBadKey) {
  const std::string yaml =
      "%YAML:1.0\nSegmentation.lambda: 2\nSegmentation.theta: -1\nSegmentation.max_points: \"x\"\n";
  cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  SegmentationParams p;
  const Status s = p.load(fs.root());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("max_points"), std::string::npos) << s.message();
  SegmentationParams q;
  const std::string good = "%YAML:1.0\nSegmentation.lambda: 2\nSegmentation.theta: 400\n";
  cv::FileStorage fs2(good, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(q.load(fs2.root()).ok());
  EXPECT_EQ(q.lambda, 2);
  EXPECT_EQ(q.theta, 400);
  q.theta = -1;
  q.confirm_frames = 0;
  q.disparity_weight = -1;
  q.motion_prior_rot_deg = -2;
  q.backfill_frames = 61;
  q.backfill_grow_radius_px = -1;
  q.persist_min_turn_deg = -1;
  q.gap_fill_frames = -1;
  q.gap_fill_max_velocity_change_m = -0.1;
  q.report_min_motion_m = -0.01;
  q.report_max_held_frames = 0;
  q.report_min_frames = 0;
  q.coast_frames = -1;
  q.confirm_window_frames = 0;
  q.photometric_sigma_rot_deg = -1;
  q.photometric_sigma_trans_m = -1;
  q.photometric_view_gap = 11;
  q.report_min_motion_px = -1;
  q.coherence_radius_px = -1;
  q.coherence_min_share = 1.5;
  q.reacquire_min_features = 2;
  q.continue_max_gap_s = -1;
  q.continue_min_share = 0;
  const Status c = q.check();
  for (const char* key : {"theta", "confirm_frames", "disparity_weight", "motion_prior_rot_deg", "backfill_frames", "backfill_grow_radius_px",
                          "persist_min_turn_deg", "gap_fill_frames", "gap_fill_max_velocity_change_m",
                          "report_min_motion_m", "report_max_held_frames", "report_min_frames", "coast_frames", "confirm_window_frames",
                          "photometric_sigma_rot_deg", "photometric_sigma_trans_m", "photometric_view_gap",
                          "report_min_motion_px", "coherence_radius_px", "coherence_min_share", "reacquire_min_features",
                          "continue_max_gap_s", "continue_min_share"})
    EXPECT_NE(c.message().find(key), std::string::npos) << key << ": " << c.message();
}

}  // namespace
}  // namespace dymslam

namespace dymslam {
// Multi-frame drift test: points that follow the camera (1 cm per frame relative to it, far
// below the one-frame threshold at 4 m) are flagged after enough frames; static points not.
TEST(MotionSegmenter, DriftTestFlagsSlowPointsOnly) {
  const StereoRig rig = test::devRig();
  SegmentationParams p;
  p.drift_frames = 15;
  p.drift_sigma_px = 0.15;  // disparity noise 0.2 px as simulated
  MotionSegmenter seg(p);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.2);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40; ++i) pts.emplace_back(-1.5 + 0.075 * i, 0.3 * std::sin(i), 4 + 0.05 * i);
  std::vector<char> last;
  for (int f = 0; f < 15; ++f) {
    TrackedFrame fr;
    fr.index = f;
    fr.state = f == 0 ? TrackingState::kInit : TrackingState::kOk;
    fr.T_world_camera.translation() = Eigen::Vector3d(0, 0, 0.04 * f);
    for (int i = 0; i < 40; ++i) {
      Eigen::Vector3d pw = pts[i];
      if (i < 10) pw.z() += 0.05 * f;  // follows the camera, 1 cm per frame faster
      Feature ft;
      ft.track_id = i;
      const Eigen::Vector3d pc = fr.T_world_camera.inverse() * pw;
      // noisy stereo: disparity noise -> depth noise
      const double d = rig.bf() / pc.z() + noise(rng);
      const double z = rig.bf() / d;
      ft.p_cur = Eigen::Vector3d(pc.x() / pc.z() * z, pc.y() / pc.z() * z, z);
      ft.depth = static_cast<float>(z);
      fr.features.push_back(ft);
    }
    last = seg.updateDrift(fr, rig);
  }
  int moving = 0, static_flagged = 0;
  for (int i = 0; i < 40; ++i) (i < 10 ? moving : static_flagged) += last[i];
  EXPECT_GE(moving, 9);
  EXPECT_EQ(static_flagged, 0);
}
}  // namespace dymslam
