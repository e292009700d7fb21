// Dense model of one rigid object in its own frame (the frame fixed to the object):
// p_obj = T_world_object^-1 * T_world_camera * p_cam, voxel filtered and outlier cleaned
// (PCL inside the implementation only), growing over the keyframes.
#pragma once

#include <opencv2/core.hpp>

#include "dymslam/core/pose.h"
#include "dymslam/core/stereo_rig.h"
#include "dymslam/dense/dense_params.h"
#include "dymslam/core/ply_io.h"

namespace dymslam {

class ObjectModel {
 public:
  ObjectModel(int id, const DenseParams& params) : id_(id), params_(params) {}

  // Adds the pixels labelled `id()` (labels CV_8U/16U/32S) with valid depth (CV_32F m).
  // The new points are voxel filtered and cleaned by statistical outlier removal, then merged
  // with the model and the whole model voxel filtered again. Returns the points added.
  int integrate(const cv::Mat& depth, const cv::Mat& bgr, const cv::Mat& labels, const SE3& T_world_camera,
                const SE3& T_world_object, const StereoRig& rig);

  int id() const { return id_; }
  std::size_t size() const { return cloud_.size(); }
  const ColoredCloud& cloud() const { return cloud_; }  // object frame
  int keyframes() const { return keyframes_; }

 private:
  int id_;
  DenseParams params_;
  ColoredCloud cloud_;
  int keyframes_ = 0;
};

}  // namespace dymslam
