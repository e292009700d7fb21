// Continuation of a lost object by a new one in its space (SegmentationParams::continue_*):
// a camera going around an object sees sides it never saw, with other features.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "object_tracker_util.h"

namespace dymslam {
namespace {

using ottest::movingBox;
using ottest::runSequence;
using ottest::SeqRun;
using ottest::synthParams;

struct Turning {
  std::set<int> ids;       // estimated ids of the turning box
  double offset_deg = -1;  // how far T_gt^-1 T_est turned between its first and last frames
  int frames = 0;          // frames it was reported in
};

// A box turning in place (3 deg per frame, like dev_loop's spinning object) 3 m away, hidden
// from frame 14 to 33 (longer than persistence bridges and than the descriptor search waits),
// and then showing only points never seen before (another side: no descriptor matches).
Turning turningBoxHiddenAndRenewed(double continue_max_gap_s, Eigen::Vector3d velocity = Eigen::Vector3d::Zero()) {
  test::SyntheticSequence seq(21, 0.3);
  seq.with_descriptors = true;
  seq.camera_velocity = Eigen::Vector3d(0.02, 0, 0.01);  // (it stays in view)
  seq.addStatic(500);
  test::SynthObject b = movingBox(seq.rng(), 1, 90, 0.6, Eigen::Vector3d(0.3, 0.1, 3), velocity, 0.2);
  b.yaw_rate = 3.0 * M_PI / 180.0;
  b.hidden_from = 14;
  b.hidden_to = 33;
  b.renewed_after_hidden = 1.0;
  seq.addObject(b);
  SegmentationParams sp = synthParams();
  sp.continue_max_gap_s = continue_max_gap_s;
  const SeqRun run = runSequence(seq, {b}, 60, sp);
  Turning t;
  if (run.votes.count(1))
    for (const auto& [id, n] : run.votes.at(1)) t.ids.insert(id);
  if (t.ids.size() == 1 && !run.poses.at(*t.ids.begin()).empty()) {
    const auto& p = run.poses.at(*t.ids.begin());
    const SE3 first = p.front().first.inverse() * p.front().second, last = p.back().first.inverse() * p.back().second;
    t.offset_deg = rotationAngle(first.linear().transpose() * last.linear()) * 180.0 / M_PI;
    t.frames = static_cast<int>(p.size());
  }
  return t;
}

TEST(ObjectContinuation, TurningObjectSeenFromANewSideKeepsItsId) {
  const Turning on = turningBoxHiddenAndRenewed(4.0);
  ASSERT_EQ(on.ids.size(), 1u) << "the new side started another object";
  // its pose goes on in the same object frame: predicted over the 20 hidden frames at its
  // turn rate, the frame of the new side agrees with the old one
  EXPECT_GE(on.offset_deg, 0);
  EXPECT_LT(on.offset_deg, 3.0);
  EXPECT_GE(on.frames, 25);
  const Turning off = turningBoxHiddenAndRenewed(0.0);
  EXPECT_EQ(off.ids.size(), 2u) << "without continuation the new side is a new object (the test means nothing otherwise)";
}

// A lost object is continued only within continue_max_gap_s (1 s: the box is hidden for
// 20 frames at 15 Hz, 1.3 s).
TEST(ObjectContinuation, NotAfterTheMaximumGap) {
  EXPECT_EQ(turningBoxHiddenAndRenewed(1.0).ids.size(), 2u);
}

// Another object appearing beside the lost one (60 cm away, outside the space it fills at its
// predicted pose) does not take its id.
TEST(ObjectContinuation, ObjectBesideTheLostOneGetsItsOwnId) {
  test::SyntheticSequence seq(22, 0.3);
  seq.with_descriptors = true;
  seq.camera_velocity = Eigen::Vector3d(0.02, 0, 0.01);
  seq.addStatic(500);
  test::SynthObject a = movingBox(seq.rng(), 1, 90, 0.5, Eigen::Vector3d(-0.4, 0.1, 3), Eigen::Vector3d::Zero(), 0.2);
  a.yaw_rate = 3.0 * M_PI / 180.0;
  a.last_frame = 15;
  test::SynthObject b = movingBox(seq.rng(), 2, 90, 0.5, Eigen::Vector3d(0.4, 0.1, 3), Eigen::Vector3d(0, 0, 0.02), 0.0);
  b.yaw_rate = -3.0 * M_PI / 180.0;
  b.first_frame = 22;
  seq.addObject(a);
  seq.addObject(b);
  const SeqRun run = runSequence(seq, {a, b}, 50, synthParams());
  ASSERT_TRUE(run.votes.count(1));
  ASSERT_TRUE(run.votes.count(2));
  for (const auto& [id, n] : run.votes.at(2)) EXPECT_EQ(run.votes.at(1).count(id), 0u) << "id " << id << " went on with the other object";
}

}  // namespace
}  // namespace dymslam
