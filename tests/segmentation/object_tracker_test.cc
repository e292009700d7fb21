// Object ids over a synthetic sequence (occlusion, a new object) and object poses.
#include <algorithm>
#include <map>
#include <memory>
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

TEST(ObjectTracker, IdsStableThroughOcclusionAndNewObjectGetsNewId) {
  test::SyntheticSequence seq(11, 0.5);
  seq.with_descriptors = true;  // re-identification after the occlusion compares descriptors
  seq.addStatic(500);
  test::SynthObject a = test::drivingBox(seq.rng(), 1, 70);
  test::SynthObject b;
  b.id = 2;
  b.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.6);
  b.T_wo0 = test::makePose(0.3, Eigen::Vector3d(0.8, 0.2, 7));
  b.velocity = Eigen::Vector3d(0.1, 0, 0.08);
  b.hidden_from = 10;  // 5-frame occlusion; its tracks restart afterwards
  b.hidden_to = 14;
  test::SynthObject c;
  c.id = 3;
  c.points = test::SyntheticSequence::boxPoints(seq.rng(), 60, 0.6);
  c.T_wo0 = test::makePose(0, Eigen::Vector3d(3.16, -0.5, 9));
  c.velocity = Eigen::Vector3d(-0.12, 0.0, 0.0);
  c.yaw_rate = -0.03;
  c.first_frame = 18;
  for (const auto& o : {a, b, c}) seq.addObject(o);
  SegmentationParams sp = synthParams();
  sp.report_min_frames = 1;  // the frames counted below start at the confirmation
  sp.report_min_seen_frames = 1;
  const SeqRun run = runSequence(seq, {a, b, c}, 30, sp);

  EXPECT_TRUE(run.static_called_object.empty()) << "static part called an object in " << run.static_called_object.size()
                                                << " frames";
  std::set<int> used;
  for (int gt : {1, 2, 3}) {
    ASSERT_TRUE(run.votes.count(gt)) << "object " << gt << " never found";
    const auto& v = run.votes.at(gt);
    EXPECT_EQ(v.size(), 1u) << "object " << gt << " got " << v.size() << " ids";
    const int id = v.begin()->first;
    EXPECT_GE(id, 1);
    EXPECT_TRUE(used.insert(id).second) << "id " << id << " used twice";
    // Frames with the object found: all but the confirmation delay; object 2's image motion
    // is close to the camera's (< 3 px) in part of the frames after its occlusion, where it
    // counts as static.
    const int expected_frames = gt == 1 ? 27 : gt == 2 ? 10 : 9;
    EXPECT_GE(v.begin()->second, expected_frames) << "object " << gt;
  }
  // ids are assigned in order of appearance: the late object gets the newest id
  EXPECT_EQ(run.votes.at(3).begin()->first, 3);

  // Object poses: T_est(f) = T_gt(f) * X with a constant X.
  for (const auto& [id, pairs] : run.poses) {
    ASSERT_GE(pairs.size(), 5u);
    // least-squares offset (as the evaluation does): R_X = chordal mean of R_gt^T R_est,
    // t_X = mean of R_gt^T (t_est - t_gt)
    Eigen::Matrix3d Rs = Eigen::Matrix3d::Zero();
    Eigen::Vector3d ts = Eigen::Vector3d::Zero();
    for (const auto& [gt, est] : pairs) {
      Rs += gt.linear().transpose() * est.linear();
      ts += gt.linear().transpose() * (est.translation() - gt.translation());
    }
    SE3 X = SE3::Identity();
    X.linear() = nearestRotation(Rs);
    X.translation() = ts / static_cast<double>(pairs.size());
    double se = 0, max_e = 0;
    for (const auto& [gt, est] : pairs) {
      const double e = ((gt * X).translation() - est.translation()).norm();
      se += e * e;
      max_e = std::max(max_e, e);
    }
    const double rmse = std::sqrt(se / pairs.size());
    // 0.5 px noise at 5-9 m: each point's depth sigma is 0.3-0.8 m (bf = 42 px m).
    EXPECT_LT(rmse, 0.15) << "object id " << id;
    std::printf("object id %d: %zu frames, position rmse %.4f m, max %.4f m\n", id, pairs.size(), rmse, max_e);
  }
  // Feedback for tracking: object tracks get their id, static tracks 0.
  int n_obj = 0, n_static = 0;
  for (const auto& [t, l] : run.last_track_labels) (l > 0 ? n_obj : n_static) += 1;
  EXPECT_GT(n_obj, 50);
  EXPECT_GT(n_static, 100);
}

// A new object's poses in the frames before its confirmation come from its tracks' recent
// samples: they continue its trajectory backwards (the same offset to the truth).
TEST(ObjectTracker, NewObjectGetsItsPosesFromBeforeTheConfirmation) {
  test::SyntheticSequence seq(21, 0.5);
  const test::SynthObject a = addStaticAndBox(&seq, 4);
  const SegmentationParams sp = synthParams();
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  bool checked = false;
  for (int f = 0; f < 15 && !checked; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    const ObjectFrameResult r = tracker.update(sf.frame, seg.segment(sf.frame, rig), rig);
    for (const ObjectObservation& o : r.objects) {
      if (!o.first_sight) continue;
      EXPECT_GE(f, 6) << "confirmed after two frames of motion";
      ASSERT_FALSE(o.earlier.empty());
      EXPECT_GE(o.earlier.front().first, 4u) << "not before the object came into view";
      EXPECT_EQ(o.earlier.back().first + 1, static_cast<std::uint64_t>(f));
      const SE3 X = a.pose(f).inverse() * o.T_world_object;  // the estimate's offset on the object
      for (const auto& [idx, T] : o.earlier) {
        EXPECT_LT((T.translation() - (a.pose(static_cast<int>(idx)) * X).translation()).norm(), 0.1) << "frame " << idx;
        EXPECT_LT(Eigen::AngleAxisd(T.linear().transpose() * (a.pose(static_cast<int>(idx)) * X).linear()).angle(), 0.1);
      }
      checked = true;
    }
  }
  EXPECT_TRUE(checked) << "the object was never confirmed";
}

// The object's tracks last 4 frames each: its features of the confirming frame reach back 3
// frames at most. Going back, the tracks that ended before and moved with it join it, so the
// recovered poses reach the frame it came into view.
TEST(ObjectTracker, EarlierPosesReachBackBeyondTheLifeOfTheTracks) {
  for (const double radius : {40.0, 0.0}) {
    test::SyntheticSequence seq(23, 0.5);
    seq.addStatic(500);
    test::SynthObject a = test::drivingBox(seq.rng(), 1, 120);
    a.T_wo0 = test::makePose(0, Eigen::Vector3d(0.3, 0.2, 2.5));  // near: its turn is well observed
    a.velocity = Eigen::Vector3d(-0.05, 0, 0.03);
    a.track_life = 4;
    seq.addObject(a);
    SegmentationParams sp = synthParams();
    sp.confirm_frames = 10;  // confirmed late
    sp.report_min_seen_frames = 1;  // reported at the confirmation: its back-fill is the whole history
    sp.backfill_grow_radius_px = radius;
    const auto report = firstReport(seq, sp, 25);
    ASSERT_TRUE(report) << "the object was never confirmed";
    const ObjectObservation* first = &report->second;
    ASSERT_FALSE(first->earlier.empty());
    const std::uint64_t now = first->earlier.back().first + 1;
    ASSERT_GE(now, 10u);
    if (radius > 0) {
      EXPECT_LE(first->earlier.front().first, 1u) << "back to the start";
    } else {
      EXPECT_GE(first->earlier.front().first + 4, now) << "only as far as this frame's tracks reach";
    }
    const SE3 X = a.pose(static_cast<int>(now)).inverse() * first->T_world_object;  // the estimate's offset
    for (const auto& [idx, T] : first->earlier) {
      const SE3 T_gt = a.pose(static_cast<int>(idx)) * X;
      EXPECT_LT((T.translation() - T_gt.translation()).norm(), 0.05) << "frame " << idx;
      EXPECT_LT(Eigen::AngleAxisd(T.linear().transpose() * T_gt.linear()).angle(), 0.1) << "frame " << idx;
    }
  }
}

// The back-fill goes back while backfill_min_features of the object's points are tracked in
// the frame and fit: with more than the object has, it finds no earlier pose at all.
TEST(ObjectTracker, EarlierPosesNeedEnoughTrackedPoints) {
  auto earliest = [](int min_features) -> std::optional<std::uint64_t> {
    test::SyntheticSequence seq(23, 0.5);
    seq.addStatic(500);
    test::SynthObject a = test::drivingBox(seq.rng(), 1, 60);
    a.T_wo0 = test::makePose(0, Eigen::Vector3d(0.3, 0.2, 2.5));
    a.velocity = Eigen::Vector3d(-0.05, 0, 0.03);
    seq.addObject(a);
    SegmentationParams sp = synthParams();
    sp.confirm_frames = 6;  // confirmed late
    sp.report_min_seen_frames = 1;  // reported at the confirmation, with the back-filled poses only
    sp.report_min_frames = 1;
    sp.report_min_motion_m = 0;
    sp.backfill_min_features = min_features;
    const auto report = firstReport(seq, sp, 20);
    if (!report || report->second.earlier.empty()) return std::nullopt;
    return report->second.earlier.front().first;
  };
  const std::optional<std::uint64_t> dflt = earliest(SegmentationParams().backfill_min_features);
  ASSERT_TRUE(dflt.has_value()) << "no earlier poses with the default";
  EXPECT_LE(*dflt, 1u);
  EXPECT_FALSE(earliest(200).has_value()) << "earlier poses from fewer points than asked for";
}

// A motion cluster of the object with a wrong motion (a few features, some of the
// background): its stored points still give the right pose, near the object's own
// constant-velocity prediction, and that pose is kept (it used to be rejected as a jump
// from the cluster's prediction, which then stood).
TEST(ObjectTracker, WrongClusterMotionDoesNotMoveTheObject) {
  test::SyntheticSequence seq(41, 0.3);
  const test::SynthObject a = addStaticAndBox(&seq);
  const SegmentationParams sp = synthParams();
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  std::optional<SE3> X;  // estimate = truth * X
  double err_at_bad = -1, max_err_after = 0;
  int id = -1, tracked_after = 0;
  const int bad = 12;
  for (int f = 0; f < 18; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    SegmentationResult s = seg.segment(sf.frame, rig);
    if (f == bad)
      for (MotionCluster& c : s.clusters)
        if (c.label > 0) c.T_cur_prev.translation() += Eigen::Vector3d(0.1, 0, -0.4);  // 40 cm off in depth
    const ObjectFrameResult r = tracker.update(sf.frame, s, rig);
    for (const ObjectObservation& o : r.objects) {
      if (id < 0) id = o.id;
      if (o.id != id) continue;
      if (f == bad - 1) X = a.pose(f).inverse() * o.T_world_object;
      if (!X) continue;
      const double e = ((a.pose(f) * *X).translation() - o.T_world_object.translation()).norm();
      if (f == bad) err_at_bad = e;
      if (f > bad) {
        ++tracked_after;
        max_err_after = std::max(max_err_after, e);
      }
    }
  }
  ASSERT_TRUE(X.has_value()) << "the object was not tracked before the bad frame";
  EXPECT_GE(err_at_bad, 0) << "not tracked in the bad frame";
  EXPECT_LT(err_at_bad, 0.1) << "the wrong cluster motion moved the object";
  EXPECT_EQ(tracked_after, 5);
  EXPECT_LT(max_err_after, 0.1);
}

// An object hidden for 8 frames (longer than persistence bridges) that comes back showing
// another side (85 % of its points new: few descriptors match) where its constant velocity puts
// it: it keeps its id, since it is both near its prediction and moving as it did. Demanding the
// usual descriptor share there, it gets a new id.
TEST(ObjectTracker, ObjectBackFromOcclusionWithAnotherSideKeepsItsId) {
  auto ids = [](double close_share) {
    test::SyntheticSequence seq(12, 0.3);
    seq.with_descriptors = true;
    seq.addStatic(500);
    test::SynthObject b = movingBox(seq.rng(), 1, 80, 0.6, Eigen::Vector3d(0.8, 0.2, 6), Eigen::Vector3d(0.1, 0, 0.05), 0.3);
    b.hidden_from = 10;
    b.hidden_to = 17;
    b.renewed_after_hidden = 0.85;
    seq.addObject(b);
    SegmentationParams sp = synthParams();
    sp.reacquire_close_descriptor_share = close_share;
    sp.continue_max_gap_s = 0;  // (the new side would continue it: object_continuation_test.cc)
    const SeqRun run = runSequence(seq, {b}, 28, sp);
    std::set<int> out;
    if (run.votes.count(1))
      for (const auto& [id, n] : run.votes.at(1)) out.insert(id);
    return out;
  };
  EXPECT_EQ(ids(0.1).size(), 1u) << "the object came back under a new id";
  EXPECT_EQ(ids(0.2).size(), 2u) << "with the usual descriptor share it is not recognised (the test means nothing otherwise)";
}

// A new object whose motion is missed in one frame (a slow object's motion is found in
// some frames only) is confirmed by its next sighting when the candidate may wait
// (confirm_window_frames 3), one frame later when sightings must be consecutive.
TEST(ObjectTracker, CandidateWaitsForTheNextSighting) {
  auto first_confirmed = [](int window) {
    test::SyntheticSequence seq(51, 0.3);
    addStaticAndBox(&seq, 4);
    SegmentationParams sp = synthParams();
    sp.confirm_window_frames = window;
    sp.report_min_motion_m = 0;  // report on confirmation
    sp.report_min_frames = 1;
    sp.report_min_seen_frames = 1;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::vector<int> seen;  // frames with a motion cluster of the object
    bool missed = false;
    for (int f = 0; f < 15; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      SegmentationResult s = seg.segment(sf.frame, rig);
      bool has = false;
      for (const MotionCluster& c : s.clusters) has = has || c.label > 0;
      if (has && seen.size() == 1 && !missed) {  // the second sighting is missed
        missed = true;
        s.clusters.erase(std::remove_if(s.clusters.begin(), s.clusters.end(), [](const MotionCluster& c) { return c.label > 0; }),
                         s.clusters.end());
        for (int& l : s.labels) l = std::min(l, 0);
        has = false;
      }
      if (has) seen.push_back(f);
      for (const ObjectObservation& o : tracker.update(sf.frame, s, rig).objects)
        if (o.first_sight) return std::make_pair(f, seen);
    }
    return std::make_pair(-1, seen);
  };
  const auto [waiting, seen_w] = first_confirmed(3);
  const auto [consecutive, seen_c] = first_confirmed(1);
  ASSERT_GE(seen_w.size(), 2u);
  EXPECT_EQ(waiting, seen_w[1]) << "confirmed by the sighting after the missed one";
  ASSERT_GE(seen_c.size(), 3u);
  EXPECT_EQ(consecutive, seen_c[2]) << "two consecutive sightings needed";
}

// An object found again after a short occlusion: the frames it was hidden get poses
// interpolated between its last pose and the new one (it moves steadily: near the truth).
struct Refound {
  bool found = false;
  int frame = 0;
  std::uint64_t last_seen = 0;
  ObjectObservation obs;
};
Refound findAgain(test::SyntheticSequence& seq, const SegmentationParams& sp) {
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  Refound out;
  for (int f = 0; f < 30; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    const ObjectFrameResult r = tracker.update(sf.frame, seg.segment(sf.frame, rig), rig);
    for (const ObjectObservation& o : r.objects) {
      if (!o.reacquired) {
        out.last_seen = static_cast<std::uint64_t>(f);
        continue;
      }
      out = {true, f, out.last_seen, o};
      return out;
    }
  }
  return out;
}

TEST(ObjectTracker, ShortGapIsFilledWhenTheObjectIsFoundAgain) {
  auto make = [](test::SynthObject* b) {
    auto seq = std::make_unique<test::SyntheticSequence>(11, 0.5);
    seq->with_descriptors = true;
    seq->addStatic(500);
    *b = test::drivingBox(seq->rng(), 1, 80);
    b->hidden_from = 10;
    b->hidden_to = 14;
    seq->addObject(*b);
    return seq;
  };
  SegmentationParams sp = synthParams();
  sp.coast_frames = 0;  // (see ObjectIsCoastedThroughTheFirstFramesItIsNotSeen)
  test::SynthObject b;
  auto seq = make(&b);
  const Refound r = findAgain(*seq, sp);
  ASSERT_TRUE(r.found) << "the object was never found again";
  EXPECT_GE(r.frame, 15) << "found again after the occlusion";
  const auto& e = r.obs.earlier;
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e.front().first, r.last_seen + 1) << "the whole gap is filled";
  EXPECT_EQ(e.back().first + 1, static_cast<std::uint64_t>(r.frame));
  for (std::size_t k = 1; k < e.size(); ++k) EXPECT_EQ(e[k].first, e[k - 1].first + 1);
  const SE3 X = b.pose(r.frame).inverse() * r.obs.T_world_object;
  for (const auto& [idx, T] : e)
    EXPECT_LT((T.translation() - (b.pose(static_cast<int>(idx)) * X).translation()).norm(), 0.15) << "frame " << idx;

  // Without the fill no tracks cross the occlusion: the hidden frames stay without poses.
  sp.gap_fill_frames = 0;
  sp.coast_frames = 0;
  auto seq2 = make(&b);
  const Refound r2 = findAgain(*seq2, sp);
  ASSERT_TRUE(r2.found);
  EXPECT_TRUE(r2.obs.earlier.empty() || r2.obs.earlier.front().first > r2.last_seen + 1);
}

// An object hidden from frame 10 to 14: in its first coast_frames (2) hidden frames it keeps
// going at its velocity (predicted, no features); when found again, the frames after those
// get the recovered poses, so no frame has two.
TEST(ObjectTracker, ObjectIsCoastedThroughTheFirstFramesItIsNotSeen) {
  for (const int coast : {2, 0}) {
    test::SyntheticSequence seq(11, 0.5);
    seq.with_descriptors = true;
    seq.addStatic(500);
    test::SynthObject b = test::drivingBox(seq.rng(), 1, 80);
    b.hidden_from = 10;
    b.hidden_to = 14;
    seq.addObject(b);
    SegmentationParams sp = synthParams();
    sp.coast_frames = coast;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::map<std::uint64_t, int> poses;  // frame -> poses output for it
    std::map<std::uint64_t, SE3> predicted;
    std::optional<SE3> X;  // the estimate's offset on the object
    for (int f = 0; f < 25; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      for (const ObjectObservation& o : tracker.update(sf.frame, seg.segment(sf.frame, rig), rig).objects) {
        for (const auto& e : o.earlier) ++poses[e.first];
        ++poses[static_cast<std::uint64_t>(f)];
        if (o.predicted) {
          EXPECT_TRUE(o.features.empty());
          predicted[static_cast<std::uint64_t>(f)] = o.T_world_object;
        } else if (f == 9) {
          X = b.pose(f).inverse() * o.T_world_object;
        }
      }
    }
    for (const auto& [f, n] : poses) EXPECT_EQ(n, 1) << "frame " << f;
    if (coast == 0) {
      EXPECT_TRUE(predicted.empty());
      continue;
    }
    ASSERT_TRUE(X) << "not tracked in frame 9";
    ASSERT_EQ(predicted.size(), 2u);
    EXPECT_EQ(predicted.begin()->first, 10u);
    EXPECT_EQ(predicted.rbegin()->first, 11u);
    for (const auto& [f, T] : predicted)
      EXPECT_LT((T.translation() - (b.pose(static_cast<int>(f)) * *X).translation()).norm(), 0.1) << "frame " << f;
  }
}

// A box driving at `speed` m per frame (id 1; standing from stop_frame on, if >= 0) and,
// 0.8 m to its right, a box turning in place at yaw_rate rad per frame (id 2) that comes into
// view at turning_from, with short tracks (a turning surface: they seldom vote for it). Growth
// is off (not what these tests are about). Returns gt id -> est id -> features over 30 frames.
std::map<int, std::map<int, int>> drivingAndTurningBoxes(std::uint32_t seed, double speed, int stop_frame,
                                                         double yaw_rate, int turning_from) {
  test::SyntheticSequence seq(seed, 0.3);
  seq.addStatic(500);
  test::SynthObject a = movingBox(seq.rng(), 1, 80, 0.6, Eigen::Vector3d(-0.2, 0.2, 5), Eigen::Vector3d(speed, 0, 0));
  a.stop_frame = stop_frame;
  test::SynthObject b = movingBox(seq.rng(), 2, 80, 0.6, Eigen::Vector3d(0.6, 0.2, 5), Eigen::Vector3d::Zero());
  b.yaw_rate = yaw_rate;
  b.first_frame = turning_from;
  b.track_life = 4;
  seq.addObject(a);
  seq.addObject(b);
  SegmentationParams sp = synthParams();
  sp.report_min_motion_m = 0;
  sp.grow_radius_px = 0;
  return labelCounts(seq, sp, 30);
}

// A box turning in place (0.2 rad per frame, its centroid still; short tracks) comes into
// view next to a box driving slowly towards it (12 mm per frame): the centroids move alike
// (within the fragment test's tolerance), but the motions at the turning box's points do not.
// It is an object of its own, not a fragment of the driving one.
TEST(ObjectTracker, TurningObjectNextToADrivingOneIsNotItsFragment) {
  // (it comes into view with the driving box tracked)
  std::map<int, std::map<int, int>> labelled = drivingAndTurningBoxes(57, 0.012, -1, 0.2, 8);
  ASSERT_EQ(labelled.count(1), 1u) << "the driving box was not found";
  ASSERT_EQ(labelled.count(2), 1u) << "the turning box was not found";
  const int id_a = majorityId(labelled[1]), id_b = majorityId(labelled[2]);
  EXPECT_NE(id_a, id_b);
  EXPECT_GE(labelled[2][id_b], 200) << "the turning box was tracked too little";
  EXPECT_LE(labelled[2][id_a], 5) << "the turning box's features were given the driving box's id";
}

// A box drives and stops; next to it a box turning in place comes into view. Both centroids
// stand still: the stopped box has no motion cluster of its own (it is "lost"), and without the
// motion check of a lost object seen a moment ago the turning box's clusters took its id.
TEST(ObjectTracker, TurningObjectDoesNotTakeTheIdOfAStoppedOneNextToIt) {
  // (it comes into view with the other box stopped)
  std::map<int, std::map<int, int>> labelled = drivingAndTurningBoxes(61, 0.03, 4, 0.3, 14);
  ASSERT_EQ(labelled.count(1), 1u) << "the driving box was not found";
  ASSERT_EQ(labelled.count(2), 1u) << "the turning box was not found";
  const int id_a = majorityId(labelled[1]);
  int all = 0;
  for (const auto& [id, n] : labelled[2]) all += n;
  std::printf("turning box features: %d of %d with the stopped box's id\n", labelled[2][id_a], all);
  // (without the check: 273 of 465; a few still go to it where the stopped box was not seen
  // in the last two frames)
  EXPECT_LE(labelled[2][id_a], 0.1 * all) << "the turning box's features were given the stopped box's id";
}

// A part of an object that comes into view later and that the engine keeps in a motion
// cluster of its own, too far from the object's centroid to be taken for a fragment of it
// (an elongated object), would become a second object; it moves with the object, so it
// joins it when it is about to be reported, and its clusters, whose tracks now vote for the
// object, stay with it.
TEST(ObjectTracker, PartMovingWithAnObjectJoinsIt) {
  auto run = [](double duplicate_max_px) {
    test::SyntheticSequence seq(53, 0.3);
    const test::SynthObject a = addStaticAndBox(&seq);
    test::SynthObject part = a;  // same motion; points beside the box (x in [0.4, 1.6])
    part.id = 2;
    part.first_frame = 8;
    for (Eigen::Vector3d& p : part.points) p.x() = 1.0 + 1.7 * p.x();
    seq.addObject(part);
    SegmentationParams sp = synthParams();
    sp.duplicate_max_px = duplicate_max_px;
    sp.grow_radius_px = 0;  // (growth would give the part's tracks to the object at once)
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::set<int> ids;
    std::map<int, int> part_labels;  // id -> features of the part with it, last frame
    for (int f = 0; f < 24; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      SegmentationResult s = seg.segment(sf.frame, rig);
      std::vector<MotionCluster> parts;  // the part's features in a cluster of their own
      for (MotionCluster& c : s.clusters) {
        if (c.label <= 0) continue;
        MotionCluster p = c;
        p.features.clear();
        std::vector<int> rest;
        for (int i : c.features) (sf.gt_label[i] == 2 ? p.features : rest).push_back(i);
        c.features = rest;
        if (p.features.size() >= 8) parts.push_back(p);
      }
      for (MotionCluster& p : parts) {
        p.label = static_cast<int>(s.clusters.size());
        for (int i : p.features) s.labels[i] = p.label;
        s.clusters.push_back(p);
      }
      const ObjectFrameResult r = tracker.update(sf.frame, s, rig);
      for (const ObjectObservation& o : r.objects) ids.insert(o.id);
      if (f == 23) {
        for (std::size_t i = 0; i < r.feature_labels.size(); ++i)
          if (sf.gt_label[i] == 2 && r.feature_labels[i] > 0) ++part_labels[r.feature_labels[i]];
      }
    }
    return std::make_pair(ids, part_labels);
  };
  const auto [ids_apart, labels_apart] = run(0);
  EXPECT_EQ(ids_apart.size(), 2u) << "without the merge the part is an object of its own";
  const auto [ids, labels] = run(3.0);
  ASSERT_EQ(ids.size(), 1u);
  const int id = *ids.begin();
  ASSERT_FALSE(labels.empty());
  EXPECT_EQ(labels.begin()->first, id) << "the part's features are the object's";
  EXPECT_EQ(labels.size(), 1u);
}

// A driving box's motion cluster also holds, in every frame, up to 4 features of the static world at
// its depth 120+ px away from it in the image (on real images a few features bridge a cluster to another
// surface; tracked along, grown from, they spread the object's label there). They are a part
// of the object not connected to it in the image: they leave it; the box keeps its features.
TEST(ObjectTracker, FeaturesFarFromTheObjectInItsClusterLeaveIt) {
  auto run = [](double radius_px) {
    test::SyntheticSequence seq(63, 0.3);
    const test::SynthObject box = addStaticAndBox(&seq);
    SegmentationParams sp = synthParams();
    sp.report_min_motion_m = 0;
    sp.coherence_radius_px = radius_px;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::pair<int, int> out{0, 0};  // (stray features labelled with the box's object, box features labelled)
    for (int f = 0; f < 20; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      SegmentationResult s = seg.segment(sf.frame, rig);
      int best = -1, best_n = 0;
      for (std::size_t c = 1; c < s.clusters.size(); ++c) {
        const int n = static_cast<int>(std::count_if(s.clusters[c].features.begin(), s.clusters[c].features.end(),
                                                     [&](int i) { return sf.gt_label[i] == 1; }));
        if (n > best_n) best = static_cast<int>(c), best_n = n;
      }
      std::vector<int> stray;
      if (best > 0) {
        Eigen::Vector2d centre(0, 0);
        std::vector<double> z;
        for (int i : s.clusters[best].features) {
          centre += Eigen::Vector2d(sf.frame.features[i].kp.pt.x, sf.frame.features[i].kp.pt.y);
          if (sf.frame.features[i].hasDepth()) z.push_back(sf.frame.features[i].depth);
        }
        centre /= static_cast<double>(s.clusters[best].features.size());
        std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
        // static features at the box's depth (the depth gate would take others out anyway)
        for (std::size_t i = 0; i < sf.gt_label.size() && stray.size() < 4; ++i) {
          const Feature& ft = sf.frame.features[i];
          if (sf.gt_label[i] != 0 || s.labels[i] != 0 || !ft.hasDepth() || std::abs(ft.depth - z[z.size() / 2]) > 0.3) continue;
          if ((Eigen::Vector2d(ft.kp.pt.x, ft.kp.pt.y) - centre).norm() >= 120) stray.push_back(static_cast<int>(i));
        }
        for (int i : stray) {
          s.clusters[0].features.erase(std::remove(s.clusters[0].features.begin(), s.clusters[0].features.end(), i), s.clusters[0].features.end());
          s.clusters[best].features.push_back(i);
          s.labels[i] = s.clusters[best].label;
        }
      }
      const ObjectFrameResult r = tracker.update(sf.frame, s, rig);
      for (const ObjectObservation& o : r.objects) {
        int on_box = 0;
        for (int i : o.features) on_box += sf.gt_label[i] == 1;
        if (on_box < 10) continue;
        for (int i : stray) out.first += r.feature_labels[i] == o.id;
        out.second += on_box;
      }
    }
    return out;
  };
  const auto [stray_with, box_with] = run(40);
  const auto [stray_without, box_without] = run(0);
  std::printf("stray features with the box's id: %d with the gate, %d without; box features %d / %d\n", stray_with,
              stray_without, box_with, box_without);
  EXPECT_EQ(stray_with, 0) << "features far from the box kept its id";
  EXPECT_GT(stray_without, 30) << "without the gate they keep it (else the test means nothing)";
  EXPECT_GE(box_with, 0.95 * box_without) << "the box lost its own features";
}

// A new object seen in two frames only (too few to be reported) is hidden for 11 frames, longer
// than persistence bridges. What it had is too little to fill the gap with (on real images: a
// few features, a poor pose): it starts again when found again, and no pose of the hidden
// frames is reported. When two frames are enough to keep it (report_min_seen_frames 2), it
// is taken up again and the gap is filled (the test would mean nothing otherwise).
TEST(ObjectTracker, NewObjectLostAtOnceStartsAgainWhenFoundAgain) {
  auto reported_frames = [](int min_seen) {
    test::SyntheticSequence seq(65, 0.3);
    seq.addStatic(500);
    test::SynthObject box = test::drivingBox(seq.rng(), 1, 80);
    box.hidden_from = 4;
    box.hidden_to = 14;
    seq.addObject(box);
    SegmentationParams sp = synthParams();
    sp.report_min_seen_frames = min_seen;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::set<std::uint64_t> frames;
    for (int f = 0; f < 25; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      for (const ObjectObservation& o : tracker.update(sf.frame, seg.segment(sf.frame, rig), rig).objects) {
        frames.insert(static_cast<std::uint64_t>(f));
        for (const auto& e : o.earlier) frames.insert(e.first);
      }
    }
    return frames;
  };
  const auto in_gap = [](const std::set<std::uint64_t>& s) {
    return std::count_if(s.begin(), s.end(), [](std::uint64_t f) { return f >= 4 && f <= 14; });
  };
  const std::set<std::uint64_t> with = reported_frames(3), without = reported_frames(2);
  std::printf("frames reported (hidden ones): %zu (%ld) started again, %zu (%ld) kept\n", with.size(),
              static_cast<long>(in_gap(with)), without.size(), static_cast<long>(in_gap(without)));
  EXPECT_EQ(in_gap(with), 0) << "poses of the hidden frames were reported";
  EXPECT_GE(with.size(), 8u) << "the object was not reported after it was found again";
  EXPECT_GT(in_gap(without), 5) << "kept, the gap is filled (else the test means nothing)";
}

// A box hidden for 4 frames comes back; in its first frame with a motion cluster (its tracks
// start again) that cluster has only 6 of its features (on real images: at the edge of the
// occluder; the pose from them was 22 cm off). A cluster that small does not take up the lost object (reacquire_min_features 8):
// the next frame's full cluster does, with the same id. With reacquire_min_features 6 the
// small one takes it up.
TEST(ObjectTracker, SmallClusterDoesNotTakeUpALostObject) {
  auto run = [](int min_features) {
    test::SyntheticSequence seq(67, 0.3);
    seq.addStatic(500);
    test::SynthObject box = test::drivingBox(seq.rng(), 1, 80);
    box.hidden_from = 9;
    box.hidden_to = 12;
    seq.addObject(box);
    SegmentationParams sp = synthParams();
    sp.report_min_motion_m = 0;
    sp.reacquire_min_features = min_features;
    MotionSegmenter seg(sp);
    ObjectTracker tracker(sp);
    const StereoRig rig = test::devRig();
    std::map<int, std::set<int>> ids;  // frame -> ids output with a pose of their own
    for (int f = 0; f < 18; ++f) {
      const test::SynthFrame sf = seq.frame(f);
      SegmentationResult s = seg.segment(sf.frame, rig);
      if (f == 14)  // its first cluster back keeps 6 of its features
        for (MotionCluster& c : s.clusters)
          if (c.label > 0 && std::count_if(c.features.begin(), c.features.end(), [&](int i) { return sf.gt_label[i] == 1; }) > 6) {
            std::vector<int> keep;
            for (int i : c.features)
              if (sf.gt_label[i] == 1 && keep.size() < 6) keep.push_back(i);
              else s.labels[i] = -1;
            c.features = keep;
          }
      for (const ObjectObservation& o : tracker.update(sf.frame, s, rig).objects)
        if (!o.predicted && !o.persisted) ids[f].insert(o.id);
    }
    return ids;
  };
  std::map<int, std::set<int>> with = run(8), without = run(6);
  ASSERT_EQ(with[8].size(), 1u) << "the box was not tracked before it was hidden";
  const int id = *with[8].begin();
  EXPECT_EQ(with[14].count(id), 0u) << "the 6-feature cluster took up the lost box";
  EXPECT_EQ(with[15].count(id), 1u) << "the full cluster did not take it up with its id";
  ASSERT_EQ(without[8].size(), 1u);
  EXPECT_EQ(without[14].count(*without[8].begin()), 1u) << "with 6 the small cluster takes it up (else the test means nothing)";
}

}  // namespace
}  // namespace dymslam
