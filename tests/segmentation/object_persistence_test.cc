// Object matching (projection search, descriptor relocalisation, model alignment), the
// per-object window BA, slow objects found by the long-baseline pass, and objects kept
// by their stored points when the motion clusters stop - all on synthetic data with
// known answers.
#include <cmath>
#include <random>
#include <set>
#include <map>
#include <algorithm>

#include <gtest/gtest.h>

#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_ba.h"
#include "dymslam/segmentation/object_matching.h"
#include "dymslam/segmentation/object_tracker.h"
#include "synthetic_motion.h"

namespace dymslam {
namespace {

std::array<std::uint8_t, 32> randomDescriptor(std::mt19937& rng) {
  std::array<std::uint8_t, 32> d{};
  for (auto& b : d) b = static_cast<std::uint8_t>(rng() & 0xff);
  return d;
}

ObjectBaOptions plainOptions() {
  ObjectBaOptions o;
  o.max_iterations = 10;
  return o;
}

ObjectBaOptions tightOptions() {  // a divergence limit no solve can meet
  ObjectBaOptions o = plainOptions();
  o.max_shift_m = o.max_turn_rad = 1e-9;
  return o;
}

double rotationDeg(const SE3& a, const SE3& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle() * 180.0 / M_PI;
}

// An object of n points (box of `size` m) with descriptors, and a frame that sees it with
// pose T_co (exact stereo pixels plus noise) and `n_distract` features elsewhere.
struct MatchScene {
  ObjectPoints points;
  TrackedFrame frame;
  std::vector<long> key_of_feature;  // -1 for distractors
};

MatchScene makeScene(const SE3& T_co, int n, double size, int n_distract, double noise_px, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-size / 2, size / 2);
  std::normal_distribution<double> noise(0, noise_px);
  const StereoRig rig = test::devRig();
  MatchScene s;
  cv::Mat desc(0, 32, CV_8U);
  auto addFeature = [&](const Eigen::Vector3d& pc, const std::array<std::uint8_t, 32>& d, long key) {
    if (pc.z() < 0.5) return;
    Feature f;
    const double ul = rig.fx * pc.x() / pc.z() + rig.cx + noise(rng), v = rig.fy * pc.y() / pc.z() + rig.cy + noise(rng);
    const double ur = ul - rig.bf() / pc.z() + noise(rng);
    if (ul < 0 || v < 0 || ul >= rig.width || v >= rig.height) return;
    f.kp.pt = cv::Point2f(static_cast<float>(ul), static_cast<float>(v));
    f.u_right = static_cast<float>(ur);
    const double z = rig.bf() / (ul - ur);
    f.depth = static_cast<float>(z);
    f.p_cur = Eigen::Vector3d((ul - rig.cx) * z / rig.fx, (v - rig.cy) * z / rig.fy, z);
    f.track_id = 5000 + static_cast<long>(s.frame.features.size());  // tracks unknown to the object
    s.frame.features.push_back(f);
    desc.push_back(cv::Mat(1, 32, CV_8U, const_cast<std::uint8_t*>(d.data())).clone());
    s.key_of_feature.push_back(key);
  };
  for (int i = 0; i < n; ++i) {
    ObjectPoint p;
    p.p_obj = Eigen::Vector3d(u(rng), u(rng), u(rng));
    p.desc = randomDescriptor(rng);
    p.has_desc = true;
    p.n = 3;
    s.points.emplace(100 + i, p);
    addFeature(T_co * p.p_obj, p.desc, 100 + i);
  }
  std::uniform_real_distribution<double> ux(-3, 3), uz(3, 12);
  for (int i = 0; i < n_distract; ++i) addFeature(Eigen::Vector3d(ux(rng), ux(rng) * 0.4, uz(rng)), randomDescriptor(rng), -1);
  s.frame.descriptors = desc;
  s.frame.index = 10;
  return s;
}

TEST(ObjectMatching, ProjectionFindsTheStoredPointsOnly) {
  const SE3 T_co = test::makePose(0.2, Eigen::Vector3d(0.3, 0.1, 4.0));
  MatchScene s = makeScene(T_co, 40, 0.6, 200, 0.3, 7);
  // The prediction is off by 2 cm and 0.5 deg: the search radius covers it.
  SE3 T_pred = T_co;
  T_pred.translation() += Eigen::Vector3d(0.02, -0.01, 0.02);
  T_pred.linear() = Eigen::AngleAxisd(0.009, Eigen::Vector3d::UnitY()).toRotationMatrix() * T_co.linear();
  std::vector<char> claimed(s.frame.features.size(), 0);
  const std::vector<ObjectPointMatch> m = matchByProjection(s.points, T_pred, s.frame, test::devRig(), claimed, 8, 40, 0.8, 30);
  int right = 0, wrong = 0;
  for (const ObjectPointMatch& mm : m) (s.key_of_feature[mm.feature] == mm.key ? right : wrong) += 1;
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(right, 36) << "of 40";
  // Claimed features (another object's) are not matched.
  for (const ObjectPointMatch& mm : m) claimed[mm.feature] = 1;
  EXPECT_TRUE(matchByProjection(s.points, T_pred, s.frame, test::devRig(), claimed, 8, 40, 0.8, 30).empty());
  // Points not seen for longer than max_age are not searched.
  for (auto& [k, p] : s.points) p.last_seen = 0;
  std::fill(claimed.begin(), claimed.end(), 0);
  EXPECT_TRUE(matchByProjection(s.points, T_pred, s.frame, test::devRig(), claimed, 8, 40, 0.8, 5).empty());
}

TEST(ObjectMatching, RelocaliseRecoversThePoseAmongOutliers) {
  const SE3 T_co = test::makePose(-0.6, Eigen::Vector3d(-0.4, 0.2, 3.0));
  MatchScene s = makeScene(T_co, 30, 0.5, 20, 0.3, 11);
  std::vector<int> all(s.frame.features.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  SE3 T;
  std::vector<ObjectPointMatch> inl;
  ASSERT_TRUE(relocaliseObject(s.points, s.frame, all, test::devRig(), 50, 0.9, 3.0, 10, 3, &T, &inl));
  EXPECT_LT((T.translation() - T_co.translation()).norm(), 0.02);
  EXPECT_LT(rotationDeg(T, T_co), 1.0);
  for (const ObjectPointMatch& mm : inl) EXPECT_EQ(s.key_of_feature[mm.feature], mm.key);
  EXPECT_GE(inl.size(), 25u);
  // Only distractors: nothing to recognise.
  std::vector<int> distractors;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (s.key_of_feature[i] < 0) distractors.push_back(static_cast<int>(i));
  EXPECT_FALSE(relocaliseObject(s.points, s.frame, distractors, test::devRig(), 50, 0.9, 3.0, 10, 3, &T, &inl));
}

TEST(ObjectMatching, RelocaliseMatchesEachStoredPointOnce) {
  // Every object feature appears twice (a second detection of the same corner, one pixel
  // off): the relocalisation must not hand one stored point to two features (the caller
  // moves each inlier's point onto the feature's track).
  const SE3 T_co = test::makePose(0.3, Eigen::Vector3d(0.2, 0.0, 3.0));
  MatchScene s = makeScene(T_co, 12, 0.5, 10, 0.2, 17);
  const std::size_t n0 = s.frame.features.size();
  cv::Mat desc = s.frame.descriptors.clone();
  for (std::size_t i = 0; i < n0; ++i) {
    if (s.key_of_feature[i] < 0) continue;
    Feature f = s.frame.features[i];
    f.kp.pt.x += 1.0f;
    f.u_right += 1.0f;
    f.track_id += 1000;
    s.frame.features.push_back(f);
    s.key_of_feature.push_back(s.key_of_feature[i]);
    desc.push_back(s.frame.descriptors.row(static_cast<int>(i)).clone());
  }
  s.frame.descriptors = desc;
  std::vector<int> all(s.frame.features.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  SE3 T;
  std::vector<ObjectPointMatch> inl;
  ASSERT_TRUE(relocaliseObject(s.points, s.frame, all, test::devRig(), 50, 0.9, 4.0, 5, 3, &T, &inl));
  std::set<long> keys;
  for (const ObjectPointMatch& mm : inl) {
    EXPECT_TRUE(keys.insert(mm.key).second) << "stored point " << mm.key << " matched twice";
    EXPECT_EQ(s.key_of_feature[mm.feature], mm.key);
  }
  EXPECT_GE(inl.size(), 10u);
  EXPECT_LT((T.translation() - T_co.translation()).norm(), 0.03);
}

TEST(ObjectMatching, ClusterVelocityToleratesDepthNoiseAlongTheRayOnly) {
  const StereoRig rig = test::devRig();  // bf = 42 px m
  const Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d v_obj(0.07, 0.0, -0.03);
  // 13 features at 3.4 m, one frame: depth noise of the centroid's velocity ~ 3.2 cm.
  // 9 cm off along the ray agrees (tolerance 0.5 * 9 cm + 3 cm + 3 sigma), as it does not
  // without the depth term; the same 9 cm across the ray does not.
  EXPECT_TRUE(clusterVelocityAgrees(Eigen::Vector3d(0.07, 0.0, 0.06), v_obj, ray, 3.4, 13, 1, rig, 0.5, 0.03));
  EXPECT_FALSE(clusterVelocityAgrees(Eigen::Vector3d(0.07, 0.0, 0.06), v_obj, ray, 3.4, 13, 1, rig, 0.5, 0.03, 0.0));
  EXPECT_FALSE(clusterVelocityAgrees(Eigen::Vector3d(0.07, 0.09, -0.03), v_obj, ray, 3.4, 13, 1, rig, 0.5, 0.03));
  // Near (1 m) and over 6 frames the depth term is small: 9 cm along the ray is too much.
  EXPECT_FALSE(clusterVelocityAgrees(Eigen::Vector3d(0.07, 0.0, 0.06), v_obj, ray, 1.0, 13, 6, rig, 0.5, 0.03));
  // A still object and a moving cluster disagree; equal velocities agree.
  EXPECT_FALSE(clusterVelocityAgrees(Eigen::Vector3d(0.08, 0, 0), Eigen::Vector3d::Zero(), ray, 3.0, 10, 1, rig, 0.5, 0.03));
  EXPECT_TRUE(clusterVelocityAgrees(v_obj, v_obj, ray, 5.0, 3, 1, rig, 0.5, 0.03));
}

TEST(ObjectMatching, DescriptorShareTellsTheObjectFromAnother) {
  const SE3 T_co = test::makePose(0.1, Eigen::Vector3d(0.0, 0.1, 3.0));
  MatchScene s = makeScene(T_co, 30, 0.5, 30, 0.3, 13);
  std::vector<int> own, other;
  for (std::size_t i = 0; i < s.key_of_feature.size(); ++i) (s.key_of_feature[i] >= 0 ? own : other).push_back(static_cast<int>(i));
  EXPECT_GT(descriptorShare(s.points, s.frame, own, 50, 0.9), 0.9);
  EXPECT_LT(descriptorShare(s.points, s.frame, other, 50, 0.9), 0.1);
  EXPECT_LT(descriptorShare(ObjectPoints{}, s.frame, own, 50, 0.9), 0.0) << "nothing to compare";
}

TEST(ObjectMatching, AlignToModelFindsTheShift) {
  const SE3 T_co = test::makePose(0.3, Eigen::Vector3d(0.2, 0.0, 4.0));
  MatchScene s = makeScene(T_co, 300, 0.6, 0, 0.0, 5);
  // The frame sees a part of the object, displaced by a known shift in the camera frame.
  const Eigen::Vector3d shift(0.23, -0.12, 0.31);
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < s.frame.features.size() && pts.size() < 60; i += 3) pts.push_back(s.frame.features[i].p_cur - shift);
  Eigen::Vector3d found;
  const int hits = alignToModel(s.points, T_co, pts, 1.0, 0.05, &found);
  EXPECT_GE(hits, 20);  // sparse model points: a third of the points land in an occupied voxel
  EXPECT_LT((found - shift).norm(), 0.04) << found.transpose();
}

TEST(ObjectBa, WindowAdjustmentReducesPoseAndPointErrors) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::normal_distribution<double> px(0, 0.3), dt(0, 0.03), da(0, 0.015);
  const StereoRig rig = test::devRig();
  std::vector<Eigen::Vector3d> truth;
  ObjectPoints pts;
  for (int i = 0; i < 40; ++i) {
    truth.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    ObjectPoint p;
    p.p_obj = truth.back() + Eigen::Vector3d(dt(rng), dt(rng), 3 * dt(rng));  // depth-like noise
    pts.emplace(i, p);
  }
  std::deque<ObjectWindowFrame> window;
  std::vector<SE3> T_true;
  double err_before = 0;
  for (int k = 0; k < 8; ++k) {
    // camera relative to the object: the object turns 2 deg and moves 4 cm per frame
    const SE3 T_co = test::makePose(0.035 * k, Eigen::Vector3d(0.04 * k, 0, 4.0 + 0.02 * k));
    T_true.push_back(T_co.inverse());
    ObjectWindowFrame f;
    f.index = static_cast<std::uint64_t>(k);
    SE3 noisy = T_co.inverse();
    if (k > 0) {
      noisy.translation() += Eigen::Vector3d(dt(rng), dt(rng), dt(rng));
      noisy.linear() = Eigen::AngleAxisd(da(rng), Eigen::Vector3d::UnitY()).toRotationMatrix() * noisy.linear();
    }
    f.T_object_camera = noisy;
    // error measure: where the object is in the camera (what the tracker reports)
    err_before += (noisy.inverse().translation() - T_co.translation()).norm();
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d pc = T_co * truth[i];
      const double ul = rig.fx * pc.x() / pc.z() + rig.cx + px(rng), v = rig.fy * pc.y() / pc.z() + rig.cy + px(rng);
      f.obs.emplace_back(i, Eigen::Vector3d(ul, v, ul - rig.bf() / pc.z() + px(rng)));
    }
    window.push_back(f);
  }
  {  // a limit no solve can meet: rejected, nothing changed
    std::deque<ObjectWindowFrame> w = window;
    ObjectPoints p = pts;
    const ObjectBaStats r = adjustObjectWindow(rig, &w, &p, tightOptions());
    EXPECT_TRUE(r.ran && r.rejected);
    EXPECT_TRUE(w.back().T_object_camera.isApprox(window.back().T_object_camera));
    EXPECT_EQ(p.at(5).p_obj, pts.at(5).p_obj);
  }
  const ObjectBaStats st = adjustObjectWindow(rig, &window, &pts, plainOptions());
  ASSERT_TRUE(st.ran);
  EXPECT_EQ(st.frames, 8);
  double err_after = 0;
  for (int k = 0; k < 8; ++k)
    err_after += (window[k].T_object_camera.inverse().translation() - T_true[k].inverse().translation()).norm();
  EXPECT_LT(err_after, 0.5 * err_before) << "before " << err_before << " after " << err_after;
  EXPECT_LT((window[0].T_object_camera.translation() - T_true[0].translation()).norm(), 1e-9) << "oldest frame fixed";
  double pe = 0;
  for (int i = 0; i < 40; ++i) pe += (pts.at(i).p_obj - truth[i]).norm();
  EXPECT_LT(pe / 40, 0.03);
  // Renaming a key follows the point in every window frame.
  renameWindowKey(&window, 3, 77);
  for (const auto& f : window)
    for (const auto& [key, uvr] : f.obs) EXPECT_NE(key, 3);
}

// A slow object: less image motion per frame than the inlier threshold, clearly more over
// the long baseline.
test::SynthObject slowObject(test::SyntheticSequence& seq) {
  test::SynthObject a;
  a.id = 1;
  a.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.8);
  a.T_wo0 = test::makePose(0, Eigen::Vector3d(0.8, 0.2, 5));
  a.velocity = Eigen::Vector3d(-0.025, 0, 0.08);  // about 1.7 px per frame relative to the static world
  return a;
}

TEST(MotionSegmenter, LongBaselinePassFindsASlowObject) {
  for (int long_frames : {0, 6}) {
    test::SyntheticSequence seq(21, 0.3);
    seq.addStatic(400);
    const test::SynthObject a = slowObject(seq);
    seq.addObject(a);
    SegmentationParams p;
    p.long_baseline_frames = long_frames;
    MotionSegmenter seg(p);
    int frames_found = 0, static_in_object = 0, object_features = 0;
    for (int f = 0; f < 20; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      const SegmentationResult r = seg.segment(sf.frame, test::devRig());
      bool found = false;
      for (const MotionCluster& c : r.clusters) {
        if (c.label == 0) continue;
        found = true;
        EXPECT_EQ(c.baseline_frames, long_frames > 0 ? long_frames : 1);
        for (int i : c.features) (sf.gt_label[i] == 1 ? object_features : static_in_object) += 1;
      }
      frames_found += found;
    }
    if (long_frames == 0) {
      EXPECT_LE(frames_found, 2) << "one-frame motion alone should not separate this object";
    } else {
      EXPECT_GE(frames_found, 12) << "of the 14 frames with a 6-frame baseline";
      EXPECT_LE(static_in_object, object_features / 20);
    }
  }
}

// The mid pass (3 frames back) is for slow objects: a motion the frame-to-frame pass could
// have told from the static world (> its inlier threshold per frame) is not taken from it.
TEST(MotionSegmenter, MidPassTakesSlowObjectsOnly) {
  test::SyntheticSequence seq(23, 0.3);
  seq.addStatic(400);
  seq.addObject(slowObject(seq));
  test::SynthObject fast = test::drivingBox(seq.rng(), 2, 60);  // about 7 px per frame
  fast.T_wo0 = test::makePose(0, Eigen::Vector3d(-1.0, 0.2, 5));
  seq.addObject(fast);
  SegmentationParams p;
  p.long_baseline_frames = 0;
  p.mid_baseline_frames = 3;
  MotionSegmenter seg(p);
  int slow_found = 0, fast_found = 0;
  for (int f = 0; f < 20; ++f) {
    test::SynthFrame sf = seq.frame(f);
    // the fast object's features have no match in the frame before (so the frame-to-frame
    // pass cannot see them), only their tracks
    for (std::size_t i = 0; i < sf.frame.features.size(); ++i)
      if (sf.gt_label[i] == 2) sf.frame.features[i].has_prev = sf.frame.features[i].prev_has_depth = false;
    const SegmentationResult r = seg.segment(sf.frame, test::devRig());
    bool slow = false, quick = false;
    for (const MotionCluster& c : r.clusters) {
      if (c.label == 0) continue;
      int on_slow = 0, on_fast = 0;
      for (int i : c.features) (sf.gt_label[i] == 1 ? on_slow : on_fast) += sf.gt_label[i] > 0;
      slow = slow || on_slow > on_fast;
      quick = quick || on_fast > on_slow;
    }
    slow_found += slow;
    fast_found += quick;
  }
  EXPECT_GE(slow_found, 12) << "of the 17 frames with a 3-frame baseline";
  EXPECT_EQ(fast_found, 0);
}

TEST(ObjectTracker, ObjectIsKeptByItsStoredPointsWhenClustersStop) {
  test::SyntheticSequence seq(5, 0.3);
  seq.with_descriptors = true;
  seq.addStatic(400);
  test::SynthObject a = test::drivingBox(seq.rng(), 1, 60);
  seq.addObject(a);
  MotionSegmenter seg;
  ObjectTracker tracker;
  const StereoRig rig = test::devRig();
  int id = -1, kept = 0, persisted = 0;
  std::vector<std::pair<SE3, SE3>> poses;
  for (int f = 0; f < 30; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    SegmentationResult r = seg.segment(sf.frame, rig);
    if (f >= 12) {  // from here on segmentation finds no motion cluster (as for a stopped object)
      for (std::size_t c = 1; c < r.clusters.size(); ++c)
        for (int i : r.clusters[c].features) r.labels[i] = 0;
      r.clusters.resize(std::min<std::size_t>(r.clusters.size(), 1));
    }
    const ObjectFrameResult o = tracker.update(sf.frame, r, rig);
    for (const ObjectObservation& ob : o.objects) {
      int on_object = 0;
      for (int i : ob.features) on_object += sf.gt_label[i] == 1;
      EXPECT_GE(on_object, 0.9 * ob.features.size()) << "frame " << f;
      if (f < 12) {
        id = ob.id;
        continue;
      }
      EXPECT_EQ(ob.id, id);
      ++kept;
      persisted += ob.persisted;
      poses.push_back({a.pose(f), ob.T_world_object});
    }
  }
  ASSERT_GE(id, 1);
  EXPECT_GE(kept, 17) << "of the 18 frames without clusters";
  EXPECT_EQ(persisted, kept);
  // Its pose keeps following the object: a constant offset to the ground truth.
  ASSERT_GE(poses.size(), 5u);
  const SE3 X = poses.front().first.inverse() * poses.front().second;
  for (const auto& [gt, est] : poses) EXPECT_LT(((gt * X).translation() - est.translation()).norm(), 0.15);
}

TEST(ObjectTracker, AnotherObjectWhereALostOneWasExpectedGetsItsOwnId) {
  for (bool with_gate : {false, true}) {
    test::SyntheticSequence seq(8, 0.3);
    seq.with_descriptors = true;
    seq.addStatic(400);
    test::SynthObject a;  // seen in frames 0-9, then gone
    a.id = 1;
    a.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.7);
    a.T_wo0 = test::makePose(0, Eigen::Vector3d(0.5, 0.3, 5));
    a.velocity = Eigen::Vector3d(-0.1, 0, 0.08);
    a.last_frame = 9;
    test::SynthObject b = a;  // another object (other descriptors) where a would be at frame 16
    b.id = 2;
    b.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.7);
    b.T_wo0 = test::makePose(0, Eigen::Vector3d(-1.0, 0.3, 6.3) - 16 * a.velocity);  // a would be at (-1.1, 0.3, 6.28)
    b.first_frame = 16;
    b.last_frame = 1000;
    seq.addObject(a);
    seq.addObject(b);
    SegmentationParams p;
    if (!with_gate) p.reacquire_min_descriptor_share = 0;
    // (the descriptor gate alone: continuation would hand the id over too, since b fills the
    // space a is predicted in and moves as it would; see object_continuation_test.cc)
    p.continue_max_gap_s = 0;
    MotionSegmenter seg(p);
    ObjectTracker tracker(p);
    std::map<int, std::set<int>> ids;  // gt -> est ids
    for (int f = 0; f < 26; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      const ObjectFrameResult r = tracker.update(sf.frame, seg.segment(sf.frame, test::devRig()), test::devRig());
      for (const ObjectObservation& o : r.objects) {
        std::map<int, int> c;
        for (int i : o.features) ++c[sf.gt_label[i]];
        const int gt = std::max_element(c.begin(), c.end(), [](auto& x, auto& y) { return x.second < y.second; })->first;
        if (gt > 0) ids[gt].insert(o.id);
      }
    }
    ASSERT_TRUE(ids.count(1) && ids.count(2));
    const bool shared = ids[2].count(*ids[1].begin()) > 0;
    if (with_gate) EXPECT_FALSE(shared) << "object 2 took the lost object's id";
    else EXPECT_TRUE(shared) << "without the descriptor gate nearness alone hands the id over (the case the gate is for)";
  }
}

}  // namespace
}  // namespace dymslam
