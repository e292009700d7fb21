// An object whose features stop (its tracks break while it turns, or the front end finds
// none on it) is tracked by its pixels (SegmentationParams::persist_pixel_age): a ray-cast
// stereo scene of a textured box that drives sideways while it turns, in front of a static
// textured wall, seen by a still camera. Its features are there for the first frames only.
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "common/dev_rig.h"
#include "common/box_scene.h"
#include "common/ray_cast.h"
#include "dymslam/segmentation/motion_segmenter.h"
#include "dymslam/segmentation/object_tracker.h"

namespace dymslam {
namespace {

struct BoxScene : test::BoxScene {
  std::vector<Eigen::Vector3d> box_points, wall_points;  // object frame; world (= camera) frame

  explicit BoxScene(double half_size = 0.2, std::size_t n_box_points = 240) {
    half = Eigen::Vector3d::Constant(half_size);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    while (box_points.size() < n_box_points) {  // on the faces
      Eigen::Vector3d p(u(rng), u(rng), u(rng));
      const int axis = static_cast<int>(rng() % 3);
      p[axis] = p[axis] < 0 ? -1 : 1;
      box_points.push_back(p.cwiseProduct(half));
    }
    for (int i = 0; i < 150; ++i) wall_points.emplace_back(1.6 * u(rng), 1.2 * u(rng), wall_z);
  }
  // T_camera_object at frame f: at rest up to frame start_at, then 3 cm/frame to the right up to
  // frame stop_at, then still, turning 5 deg/frame about its vertical axis from start_at on.
  int start_at = 0, stop_at = 1000;
  int track_life = 0;  // > 0: the box's feature tracks are new every this many frames
  SE3 boxPose(int f) const {
    const int moving = std::max(0, f - start_at), driving = std::clamp(f, start_at, std::max(start_at, stop_at)) - start_at;
    SE3 T = SE3::Identity();
    T.linear() = Eigen::AngleAxisd((20.0 + 5.0 * moving) * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(-0.35 + 0.03 * driving, 0.05, 2.0);
    return T;
  }
  // The frame: images always; features of the wall, and of the box's visible points when
  // box_features (stereo pixels with 0.2 px of noise; track ids fixed per point).
  TrackedFrame frame(int f, bool box_features, std::map<long, Feature>* prev) const {
    TrackedFrame fr;
    fr.index = static_cast<std::uint64_t>(f);
    fr.timestamp = f / 15.0;
    fr.T_world_camera = SE3::Identity();
    fr.state = f == 0 ? TrackingState::kInit : TrackingState::kOk;
    fr.is_keyframe = f % 3 == 0;
    const SE3 T_co = boxPose(f);
    // (with a camera's noise, 2 grey levels: on exact renders a start can be exactly right)
    cv::RNG grey_noise(static_cast<std::uint64_t>(f + 77));
    fr.left_gray = render(T_co, 0);
    fr.right_gray = render(T_co, rig.baseline);
    for (cv::Mat* m : {&fr.left_gray, &fr.right_gray}) {
      cv::Mat n(m->size(), CV_16S), g;
      grey_noise.fill(n, cv::RNG::NORMAL, 0, 2);
      m->convertTo(g, CV_16S);
      g += n;
      g.convertTo(*m, CV_8U);
    }
    std::map<long, Feature> cur;
    std::mt19937 rng(static_cast<std::uint32_t>(f + 1));
    std::normal_distribution<double> noise(0, 0.2);
    auto add = [&](long id, const Eigen::Vector3d& p_true) {
      const double ul = rig.fx * p_true.x() / p_true.z() + rig.cx + noise(rng);
      const double v = rig.fy * p_true.y() / p_true.z() + rig.cy + noise(rng);
      const double d = rig.bf() / p_true.z() + noise(rng);
      const double z = rig.bf() / d;
      const Eigen::Vector3d pc((ul - rig.cx) * z / rig.fx, (v - rig.cy) * z / rig.fy, z);
      if (ul < 10 || v < 10 || ul > rig.width - 10 || v > rig.height - 10) return;
      Feature ft;
      ft.kp.pt = cv::Point2f(static_cast<float>(ul), static_cast<float>(v));
      ft.u_right = static_cast<float>(ul - d);
      ft.depth = static_cast<float>(pc.z());
      ft.p_cur = pc;
      ft.track_id = id;
      if (const auto it = prev->find(id); it != prev->end()) {
        ft.has_prev = ft.prev_has_depth = true;
        ft.p_prev = it->second.p_cur;
        ft.uv_prev = it->second.kp.pt;
      }
      cur[id] = ft;
    };
    const SE3 T_oc = T_co.inverse();
    for (std::size_t i = 0; i < wall_points.size(); ++i) {
      const Eigen::Vector3d d = wall_points[i] / wall_points[i].z();
      if (auto t = test::hitBox(T_oc.translation(), T_oc.linear() * d, -half, half); t && *t < wall_points[i].z()) continue;
      add(static_cast<long>(i), wall_points[i]);
    }
    if (box_features)
      for (std::size_t i = 0; i < box_points.size(); ++i) {
        const Eigen::Vector3d pc = T_co * box_points[i];
        const auto t = test::hitBox(T_oc.translation(), T_oc.linear() * (pc / pc.z()), -half, half);
        const long epoch = track_life > 0 ? (f + static_cast<long>(i)) / track_life : 0;  // (staggered)
        if (t && std::abs(*t - pc.z()) < 0.005)  // the face it is on is in view
          add(1000 + static_cast<long>(i) + 100000 * epoch, pc);
      }
    for (const auto& [id, ft] : cur) fr.features.push_back(ft);
    *prev = std::move(cur);
    return fr;
  }
};

struct Tracked {
  std::map<int, SE3> poses;  // frame -> T_world_object of the object first reported
};

// The box has features in frames [features_from, featureless_from).
Tracked run(const BoxScene& s, const SegmentationParams& sp, int n_frames, int featureless_from, int features_from = 0) {
  MotionSegmenter seg(sp);
  ObjectTracker tracker(sp);
  std::map<long, Feature> prev;
  Tracked out;
  int id = -1;
  for (int f = 0; f < n_frames; ++f) {
    const TrackedFrame fr = s.frame(f, f >= features_from && f < featureless_from, &prev);
    const SegmentationResult sr = seg.segment(fr, s.rig);
    const ObjectFrameResult r = tracker.update(fr, sr, s.rig);
    for (const ObjectObservation& o : r.objects) {
      if (id < 0) id = o.id;
      if (o.id != id) continue;
      for (const auto& [k, T] : o.earlier) out.poses[static_cast<int>(k)] = T;
      out.poses[f] = o.T_world_object;
    }
  }
  return out;
}

// The box stops driving (turning on) when its features stop: the constant-velocity prediction
// would carry it on by 3 cm a frame; its pixels hold it where it is.
TEST(ObjectPixelTracking, AnObjectWithoutFeaturesIsTrackedByItsPixels) {
  const int n = 24, featureless_from = 12;
  BoxScene s;
  s.stop_at = featureless_from;
  SegmentationParams sp;
  sp.disparity_weight = 0;  // iid pixel noise: the plain residual
  const Tracked on = run(s, sp, n, featureless_from);
  const int a = featureless_from - 1;
  ASSERT_TRUE(on.poses.count(a)) << "the box is found while it has features";
  // The object frame is the tracker's own: compare the motion since the last frame with features.
  const Eigen::Vector3d c = on.poses.at(a).translation();  // where the object's origin was then
  double worst_rot = 0;
  for (int f = featureless_from; f < n; ++f) {
    ASSERT_TRUE(on.poses.count(f)) << "frame " << f << ": not tracked";
    const SE3 est = on.poses.at(f) * on.poses.at(a).inverse();  // world motion a -> f
    const SE3 gt = s.boxPose(f) * s.boxPose(a).inverse();
    const double rot = Eigen::AngleAxisd(est.linear() * gt.linear().transpose()).angle() * 180.0 / M_PI;
    worst_rot = std::max(worst_rot, rot);
    // (the window BA's motion prior slows it over a few frames: 4 cm at most here; at the
    // constant-velocity prediction it would be 3 cm a frame further on)
    EXPECT_LT((est * c - gt * c).norm(), 0.05) << "frame " << f;
  }
  EXPECT_LT(worst_rot, 6.0) << "over a turn of " << 5 * (n - 1 - a) << " deg";
  // Without it the object is coasted for a frame or two, then gone.
  sp.persist_pixel_age = 0;
  const Tracked off = run(s, sp, n, featureless_from);
  ASSERT_TRUE(off.poses.count(a));
  EXPECT_FALSE(off.poses.count(featureless_from + 4));
}

// The box stands still for 10 frames, then drives and turns; its feature tracks last 3 frames
// (a turning object's tracks are short). Once it is found, its poses before are recovered by
// its pixels, back beyond its tracks to where it stood (the at-rest start of the alignment).
TEST(ObjectPixelTracking, PosesBeforeItsTracksAreRecoveredByPixels) {
  const int n = 30;
  BoxScene s;
  s.start_at = 10;
  s.track_life = 3;
  SegmentationParams sp;
  sp.disparity_weight = 0;
  sp.backfill_by_pixels = true;
  const Tracked on = run(s, sp, n, n);
  ASSERT_FALSE(on.poses.empty());
  const int first = on.poses.begin()->first;
  EXPECT_LE(first, 5) << "poses reach back to frame " << first;
  // (against its pose a frame after it set off: the turn it makes after is another matter)
  const int a = s.start_at + 1;
  ASSERT_TRUE(on.poses.count(a));
  const Eigen::Vector3d c = on.poses.at(a).translation();
  for (const auto& [f, T] : on.poses) {
    if (f > a) break;
    const SE3 est = T * on.poses.at(a).inverse(), gt = s.boxPose(f) * s.boxPose(a).inverse();
    EXPECT_LT((est * c - gt * c).norm(), 0.01) << "frame " << f;
    EXPECT_LT(Eigen::AngleAxisd(est.linear() * gt.linear().transpose()).angle() * 180.0 / M_PI, 1.0) << "frame " << f;
  }
  // without it they reach back only as far as its tracks
  sp.backfill_by_pixels = false;
  const Tracked off = run(s, sp, n, n);
  ASSERT_FALSE(off.poses.empty());
  EXPECT_GT(off.poses.begin()->first, first + 2);
}

}  // namespace
}  // namespace dymslam
