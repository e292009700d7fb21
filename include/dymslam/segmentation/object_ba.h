// Local bundle adjustment of one tracked object over a sliding window of its recent
// frames: the object's points (object frame) and the camera poses relative to the object
// are refined together from their stereo observations (the camera-map adjuster of
// dymslam_mapping, with the object frame as its world). The oldest window frame is fixed.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/segmentation/object_matching.h"

namespace dymslam {

struct ObjectWindowFrame {
  std::uint64_t index = 0;
  SE3 T_object_camera = SE3::Identity();
  SE3 T_world_camera = SE3::Identity();  // the camera's pose (for the motion prior)
  std::vector<std::pair<long, Eigen::Vector3d>> obs;  // stored point key, measured (u_l, v, u_r)
  // The object's motion from the window frame before (index - 1), measured by direct image
  // alignment: T_camera_object(index - 1) * T_camera_object(index)^-1.
  bool has_motion = false;
  SE3 T_prev_this = SE3::Identity();
};

struct ObjectBaStats {
  bool ran = false;
  bool rejected = false;  // the solve moved the newest frame too far (diverged): nothing applied
  int frames = 0, points = 0, observations = 0, outliers = 0;
  double time_ms = 0;
};

struct ObjectBaOptions {
  int max_iterations = 5;
  double time_budget_ms = 0;  // 0: none
  // A solve that puts the newest frame's object pose (T_camera_object) farther than these
  // from where it was, behind the camera or not finite, is a diverged one.
  double max_shift_m = std::numeric_limits<double>::infinity();
  double max_turn_rad = std::numeric_limits<double>::infinity();
  // > 0 (both): every three consecutive window frames add a soft constant-motion prior on
  // the object's world pose (T_world_camera * T_camera_object): its frame-to-frame motion in
  // its own frame changes by about these sigmas per frame.
  double prior_rot_rad = 0;
  double prior_trans_m = 0;
  double disparity_weight = 0;  // BaParams::disparity_weight
  // > 0 (both): the measured motions (ObjectWindowFrame::has_motion) with these sigmas.
  double motion_rot_rad = 0;
  double motion_trans_m = 0;
};

// Refines window->T_object_camera (all but the oldest frame) and the observed points of
// `points` in place; at least 3 frames are needed. Outlier observations are dropped from
// the window. A diverged solve changes nothing (ObjectBaStats::rejected).
ObjectBaStats adjustObjectWindow(const StereoRig& rig, std::deque<ObjectWindowFrame>* window, ObjectPoints* points,
                                 const ObjectBaOptions& options);

// Renames a stored point's key in the window's observations.
void renameWindowKey(std::deque<ObjectWindowFrame>* window, long from, long to);

}  // namespace dymslam
