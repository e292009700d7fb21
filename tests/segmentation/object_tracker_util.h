// Helpers of the object tracker tests: synthetic sequences (static points, boxes, a floor
// with a sliding patch) run through segmentation and object tracking.
#pragma once

#include <algorithm>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "common/dev_rig.h"
#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_tracker.h"
#include "synthetic_motion.h"

namespace dymslam::ottest {

// Segmentation settings for the synthetic sequences: the generator's noise is independent on
// u_l, v and u_r, so the plain (u_l, v, u_r) residual is the right one for it (the default
// disparity weight models the front-end's noise).
inline SegmentationParams synthParams() {
  SegmentationParams sp;
  sp.disparity_weight = 0;
  return sp;
}

// 500 static points and a driving box (id 1, 80 points) that comes into view at first_frame.
inline test::SynthObject addStaticAndBox(test::SyntheticSequence* seq, int first_frame = 0) {
  seq->addStatic(500);
  test::SynthObject a = test::drivingBox(seq->rng(), 1, 80);
  a.first_frame = first_frame;
  seq->addObject(a);
  return a;
}

// A box of n points (size m) at `at` (yaw in rad), moving by `velocity` per frame.
inline test::SynthObject movingBox(std::mt19937& rng, int id, int n, double size, const Eigen::Vector3d& at,
                            const Eigen::Vector3d& velocity, double yaw = 0) {
  test::SynthObject o;
  o.id = id;
  o.points = test::SyntheticSequence::boxPoints(rng, n, size);
  o.T_wo0 = test::makePose(yaw, at);
  o.velocity = velocity;
  return o;
}

// 300 static points, a floor (id 5, still: the segmentation calls it static) 1 m below the
// camera, and on it a flat patch (id 1, 60 points) sliding sideways at 5 cm per frame.
inline test::SynthObject addFloorWithSlidingPatch(test::SyntheticSequence* seq) {
  seq->addStatic(300);
  std::uniform_real_distribution<double> ux(-1.5, 1.5), uz(-1.5, 1.5), up(-0.3, 0.3);
  test::SynthObject floor;
  floor.id = 5;
  for (int i = 0; i < 400; ++i) floor.points.push_back(Eigen::Vector3d(ux(seq->rng()), 0, uz(seq->rng())));
  floor.T_wo0 = test::makePose(0, Eigen::Vector3d(0, 1.0, 4));
  test::SynthObject patch;
  patch.id = 1;
  for (int i = 0; i < 60; ++i) patch.points.push_back(Eigen::Vector3d(up(seq->rng()), 0, up(seq->rng())));
  patch.T_wo0 = test::makePose(0, Eigen::Vector3d(0.4, 1.0, 3.5));
  patch.velocity = Eigen::Vector3d(0.05, 0, 0);
  seq->addObject(floor);
  seq->addObject(patch);
  return patch;
}

struct SeqRun {
  std::map<int, std::map<int, int>> votes;          // gt id -> est id -> frames
  std::map<int, std::vector<std::pair<SE3, SE3>>> poses;  // est id -> (gt, est) pairs
  std::set<int> static_called_object;                // frames where static majority got an id
  std::map<long, int> last_track_labels;
  int frames = 0;
};

// Runs segmentation + object tracking; each estimated object is compared with the
// ground-truth label of the majority of its features.
inline SeqRun runSequence(test::SyntheticSequence& seq, const std::vector<test::SynthObject>& objs, int n_frames,
                   const SegmentationParams& params = {}) {
  SeqRun run;
  MotionSegmenter seg(params);
  ObjectTracker tracker(params);
  const StereoRig rig = test::devRig();
  for (int f = 0; f < n_frames; ++f) {
    const test::SynthFrame sf = seq.frame(f, 0.05);
    const SegmentationResult s = seg.segment(sf.frame, rig);
    const ObjectFrameResult r = tracker.update(sf.frame, s, rig);
    ++run.frames;
    run.last_track_labels = r.track_labels;
    for (const ObjectObservation& o : r.objects) {
      std::map<int, int> c;
      for (int i : o.features) ++c[sf.gt_label[i]];
      int gt = -1, best = -1;
      for (const auto& [l, n] : c)
        if (n > best) {
          best = n;
          gt = l;
        }
      if (gt == 0) run.static_called_object.insert(f);
      if (gt <= 0) continue;
      ++run.votes[gt][o.id];
      for (const auto& so : objs)
        if (so.id == gt) run.poses[o.id].push_back({so.pose(f), o.T_world_object});
    }
  }
  return run;
}

// Runs segmentation + object tracking over the first n_frames frames and returns the first
// object reported (its frame and observation), if any.
inline std::optional<std::pair<int, ObjectObservation>> firstReport(test::SyntheticSequence& seq, const SegmentationParams& sp,
                                                                    int n_frames) {
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  for (int f = 0; f < n_frames; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    for (const ObjectObservation& o : tracker.update(sf.frame, seg.segment(sf.frame, rig), rig).objects)
      if (o.first_sight) return std::make_pair(f, o);
  }
  return std::nullopt;
}

// Runs `frames` frames of `seq` through segmentation and object tracking: per ground-truth
// object, the features each estimated id got over the run.
inline std::map<int, std::map<int, int>> labelCounts(test::SyntheticSequence& seq, const SegmentationParams& sp, int frames) {
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  const StereoRig rig = test::devRig();
  std::map<int, std::map<int, int>> labelled;
  for (int f = 0; f < frames; ++f) {
    const test::SynthFrame sf = seq.frame(f);
    const ObjectFrameResult r = tracker.update(sf.frame, seg.segment(sf.frame, rig), rig);
    for (std::size_t i = 0; i < r.feature_labels.size(); ++i)
      if (sf.gt_label[i] > 0 && r.feature_labels[i] > 0) ++labelled[sf.gt_label[i]][r.feature_labels[i]];
  }
  return labelled;
}

// The estimated id with the most features in `counts` (from labelCounts).
inline int majorityId(const std::map<int, int>& counts) {
  return std::max_element(counts.begin(), counts.end(), [](const auto& x, const auto& y) { return x.second < y.second; })->first;
}

}  // namespace dymslam::ottest
