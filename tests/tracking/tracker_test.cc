#include "dymslam/tracking/tracker.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "common/shared_data.h"
#include <opencv2/imgcodecs.hpp>

#include "sequence_util.h"

namespace dymslam {
namespace {

const std::string kData = DYMSLAM_SHARED_DATA;

struct RunResult {
  std::vector<SE3> est, gt;
  std::vector<TrackingState> states;
};

// stress_x_keep: if finite, the static background beyond world x = stress_x_keep is blackened.
RunResult runSequence(const std::string& name, int n_frames, const TrackerParams& params = TrackerParams(),
                      double stress_x_keep = NAN) {
  RunResult r;
  const std::string dir = kData + "/" + name;
  test::loadPoses(dir + "/poses.txt", &r.gt);
  n_frames = std::min<int>(n_frames, r.gt.size());
  r.gt.resize(n_frames);
  Tracker tracker(test::devRig(), params);
  for (int i = 0; i < n_frames; ++i) {
    StereoFrame f = test::loadStereoFrame(dir, i);
    f.timestamp = i / 15.0;
    if (std::isfinite(stress_x_keep)) test::blackenBackground(dir, i, stress_x_keep, r.gt[i], &f);
    const TrackedFrame t = tracker.track(f);
    r.est.push_back(t.T_world_camera);
    r.states.push_back(t.state);
  }
  return r;
}

bool haveData(const std::string& name) { return std::filesystem::exists(kData + "/" + name + "/poses.txt"); }

TEST(TrackerParams, DefaultsAreValid) { EXPECT_TRUE(TrackerParams().check().ok()); }

TEST(TrackerParams, LoadReportsEveryBadValue) {
  const std::string yaml =
      "%YAML:1.0\n"
      "Tracker.n_features: 800\n"
      "Tracker.min_depth: -1.0\n"
      "Tracker.ransac_iterations: abc\n"
      "Tracker.stereo_ratio: 1.5\n";
  cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  TrackerParams p;
  const Status s = p.load(fs.root());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("ransac_iterations"), std::string::npos) << s.message();
  // Type errors are reported first; fix that one and the range errors all show up.
  cv::FileStorage fs2("%YAML:1.0\nTracker.n_features: 800\nTracker.min_depth: -1.0\nTracker.stereo_ratio: 1.5\n",
                      cv::FileStorage::READ | cv::FileStorage::MEMORY);
  TrackerParams p2;
  const Status s2 = p2.load(fs2.root());
  ASSERT_FALSE(s2.ok());
  EXPECT_NE(s2.message().find("min_depth"), std::string::npos) << s2.message();
  EXPECT_NE(s2.message().find("stereo_ratio"), std::string::npos) << s2.message();
  EXPECT_EQ(p2.n_features, 800);
}

TEST(TrackerParams, LoadKeepsDefaultsForMissingKeys) {
  cv::FileStorage fs("%YAML:1.0\nTracker.ransac_iterations: 99\nOther.key: 1\n",
                     cv::FileStorage::READ | cv::FileStorage::MEMORY);
  TrackerParams p;
  ASSERT_TRUE(p.load(fs.root()).ok());
  EXPECT_EQ(p.ransac_iterations, 99);
  EXPECT_EQ(p.n_features, TrackerParams().n_features);
}

TEST(Tracker, BlankImagesAreLostWithoutCrash) {
  Tracker tracker(test::devRig(), TrackerParams());
  for (int i = 0; i < 4; ++i) {
    StereoFrame f;
    f.index = i;
    f.left = cv::Mat::zeros(376, 672, CV_8UC3);
    f.right = cv::Mat::zeros(376, 672, CV_8UC3);
    const TrackedFrame t = tracker.track(f);
    EXPECT_TRUE(t.features.empty());
    if (i > 0) {
      EXPECT_EQ(t.state, TrackingState::kLost);
    }
    EXPECT_TRUE(t.T_world_camera.matrix().allFinite());
  }
  StereoFrame empty;  // no images at all
  empty.index = 4;
  EXPECT_EQ(tracker.track(empty).state, TrackingState::kLost);
}

TEST(Tracker, RecoversAfterBlankFrames) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_corridor"), "no dev_corridor");
  const std::string dir = kData + "/dev_corridor";
  Tracker tracker(test::devRig(), TrackerParams());
  std::vector<TrackingState> states;
  for (int i = 0; i < 12; ++i) {
    StereoFrame f;
    f.index = i;
    if (i >= 4 && i < 6) {
      f.left = cv::Mat::zeros(376, 672, CV_8UC3);
      f.right = f.left.clone();
    } else {
      f.left = cv::imread(test::framePath(dir, "image_2", i), cv::IMREAD_COLOR);
      f.right = cv::imread(test::framePath(dir, "image_3", i), cv::IMREAD_COLOR);
    }
    states.push_back(tracker.track(f).state);
  }
  EXPECT_EQ(states[4], TrackingState::kLost);
  EXPECT_EQ(states[11], TrackingState::kOk);
}

TEST(Tracker, CorridorFirst60Frames) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_corridor"), "no dev_corridor");
  const RunResult r = runSequence("dev_corridor", 60);
  const test::TrajectoryErrors e = test::scoreTrajectory(r.est, r.gt);
  std::printf("corridor[0,60): ATE %.2f cm rot %.3f deg rpe_rot %.4f deg\n", e.ate_rmse_m * 100,
              e.rot_unaligned_deg, e.rpe_rot_rmse_deg);
  EXPECT_LT(e.ate_rmse_m, 0.006);  // full-sequence target 1.3 cm
  EXPECT_LT(e.rot_unaligned_deg, 0.45);
  for (std::size_t i = 1; i < r.states.size(); ++i) EXPECT_EQ(r.states[i], TrackingState::kOk) << i;
}

TEST(Tracker, TurntableNotDraggedByMovingObjects) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_turntable"), "no dev_turntable");
  const RunResult r = runSequence("dev_turntable", 90);
  const test::TrajectoryErrors e = test::scoreTrajectory(r.est, r.gt);
  std::printf("turntable: ATE %.2f cm (unaligned %.2f cm) rot %.3f deg\n", e.ate_rmse_m * 100,
              e.ate_unaligned_m * 100, e.rot_unaligned_deg);
  EXPECT_LT(e.ate_rmse_m, 0.01);
  EXPECT_LT(e.ate_unaligned_m, 0.01);
  EXPECT_LT(e.rot_unaligned_deg, 0.3);
}

TEST(Tracker, TurntableWithPartOfTheBackgroundRemoved) {
  // The moving objects carry a larger share of the features: the pose must still follow
  // the static scene.
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_turntable"), "no dev_turntable");
  const RunResult r = runSequence("dev_turntable", 90, TrackerParams(), 0.0);
  const test::TrajectoryErrors e = test::scoreTrajectory(r.est, r.gt);
  std::printf("turntable stress: ATE %.2f cm (unaligned %.2f cm) rot %.3f deg\n", e.ate_rmse_m * 100,
              e.ate_unaligned_m * 100, e.rot_unaligned_deg);
  EXPECT_LT(e.ate_rmse_m, 0.01);
  EXPECT_LT(e.rot_unaligned_deg, 0.3);
}

TEST(Tracker, ObjectsLabelledInTheFrameBeforeGetDenserFeatures) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_corridor"), "no dev_corridor");
  const std::string dir = kData + "/dev_corridor";
  auto frame = [&](int i) { return test::loadStereoFrame(dir, i); };
  const cv::Rect region(250, 120, 120, 100);
  auto countIn = [&](const TrackedFrame& t, int* stereo) {
    int n = 0;
    *stereo = 0;
    for (const Feature& f : t.features)
      if (region.contains(cv::Point(static_cast<int>(f.kp.pt.x), static_cast<int>(f.kp.pt.y)))) {
        ++n;
        *stereo += f.u_right >= 0;
      }
    return n;
  };
  int counts[2], stereo[2];
  for (int focus : {0, 1}) {
    TrackerParams p;
    p.focus_cell_px = focus ? 12 : 0;
    Tracker tracker(test::devRig(), p);
    const TrackedFrame t0 = tracker.track(frame(0));
    std::map<long, int> labels;  // the tracks in the region are object 5
    for (const Feature& f : t0.features)
      if (region.contains(cv::Point(static_cast<int>(f.kp.pt.x), static_cast<int>(f.kp.pt.y)))) labels[f.track_id] = 5;
    tracker.setStaticLabels(labels);
    const TrackedFrame t1 = tracker.track(frame(1));
    counts[focus] = countIn(t1, &stereo[focus]);
    EXPECT_EQ(t1.state, TrackingState::kOk);
  }
  // the box of the labelled features (about the region) gets up to one more per 12 px cell
  EXPECT_GT(counts[1], counts[0] + 20) << counts[0] << " -> " << counts[1];
  EXPECT_LE(counts[1], counts[0] + (120 / 12 + 2) * (100 / 12 + 2));
  EXPECT_GT(stereo[1], stereo[0] + 10);  // and most of the new ones are matched in the right image
}

TEST(Tracker, DeterministicAndLabelsExcludeTracks) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_corridor"), "no dev_corridor");
  const RunResult a = runSequence("dev_corridor", 15), b = runSequence("dev_corridor", 15);
  for (std::size_t i = 0; i < a.est.size(); ++i) EXPECT_EQ(a.est[i].matrix(), b.est[i].matrix()) << i;

  // Labelled tracks keep their label and are never pose inliers.
  const std::string dir = kData + "/dev_corridor";
  Tracker tracker(test::devRig(), TrackerParams());
  std::map<long, int> labels;
  for (int i = 0; i < 6; ++i) {
    const TrackedFrame t = tracker.track(test::loadStereoFrame(dir, i));
    int n_labelled = 0;
    for (const Feature& ft : t.features) {
      if (labels.count(ft.track_id)) {
        ++n_labelled;
        EXPECT_EQ(ft.label, 3);
        EXPECT_FALSE(ft.inlier);
      }
    }
    if (i >= 2) {
      EXPECT_GT(n_labelled, 0);
    }
    if (i == 1) {
      // Label every other track of the left half as a moving object.
      for (const Feature& ft : t.features)
        if (ft.kp.pt.x < 336 && ft.track_id % 2 == 0) labels[ft.track_id] = 3;
      tracker.setStaticLabels(labels);
    }
    if (i > 0) {
      EXPECT_EQ(t.state, TrackingState::kOk);
    }
  }
}

// The labels of tracks that ended are let go: labelling half of each frame's tracks as an
// object for 40 frames, the tracker holds only labels of the tracks of its last frame (a long
// live run would otherwise keep every labelled track ever seen).
TEST(Tracker, LabelsOfEndedTracksAreLetGo) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_corridor"), "no dev_corridor");
  const std::string dir = kData + "/dev_corridor";
  Tracker tracker(test::devRig(), TrackerParams());
  std::set<long> ever;
  std::size_t max_held = 0, last_frame_tracks = 0;
  for (int i = 0; i < 40; ++i) {
    const TrackedFrame t = tracker.track(test::loadStereoFrame(dir, i));
    max_held = std::max(max_held, tracker.numLabels());
    std::map<long, int> labels;
    for (const Feature& ft : t.features)
      if (ft.track_id % 2 == 0) labels[ft.track_id] = 4;
    for (const auto& [id, l] : labels) ever.insert(id);
    tracker.setStaticLabels(labels);
    last_frame_tracks = labels.size();
  }
  ASSERT_GT(ever.size(), 2 * last_frame_tracks) << "the tracks hardly changed (the test means nothing)";
  EXPECT_LE(max_held, ever.size() / 2);
  EXPECT_LE(max_held, 2 * last_frame_tracks + 50);
}

// Track recovery on dev_turntable: a feature with no match in the frame before continues a
// track that ended a frame or two earlier. Tracks on the turning object (the detector misses
// its corners in some frames as the shading changes) reach further back, and the continued
// tracks on the background are the same points: where the ground-truth poses take their
// last 3D point is where the feature is.
TEST(Tracker, RecoveredTracksContinueTheSamePoints) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_turntable"), "no dev_turntable");
  const std::string dir = kData + "/dev_turntable";
  std::vector<SE3> gt;
  test::loadPoses(dir + "/poses.txt", &gt);
  const StereoRig rig = test::devRig();
  struct Seen {
    int frame;
    cv::Point2f uv;
    Eigen::Vector3d p;
    bool depth;
  };
  auto run = [&](int recovery_frames, int* n_continued, int* n_right) {
    TrackerParams tp;
    tp.track_recovery_frames = recovery_frames;
    Tracker tracker(rig, tp);
    std::map<long, Seen> last;   // track -> its last sighting
    std::map<long, int> first;   // track -> its first frame
    int on_object = 0, long_on_object = 0;
    *n_continued = *n_right = 0;
    for (int i = 0; i < 30; ++i) {
      StereoFrame f = test::loadStereoFrame(dir, i);
      f.timestamp = i / 15.0;
      char mp[64];
      std::snprintf(mp, sizeof(mp), "/masks/%06d.png", i);
      const cv::Mat mask = cv::imread(dir + mp, cv::IMREAD_GRAYSCALE);
      const TrackedFrame t = tracker.track(f);
      for (const Feature& ft : t.features) {
        const int m = mask.at<std::uint8_t>(cvRound(ft.kp.pt.y), cvRound(ft.kp.pt.x));
        first.emplace(ft.track_id, i);
        if (m == 1) {
          ++on_object;
          long_on_object += first[ft.track_id] <= i - 6;
        }
        const auto it = last.find(ft.track_id);
        if (it != last.end() && it->second.frame <= i - 2 && it->second.depth && m == 0) {
          ++*n_continued;
          const Eigen::Vector3d x = gt[i].inverse() * (gt[it->second.frame] * it->second.p);
          const double du = rig.fx * x.x() / x.z() + rig.cx - ft.kp.pt.x, dv = rig.fy * x.y() / x.z() + rig.cy - ft.kp.pt.y;
          *n_right += std::hypot(du, dv) <= 4.0;
        }
        last[ft.track_id] = {i, ft.kp.pt, ft.p_cur, ft.hasDepth()};
      }
    }
    return static_cast<double>(long_on_object) / std::max(1, on_object);
  };
  int off_continued = 0, off_right = 0, n = 0, right = 0;
  const double without = run(0, &off_continued, &off_right);
  const double with = run(3, &n, &right);
  // (the local map search alone continues static tracks too, by their map points)
  EXPECT_GE(with, without + 0.08) << "tracks on the turning object reach 6 frames back: " << without << " -> " << with;
  EXPECT_GE(n, 1.3 * off_continued) << "few more tracks continued on the background";
  EXPECT_GE(right, 0.95 * n) << right << " of " << n << " continued tracks are within 4 px of where the true motion puts their point";
  EXPECT_GE(right - off_right, 0.9 * (n - off_continued)) << "the tracks recovery adds are less right than the others";
}

}  // namespace
}  // namespace dymslam

namespace dymslam {

TEST(Tracker, StartsANewMapAfterALongLossAndKeepsTheWorldFrame) {
  DYMSLAM_SKIP_WITHOUT_DATA(!haveData("dev_corridor"), "no dev_corridor");
  const std::string dir = kData + "/dev_corridor";
  TrackerParams params;
  params.new_map_after_lost = 3;
  Tracker tracker(test::devRig(), params);
  std::vector<TrackedFrame> out;
  for (int i = 0; i < 20; ++i) {
    StereoFrame f;
    f.index = i;
    // Frames 6..9 are black (a covered lens); frames 10.. resume the sequence 30 frames
    // later, further than any search window reaches, so the old map cannot be found again.
    const int src = i < 10 ? i : i + 30;
    if (i >= 6 && i < 10) {
      f.left = cv::Mat::zeros(376, 672, CV_8UC3);
      f.right = f.left.clone();
    } else {
      f.left = cv::imread(test::framePath(dir, "image_2", src), cv::IMREAD_COLOR);
      f.right = cv::imread(test::framePath(dir, "image_3", src), cv::IMREAD_COLOR);
    }
    out.push_back(tracker.track(f));
  }
  EXPECT_EQ(out[5].map_index, 0);
  EXPECT_EQ(out[7].state, TrackingState::kLost);
  int relocalised = -1;
  for (int i = 10; i < 20; ++i)
    if (out[i].state == TrackingState::kRelocalised && relocalised < 0) relocalised = i;
  ASSERT_GE(relocalised, 10) << "no new map was started";
  EXPECT_EQ(out[relocalised].map_index, 1);
  EXPECT_TRUE(out[relocalised].is_keyframe);
  // The new map is anchored at the predicted pose: no jump back to the origin.
  const double jump = (out[relocalised].T_world_camera.translation() - out[5].T_world_camera.translation()).norm();
  EXPECT_LT(jump, 0.6);
  EXPECT_GT(out[relocalised].T_world_camera.translation().z(), 0.2);
  // And it tracks again in the new map.
  EXPECT_EQ(out[19].state, TrackingState::kOk);
  EXPECT_EQ(out[19].map_index, 1);
  // Frame-to-frame motion in the new map matches the ground truth's (about 4.6 cm/frame).
  const double step = (out[19].T_world_camera.translation() - out[18].T_world_camera.translation()).norm();
  EXPECT_NEAR(step, 0.046, 0.02);
}

}  // namespace dymslam
