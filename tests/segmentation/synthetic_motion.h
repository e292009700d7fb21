// Synthetic multi-motion stereo sequences with known labels and poses: a static
// world, rigid objects with their own motions, a moving camera; features are
// measured with pixel noise (u_l, v, u_r), triangulated, and associated along
// tracks like the tracking front-end does.
#pragma once

#include <algorithm>

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "dymslam/core/stereo_rig.h"
#include "dymslam/tracking/types.h"
#include "common/dev_rig.h"

namespace dymslam::test {


inline SE3 makePose(double yaw, const Eigen::Vector3d& t) {
  SE3 T = SE3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

struct SynthObject {
  int id = 1;
  std::vector<Eigen::Vector3d> points;   // object frame
  SE3 T_wo0 = SE3::Identity();           // pose at frame 0
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // world, per frame
  double yaw_rate = 0;                   // rad per frame about the object's y axis
  int first_frame = 0, last_frame = 1 << 30;
  int hidden_from = -1, hidden_to = -1;  // occluded frames [from, to]
  double renewed_after_hidden = 0;       // share of its points that are other physical points after the
                                         // occlusion (it shows another side: other descriptors)
  double jitter_m = 0;                   // shifted along world x by +jitter / -jitter in alternate frames
  int track_life = 0;                    // > 0: each point's track ends after this many frames and a new one starts
  int stop_frame = -1;                   // >= 0: it drives (velocity) up to this frame and stands after
  SE3 pose(int f) const {
    SE3 T = T_wo0;
    T.translation() += velocity * (stop_frame >= 0 ? std::min(f, stop_frame) : f);
    T.translation().x() += f % 2 ? jitter_m : -jitter_m;
    T.linear() = T_wo0.linear() * Eigen::AngleAxisd(yaw_rate * f, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return T;
  }
  bool visible(int f) const { return f >= first_frame && f <= last_frame && !(f >= hidden_from && f <= hidden_to); }
};

struct SynthFrame {
  TrackedFrame frame;
  std::vector<int> gt_label;  // per feature: 0 static, object id, -1 outlier (wrong association)
};

class SyntheticSequence {
 public:
  SyntheticSequence(std::uint32_t seed, double noise_px) : rng_(seed), noise_px_(noise_px) {}

  // Points of a static world in front of the start pose.
  void addStatic(int n) {
    std::uniform_real_distribution<double> ux(-6, 6), uy(-2.5, 1.5), uz(3, 25);
    for (int i = 0; i < n; ++i) static_pts_.push_back(Eigen::Vector3d(ux(rng_), uy(rng_), uz(rng_)));
  }
  static std::vector<Eigen::Vector3d> boxPoints(std::mt19937& rng, int n, double size) {
    std::uniform_real_distribution<double> u(-size / 2, size / 2);
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < n; ++i) p.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    return p;
  }
  std::mt19937& rng() { return rng_; }
  void addObject(SynthObject o) { objects_.push_back(std::move(o)); }

  SE3 camera(int f) const { return makePose(camera_yaw_rate * f, camera_velocity * f); }

  SynthFrame frame(int f, double outlier_share = 0) {
    SynthFrame out;
    out.frame.index = f;
    out.frame.timestamp = f / 15.0;
    out.frame.T_world_camera = camera(f);
    out.frame.state = f == 0 ? TrackingState::kInit : TrackingState::kOk;
    out.frame.is_keyframe = f % 3 == 0;
    const SE3 T_cw = camera(f).inverse();
    const StereoRig rig = devRig();
    std::normal_distribution<double> noise(0, noise_px_);
    std::uniform_real_distribution<double> u01(0, 1);
    std::map<long, Meas> cur;
    auto measure = [&](long key, const Eigen::Vector3d& pw, int label, long ident) {
      const Eigen::Vector3d pc = T_cw * pw;
      if (pc.z() < 0.5) return;
      const double u = rig.fx * pc.x() / pc.z() + rig.cx + noise(rng_);
      const double v = rig.fy * pc.y() / pc.z() + rig.cy + noise(rng_);
      const double ur = rig.fx * pc.x() / pc.z() + rig.cx - rig.bf() / pc.z() + noise(rng_);
      if (u < 20 || u > rig.width - 20 || v < 20 || v > rig.height - 20 || u - ur < 0.3) return;
      const double z = rig.bf() / (u - ur);
      Meas m;
      m.uvr = Eigen::Vector3d(u, v, ur);
      m.p = Eigen::Vector3d((u - rig.cx) * z / rig.fx, (v - rig.cy) * z / rig.fy, z);
      m.label = label;
      m.ident = ident;
      cur[key] = m;
    };
    for (std::size_t i = 0; i < static_pts_.size(); ++i) measure(static_cast<long>(i), static_pts_[i], 0, static_cast<long>(i));
    for (const SynthObject& o : objects_) {
      if (!o.visible(f)) continue;
      const SE3 T = o.pose(f);
      for (std::size_t i = 0; i < o.points.size(); ++i) {
        const bool renewed = o.hidden_to >= 0 && f > o.hidden_to && static_cast<double>(i % 20) < 20 * o.renewed_after_hidden;
        measure(key(o, i, f), T * o.points[i], o.id, 1000000L * o.id + static_cast<long>(i) + (renewed ? 500000L : 0L));
      }
    }
    for (const auto& [k, m] : cur) {
      Feature ft;
      ft.kp.pt = cv::Point2f(static_cast<float>(m.uvr.x()), static_cast<float>(m.uvr.y()));
      ft.u_right = static_cast<float>(m.uvr.z());
      ft.depth = static_cast<float>(m.p.z());
      ft.p_cur = m.p;
      int label = m.label;
      const auto it = prev_.find(k);
      if (it != prev_.end()) {
        ft.has_prev = ft.prev_has_depth = true;
        ft.p_prev = it->second.p;
        ft.uv_prev = cv::Point2f(static_cast<float>(it->second.uvr.x()), static_cast<float>(it->second.uvr.y()));
        if (u01(rng_) < outlier_share) {  // wrong association: some other previous point
          auto jt = prev_.begin();
          std::advance(jt, std::uniform_int_distribution<int>(0, static_cast<int>(prev_.size()) - 1)(rng_));
          if (jt->first != k && (jt->second.p - it->second.p).norm() > 0.5) {
            ft.p_prev = jt->second.p;
            label = -1;
          }
        }
      }
      ft.track_id = k;
      out.frame.features.push_back(ft);
      out.gt_label.push_back(label);
      if (with_descriptors) {  // a fixed random descriptor per physical point
        std::mt19937 d(static_cast<std::uint32_t>(m.ident * 2654435761u + 17));
        cv::Mat row(1, 32, CV_8U);
        for (int b = 0; b < 32; ++b) row.at<std::uint8_t>(b) = static_cast<std::uint8_t>(d() & 0xff);
        out.frame.descriptors.push_back(row);
      }
    }
    prev_ = std::move(cur);
    return out;
  }

  Eigen::Vector3d camera_velocity = Eigen::Vector3d(0, 0, 0.08);
  bool with_descriptors = false;  // TrackedFrame::descriptors, one fixed row per physical point
  double camera_yaw_rate = 0.004;

 private:
  struct Meas {
    Eigen::Vector3d uvr, p;
    int label = 0;
    long ident = 0;  // the physical point (same after an occlusion; gives its descriptor)
  };
  // Object points get a new track key after each occlusion (the tracker would start new tracks),
  // and every track_life frames (staggered over the points) when that is set.
  static long key(const SynthObject& o, std::size_t i, int f) {
    const long epoch = (o.hidden_to >= 0 && f > o.hidden_to) ? 1 : 0;
    const long life = o.track_life > 0 ? (f + static_cast<long>(i) % o.track_life) / o.track_life : 0;
    return 10000000000L * life + 1000000L * o.id + 100000L * epoch + static_cast<long>(i);
  }
  std::mt19937 rng_;
  double noise_px_;
  std::vector<Eigen::Vector3d> static_pts_;
  std::vector<SynthObject> objects_;
  std::map<long, Meas> prev_;
};

// The tests' usual moving object: a 0.7 m box of n points 5 m ahead, driving left and away
// while it turns (points drawn from rng).
inline SynthObject drivingBox(std::mt19937& rng, int id, int n_points) {
  SynthObject o;
  o.id = id;
  o.points = SyntheticSequence::boxPoints(rng, n_points, 0.7);
  o.T_wo0 = makePose(0, Eigen::Vector3d(0.5, 0.3, 5));
  o.velocity = Eigen::Vector3d(-0.1, 0, 0.08);
  o.yaw_rate = 0.02;
  return o;
}

}  // namespace dymslam::test
