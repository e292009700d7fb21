// Object reporting rules over synthetic sequences: an object is reported once it has moved,
// its poses span enough frames, it has been seen often enough, and it is not a patch of a
// static surface.
#include <algorithm>
#include <optional>
#include <set>

#include <gtest/gtest.h>

#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_tracker.h"
#include "object_tracker_util.h"
#include "synthetic_motion.h"

namespace dymslam {
namespace {

using namespace ottest;

// A region that moves against the static world from frame to frame but goes nowhere (here
// a jitter of +-2 cm: 4.7 px per frame at 3 m; on real images reflections or a repeated
// texture do this) is not reported; a moving object is, with the poses held back.
TEST(ObjectTracker, ObjectIsReportedOnlyOnceItHasMoved) {
  struct Run {
    std::map<int, int> frames_of_gt;  // gt id -> frames reported (held-back poses included)
    int jitter_clusters = 0;          // frames where the jittering region was a motion cluster
    int jitter_labelled = 0;          // its features given an object id in the output
    int unlabelled_object_features = 0;
  };
  auto run = [](const SegmentationParams& p) {
    test::SyntheticSequence seq(31, 0.3);
    seq.addStatic(500);
    test::SynthObject still;
    still.id = 1;
    still.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.5);
    still.T_wo0 = test::makePose(0, Eigen::Vector3d(1.2, -0.3, 2.5));
    still.jitter_m = 0.015;
    seq.addObject(still);
    seq.addObject(test::drivingBox(seq.rng(), 2, 60));
    MotionSegmenter seg(p);
    ObjectTracker tracker(p);
    const StereoRig rig = test::devRig();
    Run out;
    for (int f = 0; f < 20; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      const SegmentationResult s = seg.segment(sf.frame, rig);
      for (const MotionCluster& c : s.clusters)
        if (c.label > 0 && std::count_if(c.features.begin(), c.features.end(), [&](int i) { return sf.gt_label[i] == 1; }) >= 10) {
          ++out.jitter_clusters;
          break;
        }
      const ObjectFrameResult r = tracker.update(sf.frame, s, rig);
      for (const ObjectObservation& o : r.objects) {
        std::map<int, int> c;
        for (int i : o.features) ++c[sf.gt_label[i]];
        const int gt = std::max_element(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
        out.frames_of_gt[gt] += 1 + static_cast<int>(o.earlier.size());
        for (int i : o.features) out.unlabelled_object_features += r.feature_labels[i] != o.id;
      }
      for (std::size_t i = 0; i < sf.gt_label.size(); ++i) out.jitter_labelled += sf.gt_label[i] == 1 && r.feature_labels[i] > 0;
    }
    return out;
  };
  SegmentationParams sp = synthParams();
  const Run with = run(sp);
  EXPECT_GE(with.jitter_clusters, 10) << "the jitter must be segmented as a motion for the test to mean anything";
  EXPECT_EQ(with.frames_of_gt.count(1), 0u) << "the jittering region was reported as an object";
  EXPECT_EQ(with.jitter_labelled, 0);
  ASSERT_TRUE(with.frames_of_gt.count(2));
  EXPECT_GE(with.frames_of_gt.at(2), 17) << "the moving object's frames, held-back ones included";
  EXPECT_EQ(with.unlabelled_object_features, 0);
  // Without the rule the jittering region is an object.
  sp.report_min_motion_m = 0;
  const Run without = run(sp);
  EXPECT_GT(without.frames_of_gt.count(1) ? without.frames_of_gt.at(1) : 0, 5);
}

// An object is reported once its poses (those found back in the frames before included)
// span report_min_frames: a region whose tracks briefly fit a motion of their own has a pose
// in a few frames only. The poses held back come with it.
TEST(ObjectTracker, ObjectIsReportedOnceItsPosesSpanEnoughFrames) {
  auto first_report = [](int min_frames) {
    test::SyntheticSequence seq(52, 0.3);
    addStaticAndBox(&seq, 4);
    SegmentationParams sp = synthParams();
    sp.report_min_frames = min_frames;
    return firstReport(seq, sp, 20).value_or(std::make_pair(-1, ObjectObservation{}));
  };
  const auto [f1, o1] = first_report(1);
  const auto [f8, o8] = first_report(8);
  ASSERT_GE(f1, 0);
  ASSERT_GE(f8, 0);
  ASSERT_FALSE(o8.earlier.empty());
  EXPECT_LT(f1 + 1, static_cast<int>(o1.earlier.front().first) + 8) << "confirmed before its poses span 8 frames";
  EXPECT_EQ(f8 + 1, static_cast<int>(o8.earlier.front().first) + 8) << "reported when they do";
  EXPECT_EQ(o8.earlier.back().first + 1, static_cast<std::uint64_t>(f8)) << "with every pose before";
  EXPECT_GT(f8, f1);
}

// A patch of texture sliding along the floor 3.5 m ahead (5 cm per frame; a lit pattern that drifts with
// the view) fits a motion of its own, but lies on the plane of the static floor around it: it is
// not reported. A box driving on that floor is. Without the rule the patch is an object.
TEST(ObjectTracker, PatchSlidingOnAStaticSurfaceIsNotAnObject) {
  auto reported = [](double share) {
    test::SyntheticSequence seq(55, 0.05);  // little noise: depth within a cm at 3-4 m
    const test::SynthObject patch = addFloorWithSlidingPatch(&seq);
    const test::SynthObject box = test::drivingBox(seq.rng(), 2, 80);
    seq.addObject(box);
    SegmentationParams sp = synthParams();
    sp.report_surface_share = share;
    const SeqRun run = runSequence(seq, {patch, box}, 20, sp);
    std::set<int> gts;
    for (const auto& [gt, ids] : run.votes) gts.insert(gt);
    return gts;
  };
  const std::set<int> with = reported(0.6);
  EXPECT_EQ(with.count(1), 0u) << "the sliding patch was reported";
  EXPECT_EQ(with.count(2), 1u) << "the box on the floor was not";
  EXPECT_EQ(reported(0).count(1), 1u) << "without the rule the patch is an object (the test means nothing otherwise)";
}

// A static patch 7 m away that the segmentation keeps calling a motion of its own (here its
// features are handed to the tracker as a cluster every frame, with the ego-motion: a bad
// track set or a long-baseline pass does this on real images). Its pose follows its stereo
// noise, which at 7 m (0.3 px: 35 cm per point) moves it by centimetres along the ray, and its
// points "move" more than report_min_motion_m in the world; in the image they stay within a
// pixel: it is not reported. Without the image-space test it is.
TEST(ObjectTracker, FarStaticPatchIsNotReportedForItsDepthNoise) {
  auto reported_frames = [](double min_px) {
    test::SyntheticSequence seq(61, 0.5);
    seq.addStatic(500);
    test::SynthObject patch;  // does not move: gt label 1 only marks its features
    patch.id = 1;
    patch.points = test::SyntheticSequence::boxPoints(seq.rng(), 30, 1.0);
    patch.T_wo0 = test::makePose(0, Eigen::Vector3d(0.5, -0.2, 9.0));
    seq.addObject(patch);
    SegmentationParams sp = synthParams();
    sp.report_min_motion_px = min_px;
    sp.report_max_held_frames = 40;  // (it is tested in every frame of the run)
    sp.persist_min_features = 0;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    int frames = 0;
    for (int f = 0; f < 30; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      SegmentationResult s = seg.segment(sf.frame, rig);
      if (!s.has_static) continue;
      MotionCluster c;
      c.label = static_cast<int>(s.clusters.size());
      c.T_cur_prev = s.clusters[0].T_cur_prev;
      for (std::size_t i = 0; i < sf.gt_label.size(); ++i)
        if (sf.gt_label[i] == 1 && sf.frame.features[i].has_prev) c.features.push_back(static_cast<int>(i));
      for (MotionCluster& m : s.clusters)
        m.features.erase(std::remove_if(m.features.begin(), m.features.end(), [&](int i) { return sf.gt_label[i] == 1; }),
                         m.features.end());
      for (int i : c.features) s.labels[i] = c.label;
      s.clusters.push_back(std::move(c));
      const ObjectFrameResult r = tracker.update(sf.frame, s, rig);
      frames += static_cast<int>(r.objects.size());
    }
    return frames;
  };
  EXPECT_EQ(reported_frames(3.0), 0) << "the far static patch was reported";
  EXPECT_GT(reported_frames(0.0), 5) << "without the image-space test it must be (else the test means nothing)";
}

// The sliding patch again, but only 5 of its features have depth for the object tracker (the
// segmentation had them all): too few to tell whether they lie on the surface, so it is not
// reported (it waits for a frame with more, and is a static region in the end).
TEST(ObjectTracker, ObjectWithTooFewPointsToTestTheSurfaceWaits) {
  test::SyntheticSequence seq(55, 0.05);
  addFloorWithSlidingPatch(&seq);
  SegmentationParams sp = synthParams();
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  int reported_patch = 0;
  for (int f = 0; f < 30; ++f) {
    test::SynthFrame sf = seq.frame(f);
    const SegmentationResult s = seg.segment(sf.frame, rig);
    {
      int kept = 0;
      for (std::size_t i = 0; i < sf.frame.features.size(); ++i)
        if (sf.gt_label[i] == 1 && ++kept > 5) sf.frame.features[i].depth = -1;
    }
    for (const ObjectObservation& o : tracker.update(sf.frame, s, rig).objects) {
      int on_patch = 0;
      for (int i : o.features) on_patch += sf.gt_label[i] == 1;
      reported_patch += 2 * on_patch > static_cast<int>(o.features.size());
    }
  }
  EXPECT_EQ(reported_patch, 0) << "the patch was reported in frames where its surface could not be tested";
}

// A moving box whose motion clusters show up in two frames only (8 and 9, a burst; the
// segmenter's other clusters of it are dropped) and which is gone from frame 10: it is
// confirmed, its poses are found back to frame 0, but it is never seen a third time, so it is
// not reported (report_min_seen_frames 3). Seen from then on, it is, with every pose before.
TEST(ObjectTracker, ObjectSeenInTooFewFramesIsNotReported) {
  auto run = [](int last_frame, int min_seen) {
    test::SyntheticSequence seq(53, 0.3);
    seq.addStatic(500);
    test::SynthObject a = test::drivingBox(seq.rng(), 1, 80);
    a.last_frame = last_frame;
    seq.addObject(a);
    SegmentationParams sp = synthParams();
    sp.report_min_seen_frames = min_seen;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::optional<std::pair<int, ObjectObservation>> first;
    for (int f = 0; f < 16; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      SegmentationResult s = seg.segment(sf.frame, rig);
      if (f < 8)  // before the burst, the box's clusters are not found
        for (MotionCluster& c : s.clusters)
          if (c.label > 0) c.features.clear();
      for (const ObjectObservation& o : tracker.update(sf.frame, s, rig).objects)
        if (!first) first = std::make_pair(f, o);
    }
    return first;
  };
  EXPECT_FALSE(run(9, 3).has_value()) << "a burst of two sightings was reported";
  const auto old_rule = run(9, 1);
  ASSERT_TRUE(old_rule.has_value()) << "without the rule the burst is an object (the test means nothing otherwise)";
  const auto seen = run(1 << 30, 3);
  ASSERT_TRUE(seen.has_value());
  EXPECT_GT(seen->first, old_rule->first) << "reported once seen in 3 frames";
  ASSERT_FALSE(seen->second.earlier.empty());
  EXPECT_EQ(seen->second.earlier.back().first + 1, static_cast<std::uint64_t>(seen->first)) << "with the poses held back";
  EXPECT_LE(seen->second.earlier.front().first, 4u) << "and those found back before the confirmation";
}

// A slow box (3 mm per frame) whose motion is found from frame 20 on (clusters given here:
// frame-to-frame it is within the noise), with its poses found back to frame ~0. At its first
// sight it has moved less than report_min_motion_m from its first (back-filled) pose; it is
// reported once it has, a few frames later. The frames it may be held count from its first
// sight (counted from the back-filled first pose, it was a static region at once).
TEST(ObjectTracker, SlowObjectFoundLateIsHeldFromItsFirstSight) {
  test::SyntheticSequence seq(54, 0.3);
  seq.addStatic(500);
  const test::SynthObject a = movingBox(seq.rng(), 1, 80, 0.7, Eigen::Vector3d(0.5, 0.3, 5), Eigen::Vector3d(0.003, 0, 0));
  seq.addObject(a);
  const SegmentationParams sp = synthParams();
  ASSERT_LT(20 * 0.003, sp.report_min_motion_m + 0.015);
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  int first = -1;
  std::uint64_t earliest = 1000;
  for (int f = 0; f < 40 && first < 0; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    SegmentationResult s = seg.segment(sf.frame, rig);
    for (MotionCluster& c : s.clusters)
      c.features.erase(std::remove_if(c.features.begin(), c.features.end(), [&](int i) { return sf.gt_label[i] == 1; }),
                       c.features.end());
    if (f >= 20) {
      MotionCluster c;
      c.label = static_cast<int>(s.clusters.size());
      c.T_cur_prev = seq.camera(f).inverse() * a.pose(f) * a.pose(f - 1).inverse() * seq.camera(f - 1);
      for (std::size_t i = 0; i < sf.gt_label.size(); ++i)
        if (sf.gt_label[i] == 1 && sf.frame.features[i].hasDepth()) {
          c.features.push_back(static_cast<int>(i));
          s.labels[i] = c.label;
        }
      s.clusters.push_back(c);
    }
    for (const ObjectObservation& o : tracker.update(sf.frame, s, rig).objects)
      if (o.first_sight) {
        first = f;
        if (!o.earlier.empty()) earliest = o.earlier.front().first;
      }
  }
  ASSERT_GE(first, 0) << "the slow object was never reported";
  EXPECT_GT(first, 21) << "reported before it moved far enough";
  EXPECT_LE(earliest, 5u) << "without its poses from before its first sight";
}

}  // namespace
}  // namespace dymslam
