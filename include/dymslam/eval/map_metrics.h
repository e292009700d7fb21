// Static-map quality against ground-truth depth: ghosts (points floating in front of the
// true surface) and the share of points consistent with the true depth (dymslam_eval; used
// by dymslam_eval's static_map.* metrics and by the dense tests).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"

namespace dymslam {

// One ground-truth frame: planar depth (CV_32F metres or CV_16U millimetres, 0 = none) and
// an optional instance mask (CV_8U: 0 static, k object k, 255 ambiguous; empty = all static).
struct GtDepthFrame {
  SE3 T_world_camera = SE3::Identity();
  cv::Mat depth;
  cv::Mat mask;
};

struct GhostStats {
  std::size_t points = 0;            // map points
  std::size_t evaluated = 0;         // landed on a known pixel (gt depth > 0, mask != 255) in >= 1 frame
  std::size_t ghosts = 0;            // d_map > d_true + tol in at least half of their known landings
  std::size_t evaluated_static = 0;  // landed on static background (mask 0) in >= 1 frame
  std::size_t consistent = 0;        // |d_map - d_true| <= tol in at least half of their static landings
  std::size_t landings = 0;          // (point, frame) landings on static background
  std::size_t consistent_landings = 0;
  double ghost_share() const { return evaluated ? double(ghosts) / evaluated : 0; }
  double consistent_share() const { return evaluated_static ? double(consistent) / evaluated_static : 0; }
  double consistent_landing_share() const { return landings ? double(consistent_landings) / landings : 0; }
};

// Projects every world point into every frame (nearest pixel, in front of the camera) and
// compares its disparity bf/z with the true one at that pixel (tolerance in px).
GhostStats staticMapGhostStats(const std::vector<Eigen::Vector3f>& points_world, const std::vector<GtDepthFrame>& frames,
                               const StereoRig& rig, double tol_px = 1.0);

}  // namespace dymslam
