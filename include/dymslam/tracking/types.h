// Per-frame output of the tracking front-end.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/core/types.hpp>

#include "dymslam/core/pose.h"

namespace dymslam {

struct Feature {
  cv::KeyPoint kp;            // left image
  float u_right = -1;         // <0: no stereo match
  bool stereo_direct = false; // u_right from the direct row search (no descriptor match): used by
                              // segmentation, not by the camera pose or the tracker's map
  float depth = -1;           // <0: no valid depth
  Eigen::Vector3d p_cur = Eigen::Vector3d::Zero();   // 3D in the current camera frame (if depth valid)
  bool has_prev = false;      // matched to a feature of the previous frame
  Eigen::Vector3d p_prev = Eigen::Vector3d::Zero();  // 3D of that feature in the previous camera frame
  bool prev_has_depth = false;                       // p_prev valid
  cv::Point2f uv_prev;        // its pixel in the previous left image
  int prev_index = -1;        // its index in the previous frame's features
  long track_id = -1;         // stable along a feature track
  int label = 0;              // motion label from segmentation: 0 static/unknown
  bool inlier = false;        // used by the pose

  bool hasDepth() const { return depth > 0; }
};

// kInit: first frame (defines the world); kOk: pose estimated; kLost: too few inliers, the
// pose is the constant-velocity prediction; kRelocalised: reserved (not produced yet).
enum class TrackingState { kInit, kOk, kLost, kRelocalised };

const char* toString(TrackingState s);

struct TrackedFrame {
  std::uint64_t index = 0;
  double timestamp = 0;
  SE3 T_world_camera = SE3::Identity();
  TrackingState state = TrackingState::kInit;
  std::vector<Feature> features;
  cv::Mat descriptors;        // CV_8U, one 32-byte row per feature
  bool is_keyframe = false;
  int map_index = 0;          // which map of the run the pose belongs to (a new one after a loss)
  int n_inliers = 0;
  cv::Mat left_gray;          // CV_8UC1
  cv::Mat right_gray;         // CV_8UC1 (empty when the frame had no right image)
};

}  // namespace dymslam
